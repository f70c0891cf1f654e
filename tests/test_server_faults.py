"""Faults of a KB on a real SPARQL server (Oxigraph server and Virtuoso): a writer killed with
SIGKILL at every stage of a write, a writer that holds the lease and dies, a commit whose
answer never came, and what a plain SPARQL client reads meanwhile: never a staged or
half-committed fact, on either server."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from servers import leftovers

from conftest import Run
from pmk_cli.errors import KBError
from pmk_cli.storage.dataset import DEFAULT
from pmk_cli.storage.protocol import GRAPH_IRI
from pmk_cli.storage.remote.http import Endpoint

pytestmark = pytest.mark.long_on("virtuoso")  # its Oxigraph runs are in the quick suite

HERE = Path(__file__).resolve().parent
ON = "https://w3id.org/pmk#on"
CUP = "https://w3id.org/pmk/kb#cup7"
PUBLIC = {*GRAPH_IRI.values(), *DEFAULT}
OUT = tempfile.gettempdir()  # not the source tree: `python -m pmk_cli` there would import it, not the installed pmk
FAST = {"PMK_KB_LEASE": "2", "PMK_LOCK_TIMEOUT": "20"}


def _scene(tmp_path: Path, name: str, table: str) -> str:
    """cup7 on one of the case study's tables (mainTable, servingTable)."""
    where = {"mainTable": [0.3, -0.25, 0.05], "servingTable": [0.4, 0.45, 0.1]}[table]
    path = tmp_path / f"{name}.yaml"
    path.write_text(json.dumps({"pmk": 1, "lab": "ioc-lab", "objects": [
        {"id": "cup7", "class": "Cup", "pose": {"position": where}}]}))
    return str(path)


def _pmk(*args: str, env: dict | None = None, script: list[str] | None = None) -> subprocess.CompletedProcess:
    cmd = [sys.executable, *(script or ["-m", "pmk_cli"]), *args]
    return subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **FAST, **(env or {})}, timeout=120, cwd=OUT)


def _plain_on(kb: str) -> list[tuple[str, str]]:
    """What a plain SPARQL client reads of cup7's pmk:on, in every graph the server has
    (Virtuoso's default graph is all of them; Oxigraph's default graph is empty)."""
    rows = Endpoint.at(kb).rows(f"SELECT ?g ?t WHERE {{ GRAPH ?g {{ <{CUP}> <{ON}> ?t }} }}")
    return sorted((r["g"], r["t"]) for r in rows)


@pytest.mark.parametrize("stage", ["leased", "staged", "committed"])
def test_a_writer_killed_at_any_stage_leaves_a_kb_the_next_writer_uses_at_once(url, tmp_path, stage):
    assert _pmk("assert", _scene(tmp_path, "a", "mainTable"), "--kb", url).returncode == 0
    before = _plain_on(url)
    inline = {"PMK_KB_INLINE": "1"} if stage == "staged" else {}  # staged: every write goes through staging
    killed = _pmk("assert", _scene(tmp_path, "b", "servingTable"), "--kb", url, env=inline,
                  script=[str(HERE / "killing.py"), stage, "pmk"])
    assert killed.returncode == -signal.SIGKILL
    seen = _plain_on(url)
    moved = [(g, t.replace("mainTable", "servingTable")) for g, t in before]
    assert seen in (before, moved)  # the old state or the new one, never both or a staged copy
    assert (seen == moved) == (stage == "committed")
    start = time.monotonic()
    again = _pmk("assert", _scene(tmp_path, "c", "mainTable"), "--kb", url)  # the next writer: not held for minutes
    assert again.returncode == 0, again.stderr
    assert time.monotonic() - start < 15
    assert leftovers(url) == []  # what the dead writer staged is gone
    assert _plain_on(url) == before
    assert _pmk("kb", "check", "--kb", url).returncode == 0


@pytest.mark.long  # waits out a dead writer's lease
def test_a_live_writer_holds_the_lease_and_a_dead_one_does_not(url, tmp_path):
    assert _pmk("assert", _scene(tmp_path, "a", "mainTable"), "--kb", url).returncode == 0
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time\n"
        "from pmk_cli.storage.remote import store\n"
        "from pmk_cli.storage.remote.http import Endpoint\n"
        "from pmk_cli.storage.remote.lease import Lease\n"
        "Lease(Endpoint.at(sys.argv[1]), store.PRIVATE, store.KB_NODE, store.LEASE, store.STAGED, store.GENERATION).acquire()\n"
        "print('held', flush=True)\n"
        "time.sleep(600)\n"), url], stdout=subprocess.PIPE, text=True, env={**os.environ, **FAST}, cwd=OUT)
    try:
        assert holder.stdout.readline().strip() == "held"
        time.sleep(3)  # longer than the lease: only its renewals keep it
        busy = _pmk("assert", _scene(tmp_path, "b", "servingTable"), "--kb", url, env={"PMK_LOCK_TIMEOUT": "2"})
        assert busy.returncode == 2 and "being written by" in busy.stderr and f":{holder.pid}" in busy.stderr
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait()
        start = time.monotonic()
        done = _pmk("assert", _scene(tmp_path, "b", "servingTable"), "--kb", url)
        assert done.returncode == 0, done.stderr
        assert time.monotonic() - start < 10  # the lease (2 s here) ran out: seconds, not minutes
    finally:
        holder.kill()


def test_a_plain_client_never_sees_a_write_half_done(url, tmp_path):
    """A writer moves cup7 between two tables 8 times, through staging; a plain client
    reading all the while sees cup7 on exactly one table in each graph that has it."""
    assert _pmk("assert", _scene(tmp_path, "a", "mainTable"), "--kb", url).returncode == 0
    scenes = [_scene(tmp_path, f"s{i}", ("servingTable", "mainTable")[i % 2]) for i in range(8)]
    writer = subprocess.Popen([sys.executable, "-c", (
        "import sys\nfrom pmk_cli.assertion.scenes import assert_files\n"
        "for f in sys.argv[2:]: assert_files(sys.argv[1], [f])\n"), url, *scenes],
        env={**os.environ, **FAST, "PMK_KB_INLINE": "1"}, cwd=OUT)
    seen = set()
    while writer.poll() is None:
        rows = _plain_on(url)
        graphs = [g for g, _ in rows]
        assert set(graphs) <= PUBLIC, rows  # never a staged fact
        assert len(graphs) == len(set(graphs)), rows  # never the old and the new pmk:on at once
        seen.add(tuple(t for _, t in rows))
    assert writer.returncode == 0
    assert len(seen) >= 2  # the reads did see the cup move


def test_a_commit_whose_answer_was_lost_is_found_out(url, scene_file, monkeypatch):
    """The commit reached the server, the answer did not: pmk finds out that it was applied
    and says so (exit 0), never "cannot reach" for a write that happened."""
    run = Run(url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    sent = Endpoint.update

    def lost_answer(self, text):
        sent(self, text)
        if "DELETE {" in text and "generation" in text and "INSERT {" in text:
            raise KBError(f"cannot reach the SPARQL server at {self.url}: connection reset by peer")

    monkeypatch.setattr(Endpoint, "update", lost_answer)
    result = run("assert", scene_file("serve-coffee"))
    monkeypatch.setattr(Endpoint, "update", sent)
    assert result.exit_code == 0, result.output
    assert "cup01" in {o["id"] for o in Run(url).json("list", "objects")}


def test_facts_another_client_wrote_are_reported_not_ignored(url, tmp_path):
    """A robot that is not pmk writes an object's type into the asserted graph with plain
    SPARQL Update: `pmk kb check` names it (exit 1); pmk's own writes go on around it."""
    assert _pmk("assert", _scene(tmp_path, "a", "mainTable"), "--kb", url).returncode == 0
    assert _pmk("kb", "check", "--kb", url).returncode == 0
    Endpoint.at(url).update("INSERT DATA { GRAPH <https://w3id.org/pmk/graph/asserted> { "
                            "<http://example.org/robot2#mug9> a <https://w3id.org/pmk/ioc-lab#Cup> } }")
    checked = _pmk("kb", "check", "--kb", url)
    assert checked.returncode == 1
    assert ("https://w3id.org/pmk/graph/asserted holds 1 fact pmk did not write: <http://example.org/robot2#mug9> "
            "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type> <https://w3id.org/pmk/ioc-lab#Cup>") in checked.stdout
    assert _pmk("assert", _scene(tmp_path, "b", "servingTable"), "--kb", url).returncode == 0
    assert "mug9" in _pmk("kb", "check", "--kb", url).stdout
