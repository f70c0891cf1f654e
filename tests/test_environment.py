"""Issue 17: SPARQL a person can type, errors of the environment (read-only, permission, full
disk, a directory, a damaged file) as exit 2 with what to do, the KB byte for byte unchanged,
and `kb export` / `kb import` through pipes. Real processes, real file systems: a read-only
file is read-only to the user running pmk (root is dropped to nobody, as root may write
anything), a full disk is a real file-size limit (RLIMIT_FSIZE)."""

import hashlib
import json
import os
import resource
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import PMK as INSTALLED
from conftest import SCENES

PMK = [INSTALLED]


def pmk(*args, cwd=None, user=False, limit=None, input=None, env=None):
    cmd = [*PMK, *map(str, args)]
    if user and os.geteuid() == 0:
        cmd = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *cmd]

    def limited():
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, preexec_fn=limited, input=input, timeout=120,
                          env={**os.environ, **(env or {})})


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def open_dir(monkeypatch):
    """A folder anyone may enter (pytest's own tmp folder is private to root)."""
    if os.geteuid() == 0 and (shutil.which("setpriv") is None or
                              subprocess.run(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *PMK,
                                              "--version"], capture_output=True).returncode != 0):
        if os.environ.get("PMK_REQUIRE_SERVERS"):  # CI (.ci/run) makes the tree reachable: there it must run
            pytest.fail("cannot run pmk as nobody: the Python and the repository must be reachable by other users")
        pytest.skip("cannot run pmk as an unprivileged user here")
    folder = Path(tempfile.mkdtemp(prefix="pmk-env-"))
    folder.chmod(0o777)
    (folder / "cache").mkdir(mode=0o777)
    (folder / "cache").chmod(0o777)
    monkeypatch.setenv("XDG_CACHE_HOME", str(folder / "cache"))  # a cache nobody may write
    yield folder
    for p in folder.rglob("*"):
        p.chmod(0o777) if p.is_dir() else None
    shutil.rmtree(folder, ignore_errors=True)


def one_message(done):
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr and "bug in pmk" not in done.stderr
    assert done.stderr.startswith("pmk: error: ") and "\nhint: " in done.stderr
    return done.stderr


def test_read_only_kb_file(kb, open_dir):
    path = open_dir / "ro.kb"
    shutil.copy(kb, path)
    path.chmod(0o444)
    before = digest(path)
    err = one_message(pmk("assert", SCENES / "serve-wineglass.yaml", "--kb", path, user=True))
    assert "read-only" in err and "cp " in err and digest(path) == before
    assert pmk("list", "regions", "--kb", path, user=True).returncode == 0  # reads still work


def test_new_kb_in_a_read_only_directory(open_dir):
    ro = open_dir / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    err = one_message(pmk("assert", SCENES / "serve-wineglass.yaml", "--kb", ro / "new.kb", user=True))
    assert "cannot create" in err and "writable" in err and list(ro.iterdir()) == []


def test_kb_in_a_read_only_directory(kb, open_dir):
    ro = open_dir / "ro"
    ro.mkdir()
    shutil.copy(kb, ro / "pmk.kb")
    (ro / "pmk.kb").chmod(0o666)
    ro.chmod(0o555)
    before = digest(ro / "pmk.kb")
    err = one_message(pmk("assert", SCENES / "serve-wineglass.yaml", "--kb", ro / "pmk.kb", user=True))
    assert "directory" in err and digest(ro / "pmk.kb") == before


def test_export_into_a_read_only_directory(kb, open_dir):
    ro = open_dir / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    shutil.copy(kb, open_dir / "pmk.kb")
    (open_dir / "pmk.kb").chmod(0o644)
    err = one_message(pmk("kb", "export", "--kb", open_dir / "pmk.kb", "--out", ro / "x.nq", user=True))
    assert f"cannot write {ro / 'x.nq'}: permission denied" in err


def test_a_directory_given_as_the_kb(tmp_path):
    for args in (["query", "spatial"], ["assert", SCENES / "serve-wineglass.yaml"]):
        err = one_message(pmk(*args, "--kb", tmp_path))
        assert "is a directory" in err and f"{tmp_path / 'pmk.kb'}" in err


def test_a_full_disk_leaves_the_kb_as_it_was(kb, tmp_path):
    """A file-size limit makes SQLite's writes fail as on a full disk."""
    new = tmp_path / "new.kb"
    err = one_message(pmk("assert", SCENES / "serve-wineglass.yaml", "--kb", new, limit=200_000))
    assert "disk is full" in err and not new.exists() and not list(tmp_path.glob(".new.kb*"))
    scene = tmp_path / "big.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": [{"id": f"c{i}", "class": "Cup", "pose": {"position": [0.4, 0.01 * i, 0.1]}}
                                             for i in range(400)]}))
    before, size = digest(kb), kb.stat().st_size
    err = one_message(pmk("assert", scene, "--kb", kb, limit=size + 20_000))
    assert "disk is full" in err and digest(kb) == before
    check = pmk("kb", "check", "--kb", kb)
    assert check.returncode == 0 and digest(kb) == before, check.stdout


def test_a_damaged_kb(kb, tmp_path):
    damaged = tmp_path / "damaged.kb"
    damaged.write_bytes(kb.read_bytes()[:6000])
    check = pmk("kb", "check", "--kb", damaged, "--json")
    assert check.returncode == 1, check.stderr
    report = json.loads(check.stdout)
    assert report["ok"] is False and "damaged" in report["problems"][0] and "pmk kb import" in report["problems"][1]
    err = one_message(pmk("query", "spatial", "--kb", damaged))
    assert "is damaged" in err and "pmk kb check" in err and "pmk kb import" in err
    other = tmp_path / "notes.kb"
    other.write_text("not a knowledge base\n" * 100)
    assert "not a pmk knowledge base" in one_message(pmk("kb", "check", "--kb", other))


def test_sparql_prefixes_file_stdin_and_compact_names(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    query = "SELECT ?a ?b WHERE { ?a pmk:on ?b } ORDER BY ?a"
    rows = run.json("query", "sparql", query)
    assert {"a": "https://w3id.org/pmk/ioc-lab#can01", "b": "https://w3id.org/pmk/ioc-lab#smallTable"} in rows
    table = run("query", "sparql", query).stdout.splitlines()
    assert table[0].split() == ["a", "b"] and "ioc:can01  ioc:smallTable".split() in [r.split() for r in table]
    assert "https://w3id.org/pmk/ioc-lab#can01" in run("query", "sparql", query, "--iri").stdout
    (tmp_path / "q.rq").write_text("# a comment\nASK { ioc:can01 pmk:on ioc:smallTable }\n")
    assert run("query", "sparql", "--file", str(tmp_path / "q.rq")).exit_code == 0
    assert run("query", "sparql", "--file", "-", input="ASK { ioc:can01 pmk:on ioc:box01 }").exit_code == 1
    assert run("query", "sparql", "-", input=query).exit_code == 0
    assert run("query", "sparql").exit_code == 2 and run("query", "sparql", query, "--file", "x.rq").exit_code == 2


def test_sparql_errors_are_one_short_line(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    done = run("query", "sparql", "SELECT ?a WHERE { ?a foo:on ?b }")
    assert done.exit_code == 2
    first = done.stderr.splitlines()[0]
    assert "line 1, column" in first and "undeclared prefix 'foo:'" in first and len(first) < 160
    assert len(done.stderr.splitlines()) == 2 and "u{" not in done.stderr
    done = run("query", "sparql", "SELECT ?a\nWHERE { ?a pmk:on ?b ) }")
    assert done.exit_code == 2 and "line 2" in done.stderr and len(done.stderr.splitlines()) == 2


def test_export_to_stdout_json_turtle_and_import_from_stdin(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    nquads = run("kb", "export").stdout
    assert nquads.count("\n") > 1000
    doc = run.json("kb", "export")
    assert doc["data"] == nquads and doc["lines"] == nquads.count("\n")
    assert "@prefix pmk: <https://w3id.org/pmk#>" in run("kb", "export", "--format", "turtle").stdout
    trig = run("kb", "export", "--format", "trig").stdout
    spatial = run.json("query", "spatial")
    for text, name in ((nquads, "a.kb"), (trig, "b.kb")):
        restored = tmp_path / name
        done = pmk("kb", "import", "-", "--kb", restored, input=text)
        assert done.returncode == 0, done.stderr
        assert json.loads(pmk("query", "spatial", "--kb", restored, "--json").stdout) == spatial


def test_progress_on_a_terminal_and_a_count_not_every_id(tmp_path):
    """A bar with the stages' counts on a terminal's stderr; the table names how many were
    asserted, on a terminal and in a pipe; --json and --csv keep every id."""
    import pty

    scene = tmp_path / "many.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": [{"id": f"c{i}", "class": "Cup", "pose": {"position": [0.3 + 0.01 * (i % 40), 0.01 * (i // 40), 0.1]}}
                                                     for i in range(400)]}))
    master, slave = pty.openpty()
    env = {**os.environ, "COLUMNS": "120"}
    done = subprocess.run([*PMK, "assert", str(scene), "--kb", str(tmp_path / "a.kb")], stdin=slave,
                          stdout=slave, stderr=slave, env=env, timeout=120)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    text = seen.decode("utf-8", errors="replace")
    assert done.returncode == 0, text
    assert "reasoning 400 individuals" in text and "situation 400 objects" in text and "writing" in text
    assert "400 individuals (c0, c1, c10, ...)" in text and "c399" not in text
    piped = pmk("assert", scene, "--kb", tmp_path / "b.kb")
    assert "400 individuals (c0, c1, c10, ...)" in piped.stdout and "reasoning" not in piped.stderr  # a count (issue 24)
    assert "c399" in pmk("assert", scene, "--kb", tmp_path / "b.kb", "--csv").stdout
    assert len(json.loads(pmk("assert", scene, "--kb", tmp_path / "b.kb", "--json").stdout)["asserted"]) == 400


def test_a_new_default_kb_says_so(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PMK_KB"}
    first = subprocess.run([*PMK, "assert", str(SCENES / "serve-wineglass.yaml")], capture_output=True,
                           text=True, cwd=tmp_path, env=env, timeout=120)
    assert first.returncode == 0 and f"created pmk.kb in {tmp_path}" in first.stderr and "PMK_KB" in first.stderr
    again = subprocess.run([*PMK, "assert", str(SCENES / "serve-wineglass.yaml")], capture_output=True,
                           text=True, cwd=tmp_path, env=env, timeout=120)
    assert again.returncode == 0 and "created" not in again.stderr
    chosen = pmk("assert", SCENES / "serve-wineglass.yaml", "--kb", tmp_path / "lab.kb")
    assert chosen.returncode == 0 and "created" not in chosen.stderr


def test_ontology_check_follows_imports_beside_the_file(tmp_path):
    from conftest import PREFIXES

    (tmp_path / "base.ttl").write_text(PREFIXES + "<http://example.org/base> a owl:Ontology .\n"
                                                  "<http://example.org/base#Mug> a owl:Class ; rdfs:subClassOf pmk:WSubject .\n")
    (tmp_path / "kitchen.ttl").write_text(PREFIXES + "<http://example.org/kitchen> a owl:Ontology ; owl:imports <http://example.org/base> ,"
                                                     " <http://example.org/elsewhere> .\n")
    done = pmk("ontology", "check", "-o", tmp_path / "kitchen.ttl", "--kb", tmp_path / "x.kb", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    names = [Path(o["name"]).name for o in report["ontologies"]]
    assert "base.ttl" in names and "kitchen.ttl" in names
    followed = {i["imports"]: i for i in report["imports"]}
    assert followed["http://example.org/base"]["followed"] == str((tmp_path / "base.ttl").resolve())
    assert followed["http://example.org/elsewhere"]["followed"] is None
    assert "http://example.org/elsewhere, not followed" in done.stderr
