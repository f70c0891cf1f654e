"""Shared fixtures: one owlrl materialisation per test session, copied for each test."""

import json
import os
import shutil
import sys
from importlib.resources import files
from pathlib import Path

import pytest
from servers import oxigraph, virtuoso
from typer.testing import CliRunner

from pmk_cli.assertion.ontologies import init_kb
from pmk_cli.cli import app

SCENES = files("pmk_cli.scenes")
SHARED = Path(__file__).resolve().parents[1].parent / "shared"
IEEE = SHARED / "data" / "ieee1872-owl"
GOLDEN = Path(__file__).parent / "golden"
# the installed command, as a user runs it (a `python -c` from the repository root would import
# the source tree, which has no pmk_cli.ontology)
PMK = str(Path(sys.executable).with_name("pmk"))
# the prefixes of the small test ontologies written inline
PREFIXES = """@prefix pmk: <https://w3id.org/pmk#> . @prefix ioc: <https://w3id.org/pmk/ioc-lab#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
"""


@pytest.fixture(scope="session", autouse=True)
def _closure_cache(tmp_path_factory):
    """A fresh closure cache per test session: one left by an earlier run (or another engine
    version under development) must not answer for this one. The shipped closure of the
    bundled ontology is still used; tests/test_speed.py checks it against owlrl."""
    import os

    os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("cache"))
    # the case study's lab for every new KB a test makes without naming one, as a user's
    # scripts about the IOC-Lab would (docs/lab-format.md); tests of a KB without it unset it
    os.environ["PMK_LAB"] = "ioc-lab"
    yield


@pytest.fixture(scope="session")
def template_kb(tmp_path_factory, _closure_cache) -> Path:
    path = tmp_path_factory.mktemp("template") / "pmk.kb"
    init_kb(str(path), labs=["ioc-lab"])  # the case study's lab: most tests ask about it
    return path


@pytest.fixture
def kb(template_kb, tmp_path) -> Path:
    path = tmp_path / "pmk.kb"
    shutil.copy(template_kb, path)
    return path


@pytest.fixture
def scene_file():
    def get(name: str) -> str:
        return str(SCENES / f"{name}.yaml")
    return get


class Run:
    def __init__(self, kb: Path) -> None:
        self.kb = kb
        self.runner = CliRunner()

    def __call__(self, *args: str, input: str | None = None):
        return self.runner.invoke(app, [*args, "--kb", str(self.kb)], input=input, catch_exceptions=False)

    def json(self, *args: str, input: str | None = None):
        result = self(*args, "--json", input=input)
        assert result.exit_code in (0, 1), result.output
        return json.loads(result.stdout)


def asserted(tmp_path: Path, name: str, scene: str) -> Run:
    """A new knowledge base NAME.kb in tmp_path with the scene (YAML text) asserted."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(scene)
    run = Run(tmp_path / f"{name}.kb")
    result = run("assert", str(path))
    assert result.exit_code == 0, result.output
    return run


@pytest.fixture
def run(kb) -> Run:
    return Run(kb)


def kbs_with_ontologies(tmp_path_factory, ontologies: dict[str, str]) -> dict[str, Path]:
    """One KB per named ontology text (`pmk kb init --ontology`), each in a folder of its own."""
    out = {}
    for name, text in ontologies.items():
        folder = tmp_path_factory.mktemp(name)
        (folder / f"{name}.ttl").write_text(text)
        out[name] = folder / "base.kb"
        assert Run(out[name])("kb", "init", "--ontology", str(folder / f"{name}.ttl")).exit_code == 0
    return out


PROVENANCE = "<https://w3id.org/pmk#assertedIn>"  # which file said it: differs between equal KBs made from other files


def without_provenance(rows):
    """Rows (triples or quads) less the scene files' provenance (pmk:assertedIn)."""
    return {row for row in rows if PROVENANCE not in row}


def golden(name: str):
    return json.loads((GOLDEN / name).read_text())


# A real SPARQL server of each kind (tests/servers.py), one per test module that asks for it.
STARTERS = {"oxigraph": oxigraph, "virtuoso": virtuoso}


@pytest.fixture(scope="module", params=sorted(STARTERS))
def server(request, tmp_path_factory):
    try:
        srv = STARTERS[request.param](tmp_path_factory.mktemp(request.param))
    except FileNotFoundError as exc:
        if os.environ.get("PMK_REQUIRE_SERVERS"):  # CI installs both: a missing one is a failure there
            raise
        pytest.skip(f"{request.param} is not installed: {exc}")
    yield srv
    srv.stop()


@pytest.fixture
def url(server) -> str:
    server.clear()
    return server.url


def pytest_collection_modifyitems(config, items):
    """`@pytest.mark.long_on("virtuoso")` (on a test or a module): the test's runs on that
    server are long runs (`pytest -m long`, which .ci/run runs too); its other runs stay in
    the quick suite. Virtuoso starts in seconds and answers in tens of milliseconds where
    Oxigraph takes one: the quick suite asks the same questions of Oxigraph."""
    for item in items:
        marker = item.get_closest_marker("long_on")
        params = getattr(getattr(item, "callspec", None), "params", {})
        if marker and any(value in marker.args for value in params.values() if isinstance(value, str)):
            item.add_marker(pytest.mark.long)
