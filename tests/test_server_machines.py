"""A server KB read and written from several machines: each "machine" is a pmk process with a
cache directory of its own (its copy of the KB, its closure cache), or with no copy at all
(PMK_KB_REPLICA=off), as robots on different computers run it. A KB is readable by any of them
from its first write, whatever path that write took (one commit request, staging, `kb init`,
`kb import`)."""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import PMK

OUT = tempfile.gettempdir()  # not the source tree: run as the installed pmk
READS = [["list", "objects"], ["query", "spatial"], ["query", "features", "wineglass01"], ["reach", "wineglass01"],
         ["feasible", "can01"], ["kb", "check"]]


class Machine:
    """pmk as run on one computer: its own cache directory (None: no local copy at all)."""

    def __init__(self, root: Path | None, url: str, **env: str) -> None:
        self.url = url
        self.env = {**os.environ, **env}
        if root is None:
            self.env["PMK_KB_REPLICA"] = "off"
        else:
            root.mkdir(parents=True, exist_ok=True)
            self.env["XDG_CACHE_HOME"] = str(root)

    def __call__(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run([PMK, *args, "--kb", self.url], capture_output=True, text=True, env=self.env, timeout=300, cwd=OUT)

    def answers(self) -> dict[str, object]:
        out = {}
        for args in READS:
            done = self(*args, "--json")
            assert done.returncode in (0, 1), (args, done.stderr)
            out[" ".join(args)] = (done.returncode, _without_kb(json.loads(done.stdout)))
        return out


def _without_kb(data):
    if isinstance(data, dict):
        return {k: _without_kb(v) for k, v in data.items() if k not in ("kb", "seconds")}
    if isinstance(data, list):
        return [_without_kb(v) for v in data]
    return data


def _first_writes(scene_file) -> dict[str, tuple[list[str], dict[str, str]]]:
    return {
        "one request": (["assert", scene_file("serve-wineglass")], {}),
        "staged": (["assert", scene_file("serve-wineglass")], {"PMK_KB_INLINE": "200"}),  # every triple through staging
        "kb init": (["kb", "init"], {}),
    }


@pytest.mark.parametrize("first", ["one request", "staged", "kb init"])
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
