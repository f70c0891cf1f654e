"""The knowledge base on a real SPARQL 1.1 server (Oxigraph server; Virtuoso where installed):
every command answers as the embedded file does, writes lose nothing under concurrency, and a
failed write leaves the server's KB as it was."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from servers import WRITER, without_kb
from typer.testing import CliRunner

from conftest import Run
from pmk_cli.cli import app
from pmk_cli.errors import KBError
from pmk_cli.storage.remote import http
from pmk_cli.storage.remote.http import Endpoint

# The answer checks: every read family, in JSON, on the case study's scene.
READS = [
    ["query", "spatial"], ["query", "spatial", "--subject", "wineglass01"],
    ["query", "features", "wineglass01"], ["query", "features", "can01"],
    ["query", "placement", "wineglass01"], ["query", "constraints", "can01"],
    ["query", "perception", "--object", "wineglass01"], ["query", "task", "serveWine"],
    ["query", "temporal"], ["feasible", "can01"], ["feasible", "wineglass01"],
    ["reach", "wineglass01"], ["reach", "--arm", "yumi_left_arm", "--placement"],
    ["plan", "serve", "wineglass01", "--to", "PR5"],
    ["query", "sparql", "SELECT ?a ?b WHERE { ?a <https://w3id.org/pmk#on> ?b } ORDER BY ?a ?b"],
    ["query", "sparql", "SELECT ?x WHERE { ?x a <https://w3id.org/pmk#WSubject> } ORDER BY ?x"],
    ["query", "sparql", "ASK { GRAPH <https://w3id.org/pmk/graph/asserted> { ?s ?p ?o } }"],
    ["query", "sparql", "SELECT ?a ?b WHERE { ?a pmk:on ?b . ?b a ioc:Table } ORDER BY ?a ?b"],  # predeclared prefixes, sent declared
    ["list", "objects"], ["list", "regions"], ["list", "sensors"],
    ["why", "wineglass01", "inside", "box01"],  # the derivation with its boxes' figures and each leaf's origin
]


def answers(kb: str) -> dict[str, object]:
    runner, out = CliRunner(), {}
    for args in READS:
        result = runner.invoke(app, [*args, "--json", "--kb", kb], catch_exceptions=False)
        assert result.exit_code in (0, 1), (args, result.output)
        out[" ".join(args)] = (result.exit_code, without_kb(json.loads(result.stdout)))
    for kind in (["pddl", "domain"], ["pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5"]):
        result = runner.invoke(app, [*kind, "--kb", kb], catch_exceptions=False)
        out[" ".join(kind)] = (result.exit_code, result.stdout)
    return out


def _steps(scene_file) -> list[list[str]]:
    return [["assert", scene_file("serve-wineglass")], ["assert", scene_file("serve-coffee")], ["retract", "cup01"]]


@pytest.mark.long_on("virtuoso")
def test_every_command_answers_as_the_embedded_kb(url, kb, scene_file):
    runner = CliRunner()
    for step in _steps(scene_file):
        for where in (str(kb), url):
            result = runner.invoke(app, [*step, "--kb", where], catch_exceptions=False)
            assert result.exit_code == 0, (where, result.output)
        assert answers(url) == answers(str(kb)), step


def test_a_plain_sparql_client_sees_the_knowledge(url, scene_file):
    assert Run(url)("assert", scene_file("serve-wineglass")).exit_code == 0
    rows = Endpoint.at(url).rows("SELECT ?a WHERE { GRAPH ?g { ?a <https://w3id.org/pmk#inside> ?b } }")
    assert any(r["a"].endswith("#wineglass01") for r in rows)


@pytest.mark.long_on("virtuoso")
def test_export_and_import_move_a_kb_between_a_file_and_a_server(url, kb, scene_file, tmp_path):
    run = Run(kb)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    dump = tmp_path / "kb.nq"
    assert run("kb", "export", "--out", str(dump)).exit_code == 0
    assert Run(url)("kb", "import", str(dump)).exit_code == 0
    assert answers(url) == answers(str(kb))
    back = tmp_path / "back.nq"
    assert Run(url)("kb", "export", "--out", str(back)).exit_code == 0
    again = tmp_path / "again.kb"
    assert CliRunner().invoke(app, ["kb", "import", str(back), "--kb", str(again)]).exit_code == 0
    assert answers(str(again)) == answers(str(kb))
    assert Run(url)("kb", "check").exit_code == 0
    assert Run(url)("ontology", "check").exit_code == 0
    served = CliRunner().invoke(app, ["serve", "--kb", url], input='{"id": 1, "query": "reach", "args": {"object": "wineglass01"}}\n')
    assert json.loads(served.stdout)["result"]["arms"] == ["yumi_right_arm"]




@pytest.mark.long  # a writer storm, if a small one
def test_two_writers_lose_nothing(url, kb, scene_file, tmp_path):
    assert Run(url)("assert", scene_file("serve-wineglass")).exit_code == 0
    env = dict(os.environ)  # the installed pmk (not the source tree: its ontology is mapped at install)
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, url, who, "6"], env=env, cwd=tmp_path) for who in "ab"]
    assert [w.wait(120) for w in writers] == [0, 0]
    rows = Run(url).json("query", "sparql", "SELECT ?x WHERE { GRAPH <https://w3id.org/pmk/graph/asserted> "
                         "{ ?x a ?c } } ORDER BY ?x")
    names = {r["x"].rsplit("#", 1)[1] for r in rows}
    assert {f"{w}{i}" for w in "ab" for i in range(6)} <= names
    # the situation equals a sequential computation of the same writes
    assert Run(kb)("assert", scene_file("serve-wineglass")).exit_code == 0
    for who in "ab":
        subprocess.run([sys.executable, "-c", WRITER, str(kb), who, "6"], env=env, check=True, cwd=tmp_path)
    assert answers(url) == answers(str(kb))


def test_a_failed_write_leaves_the_server_as_it_was(url, scene_file, monkeypatch):
    run = Run(url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    before = answers(url)
    sent = Endpoint.update

    def failing(self, text):  # the server goes away when the write's commit is sent
        if "DELETE {" in text and "generation" in text and "INSERT {" in text:
            raise KBError(f"cannot reach the SPARQL server at {self.url}: connection refused")
        return sent(self, text)

    monkeypatch.setattr(Endpoint, "update", failing)
    result = run("assert", scene_file("serve-coffee"))
    assert result.exit_code == 2 and "cannot reach" in result.output
    monkeypatch.setattr(Endpoint, "update", sent)
    assert answers(url) == before


def test_an_unreachable_server_is_exit_2_without_credentials(tmp_path, monkeypatch):
    monkeypatch.setattr(http, "TIMEOUT_S", 2)
    from servers import free_port

    where = f"http://robot:s3cret@127.0.0.1:{free_port()}/query"
    result = CliRunner().invoke(app, ["query", "spatial", "--kb", where])
    assert result.exit_code == 2
    assert "cannot reach the SPARQL server at http://127.0.0.1:" in result.output
    assert "s3cret" not in result.output and "robot:" not in result.output
    assert not list(tmp_path.iterdir())


def test_a_read_imports_neither_urllib_nor_ssl(url, scene_file, tmp_path):
    """Issue 36: on http://, a read's one request goes out through pmk's own client (wire.py);
    urllib.request, http.client, email and ssl were a third of a read's process."""
    assert Run(url)("assert", scene_file("serve-wineglass")).exit_code == 0
    for args in (["query", "spatial", "--json"], ["reach", "wineglass01"], ["query", "sparql", "ASK { ?s ?p ?o }"]):
        out = subprocess.run([sys.executable, "-X", "importtime", "-m", "pmk_cli", *args, "--kb", url],
                             capture_output=True, text=True, cwd=tmp_path, env={**os.environ})
        assert out.returncode == 0, out.stderr
        imported = {line.rsplit("|", 1)[-1].strip() for line in out.stderr.splitlines() if line.startswith("import time:")}
        assert not imported & {"urllib.request", "http.client", "email", "ssl"}, (args, imported & {"urllib.request", "http.client", "email", "ssl"})


def test_a_server_error_names_the_status(url):
    result = CliRunner().invoke(app, ["query", "spatial", "--kb", url.replace("/query", "/nothing").replace("/sparql", "/nothing")])
    assert result.exit_code == 2
    assert "HTTP 404" in result.output or "no pmk knowledge base" in result.output


def test_no_local_file_is_created(url, scene_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert Run(url)("assert", scene_file("serve-wineglass")).exit_code == 0
    assert Run(url)("query", "sparql", "SELECT * WHERE { ?s ?p ?o } LIMIT 1").exit_code == 0
    assert list(tmp_path.iterdir()) == []


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_papers_two_robots_share_one_kb(url, scene_file, tmp_path):
    """YuMi prepares the table, TIAGo (known only from examples/tiago.ttl) serves: two
    processes, one KB on the server, no file shared."""
    def pmk(robot: str, *args: str) -> subprocess.CompletedProcess:
        env = {**os.environ, "PMK_KB": url}
        return subprocess.run([sys.executable, "-m", "pmk_cli", *args], capture_output=True, text=True, cwd=tmp_path / robot, env=env)

    for robot in ("yumi", "tiago"):
        (tmp_path / robot).mkdir()
    assert pmk("yumi", "assert", scene_file("serve-wineglass"), "--ontology", str(EXAMPLES / "tiago.ttl")).returncode == 0
    setup = json.loads(pmk("yumi", "plan", "serve", "wineglass01", "--to", "PR5", "--robot", "yumi", "--json").stdout)["plan"]
    assert setup[-1]["action"] == "place" and setup[-1]["to"] == "PR5"
    assert pmk("yumi", "assert", str(EXAMPLES / "wineglass-on-pr5.yaml")).returncode == 0  # the set-up, executed
    served = pmk("tiago", "plan", "serve", "wineglass01", "--to", "PR6", "--robot", "tiago", "--json")
    assert served.returncode == 0, served.stderr
    steps = json.loads(served.stdout)["plan"]
    assert [(s["action"], s["arm"], s["from"], s["to"]) for s in steps] == [
        ("pick", "tiago_arm", "PR5", None), ("place", "tiago_arm", "PR5", "PR6")]
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["tiago", "yumi"]  # no file written


def test_a_processs_own_copy_follows_other_processes_writes(url, scene_file, tmp_path, monkeypatch):
    # replica._kept: a process keeps its last verified state in memory between commands (a
    # stream reopens the KB per write); another process's write must still be seen, and the
    # copy reaches the cache file by the time a process exits
    import sqlite3

    from pmk_cli.storage.remote import replica

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    run = Run(url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    assert run("assert", scene_file("serve-coffee")).exit_code == 0  # opened from the copy kept in memory
    env = dict(os.environ)
    subprocess.run([sys.executable, "-c", WRITER, url, "z", "1"], env=env, check=True, cwd=tmp_path, capture_output=True)
    assert "z0" in {r["id"] for r in run.json("list", "objects")}
    assert run("retract", "cup01").exit_code == 0  # a write on the other process's state
    listing = subprocess.run([sys.executable, "-m", "pmk_cli", "list", "objects", "--json", "--kb", url], env=env,
                             check=True, cwd=tmp_path, capture_output=True, text=True)
    have = {r["id"] for r in json.loads(listing.stdout)}
    assert "z0" in have and "cup01" not in have and "wineglass01" in have
    replica.flush()
    cached = sqlite3.connect(replica.cache_file(url))
    generation = json.loads(cached.execute("SELECT value FROM meta WHERE key = 'generation'").fetchone()[0])
    assert str(generation) == Endpoint.at(url).rows(
        "SELECT ?g WHERE { GRAPH <https://w3id.org/pmk/graph/pmk-private> { <https://w3id.org/pmk/store#kb> "
        "<https://w3id.org/pmk/store#generation> ?g } }")[0]["g"]


def test_a_streams_last_write_reaches_the_cache_file(url, scene_file, tmp_path):
    """A stream's writes save the copy to the cache file at most every 2 s; the last one is
    written as the process leaves (os._exit runs no atexit), so the next command fetches nothing."""
    import sqlite3

    from pmk_cli.storage.remote import replica

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    pmk = [sys.executable, "-m", "pmk_cli"]
    subprocess.run([*pmk, "assert", scene_file("serve-wineglass"), "--kb", url], env=env, check=True, cwd=tmp_path, capture_output=True)
    stream = "".join(json.dumps({"pmk": 1, "objects": [{"id": f"s{i}", "class": "Cup", "pose": {"position": [0.3 + 0.05 * i, 0.3, 0.04]}}]})
                     + "\n" for i in range(3))
    subprocess.run([*pmk, "assert", "--follow", "-", "--kb", url], input=stream, text=True, env=env, check=True, cwd=tmp_path,
                   capture_output=True)
    where = tmp_path / "cache" / replica.cache_file(url).relative_to(replica.cache_file(url).parents[2])
    cached = sqlite3.connect(where)
    generation = json.loads(cached.execute("SELECT value FROM meta WHERE key = 'generation'").fetchone()[0])
    assert str(generation) == Endpoint.at(url).rows(
        "SELECT ?g WHERE { GRAPH <https://w3id.org/pmk/graph/pmk-private> { <https://w3id.org/pmk/store#kb> "
        "<https://w3id.org/pmk/store#generation> ?g } }")[0]["g"]
