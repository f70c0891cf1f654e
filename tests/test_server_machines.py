"""A server KB read and written from several machines: each "machine" is a pmk process with a
cache directory of its own (its copy of the KB, its closure cache), or with no copy at all
(PMK_KB_REPLICA=off), as robots on different computers run it. A KB is readable by any of them
from its first write, whatever path that write took (one commit request, staging, `kb init`,
`kb import`)."""

from __future__ import annotations

import json
import subprocess
import tempfile

import pytest
from servers import Machine

from conftest import PMK

pytestmark = pytest.mark.long_on("virtuoso")  # its Oxigraph runs are in the quick suite

OUT = tempfile.gettempdir()  # not the source tree: run as the installed pmk

def _first_writes(scene_file) -> dict[str, tuple[list[str], dict[str, str]]]:
    return {
        "one request": (["assert", scene_file("serve-wineglass")], {}),
        "staged": (["assert", scene_file("serve-wineglass")], {"PMK_KB_INLINE": "200"}),  # every triple through staging
        "kb init": (["kb", "init"], {}),
    }


# the one-request path in the quick suite, the others (staging, kb init) in the long runs
@pytest.mark.parametrize("first", ["one request", pytest.param("staged", marks=pytest.mark.long), pytest.param("kb init", marks=pytest.mark.long)])
def test_a_new_kb_is_read_from_another_machine(url, scene_file, tmp_path, first):
    args, env = _first_writes(scene_file)[first]
    robot1 = Machine(tmp_path / "robot1", url, **env)
    done = robot1(*args)
    assert done.returncode == 0, done.stderr
    if first == "kb init":
        assert robot1("assert", scene_file("serve-wineglass")).returncode == 0
    mine = robot1.answers()
    assert mine["kb check"][0] == 0, mine["kb check"]
    for other in (Machine(tmp_path / "robot2", url), Machine(None, url)):
        assert other.answers() == mine
    # robot 2 writes from its own copy; robot 1 and a machine with no copy read it
    robot2 = Machine(tmp_path / "robot2", url)
    assert robot2("assert", scene_file("serve-coffee")).returncode == 0
    seen = {r["id"] for r in json.loads(robot1("list", "objects", "--json").stdout)}
    assert "cup01" in seen
    assert Machine(None, url).answers() == robot1.answers() == robot2.answers()


def test_a_kb_imported_into_a_server_is_read_from_another_machine(url, kb, scene_file, tmp_path):
    local = subprocess.run([PMK, "assert", scene_file("serve-wineglass"), "--kb", str(kb)], capture_output=True, text=True, cwd=OUT)
    assert local.returncode == 0, local.stderr
    dump = tmp_path / "kb.nq"
    assert subprocess.run([PMK, "kb", "export", "--out", str(dump), "--kb", str(kb)], cwd=OUT).returncode == 0
    robot1 = Machine(tmp_path / "robot1", url)
    done = robot1("kb", "import", str(dump))
    assert done.returncode == 0, done.stderr
    assert Machine(tmp_path / "robot2", url).answers() == Machine(None, url).answers() == robot1.answers()


def test_deleting_the_copy_loses_nothing(url, scene_file, tmp_path):
    import shutil

    robot = Machine(tmp_path / "robot", url)
    assert robot("assert", scene_file("serve-wineglass")).returncode == 0
    before = robot.answers()
    shutil.rmtree(tmp_path / "robot")  # docs/shared-kb.md: "the copy may be deleted at any time"
    assert Machine(tmp_path / "robot", url).answers() == before
