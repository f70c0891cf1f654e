"""Another client's plain SPARQL Updates on a server KB, and what pmk makes of them: facts added
to or deleted from the public graphs are named by `pmk kb check` (graph, subject, predicate,
object), exactly, while pmk's own writers write; a part of pmk's private state deleted is
damage that every read refuses, never answers around, and `pmk kb repair` on the writer's
machine puts back. Real servers, real processes, one cache directory per machine."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile

import pytest
from servers import Machine

from pmk_cli.storage.remote import store as remote
from pmk_cli.storage.remote.http import Endpoint

pytestmark = pytest.mark.long_on("virtuoso")  # its Oxigraph runs are in the quick suite

ON = "<https://w3id.org/pmk#on>"
CAN, GLASS = "<https://w3id.org/pmk/ioc-lab#can01>", "<https://w3id.org/pmk/ioc-lab#wineglass01>"
SITUATION, ASSERTED = "https://w3id.org/pmk/graph/situation", "https://w3id.org/pmk/graph/asserted"


def _outside(machine: Machine) -> tuple[int, set[tuple[str, str, str, str, str]]]:
    done = machine("kb", "check", "--json")
    data = json.loads(done.stdout)
    return done.returncode, {(f["kind"], f["graph"], f["subject"], f["predicate"], f["object"]) for f in data["outside"]}


def test_deletions_and_additions_behind_pmks_back_are_named(url, scene_file, tmp_path):
    robot = Machine(tmp_path / "robot", url)
    assert robot("assert", scene_file("serve-wineglass")).returncode == 0
    assert _outside(robot) == (0, set())
    server = Endpoint.at(url)
    on = server.rows(f"SELECT ?t WHERE {{ GRAPH <{SITUATION}> {{ {CAN} {ON} ?t }} }}")[0]["t"]
    assert server.rows(f"SELECT ?x WHERE {{ GRAPH <{ASSERTED}> {{ <https://w3id.org/pmk/kb#can01.pose> <https://w3id.org/pmk#x> ?x }} }}")
    server.update(f"DELETE DATA {{ GRAPH <{SITUATION}> {{ {CAN} {ON} <{on}> }} }} ; "
                  f"DELETE WHERE {{ GRAPH <{ASSERTED}> {{ <https://w3id.org/pmk/kb#can01.pose> <https://w3id.org/pmk#x> ?x }} }} ; "
                  f"INSERT DATA {{ GRAPH <{SITUATION}> {{ {GLASS} {ON} <https://w3id.org/pmk/ioc-lab#servingTable> }} }}")
    code, found = _outside(robot)
    assert code == 1
    assert ("missing", SITUATION, CAN, ON, f"<{on}>") in found
    assert ("foreign", SITUATION, GLASS, ON, "<https://w3id.org/pmk/ioc-lab#servingTable>") in found
    assert any(f[0] == "missing" and f[1] == ASSERTED and f[2].endswith("can01.pose>") and f[3].endswith("#x>") for f in found)
    # why `query sparql` and `query spatial` differ is said by kb check's text
    text = robot("kb", "check").stdout
    assert "lacks 1 fact pmk wrote" in text and "holds 1 fact pmk did not write" in text and "pmk kb repair" in text
    assert "export" not in text
    spatial = json.loads(robot("query", "spatial", "--subject", "can01", "--relation", "on", "--json").stdout)
    assert [f["object"] for f in spatial] == [on.rsplit("#", 1)[1]]
    # a repair writes back what pmk wrote and leaves the other client's fact alone
    repaired = robot("kb", "repair", "--json")
    assert repaired.returncode == 0, repaired.stderr
    assert json.loads(repaired.stdout)["foreign"] == {SITUATION: 1}
    code, found = _outside(Machine(tmp_path / "other", url))
    assert found == {("foreign", SITUATION, GLASS, ON, "<https://w3id.org/pmk/ioc-lab#servingTable>")}
    server.update(f"DELETE DATA {{ GRAPH <{SITUATION}> {{ {GLASS} {ON} <https://w3id.org/pmk/ioc-lab#servingTable> }} }}")
    assert _outside(robot) == (0, set())


def _a_piece(url: str, part: str) -> str:
    rows = Endpoint.at(url).rows(f"SELECT ?x WHERE {{ GRAPH <{remote.PRIVATE}> {{ ?x {remote.DATA} ?d }} }}")
    return sorted(r["x"] for r in rows if f"/part/{part}/" in r["x"])[0]


def test_a_lost_private_part_is_refused_everywhere_and_put_back_by_the_writer(url, scene_file, tmp_path):
    writer, other, bare = Machine(tmp_path / "writer", url), Machine(tmp_path / "other", url), Machine(None, url)
    assert writer("assert", scene_file("serve-wineglass")).returncode == 0
    assert writer("assert", scene_file("serve-coffee")).returncode == 0
    before = writer.answers()
    assert other.answers() == before  # the other machine has a copy too, of this generation
    piece = _a_piece(url, "quads/" + piece_key(url))
    Endpoint.at(url).update(f"DELETE WHERE {{ GRAPH <{remote.PRIVATE}> {{ <{piece}> ?p ?o }} }}")
    for machine in (bare, Machine(tmp_path / "new", url)):  # no copy of the lost part: refuse
        for args in (["list", "objects"], ["query", "spatial"], ["assert", scene_file("serve-wineglass")]):
            done = machine(*args)
            assert done.returncode == 2, (args, done.stdout, done.stderr)
            assert f"is damaged: part {piece_part(piece)} missing" in done.stderr and "Traceback" not in done.stderr
            assert "pmk kb repair" in done.stderr and done.stdout == ""
        checked = machine("kb", "check")
        assert checked.returncode == 1 and f"part {piece_part(piece)} missing" in checked.stdout
        assert "export --kb" not in checked.stdout  # never a repair that makes the loss permanent
    # the refused writes wrote nothing
    assert Endpoint.at(url).rows(f"SELECT ?x WHERE {{ GRAPH <{remote.PRIVATE}> {{ <{piece}> ?p ?o }} }}") == []
    # the writer's machine holds the part as committed: it answers whole, says so, and puts it back
    assert writer.answers() | {"kb check": None} == before | {"kb check": None}
    assert "lost part" in writer("kb", "check").stdout
    repaired = writer("kb", "repair", "--json")
    assert repaired.returncode == 0, repaired.stderr
    assert json.loads(repaired.stdout)["parts"] == [piece_part(piece)]
    assert bare.answers() == Machine(tmp_path / "new2", url).answers() == before


def test_an_altered_piece_is_damage_too(url, scene_file, tmp_path):
    writer = Machine(tmp_path / "writer", url)
    assert writer("assert", scene_file("serve-wineglass")).returncode == 0
    piece = _a_piece(url, "meta")
    Endpoint.at(url).update(f"DELETE WHERE {{ GRAPH <{remote.PRIVATE}> {{ <{piece}> ?p ?o }} }} ; "
                            f"INSERT DATA {{ GRAPH <{remote.PRIVATE}> {{ <{piece}> {remote.DATA} \"eJwLAAAAAAE=\" }} }}")
    done = Machine(None, url)("list", "objects")
    assert done.returncode == 2 and f"part {piece_part(piece)} altered" in done.stderr


def test_kb_check_is_exact_while_pmks_writers_write(url, scene_file, tmp_path):
    """pmk kb check beside three writers (one process each, 5 writes): every check passes:
    facts pmk's writers commit meanwhile are not another client's."""
    robot = Machine(tmp_path / "checker", url)
    assert robot("assert", scene_file("serve-wineglass")).returncode == 0
    script = ("import json, sys\nfrom pmk_cli.assertion.scenes import assert_data\n"
              "for i in range(5):\n"
              "    scene = {'pmk': 1, 'lab': 'ioc-lab', 'objects': [{'id': f'{sys.argv[2]}{i}', 'class': 'Cup',\n"
              "             'pose': {'position': [0.2 + 0.03 * i, 0.3, 0.04]}}]}\n"
              "    assert_data(sys.argv[1], [(f'{i}.json', json.dumps(scene).encode())])\n")
    writers = [subprocess.Popen([sys.executable, "-c", script, url, who], env={**robot.env, "XDG_CACHE_HOME": str(tmp_path / who)},
                                cwd=tempfile.gettempdir()) for who in ("a", "b", "c")]
    checks = []
    while any(w.poll() is None for w in writers):
        done = robot("kb", "check")
        checks.append((done.returncode, [x for x in done.stdout.splitlines() if x.startswith("problem")], done.stderr[-600:]))
    assert [w.wait() for w in writers] == [0, 0, 0]
    bad = [c for c in checks if c[0] != 0]
    assert checks and not bad, "\n".join(x for c in bad for x in c[1])
    assert robot("kb", "check").returncode == 0


def piece_part(iri: str) -> str:
    return iri[len("https://w3id.org/pmk/store/part/"):].rsplit("/", 2)[0]


def piece_key(url: str) -> str:
    """A quads bucket that holds scene rows (one of the 128)."""
    rows = Endpoint.at(url).rows(f"SELECT ?x WHERE {{ GRAPH <{remote.PRIVATE}> {{ ?x {remote.DATA} ?d }} }}")
    return sorted(piece_part(r["x"]) for r in rows if "/part/quads/" in r["x"])[0].split("/")[1]

