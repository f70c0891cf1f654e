"""`pmk assert --follow`: a stream of perception, one write per document, each seen by readers
as soon as it is written; a bad document is skipped and told; Ctrl-C ends it cleanly."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from conftest import Run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ENV = {**os.environ, "PMK_LAB": "ioc-lab"}


def _cup(name: str, x: float) -> str:
    return json.dumps({"pmk": 1, "objects": [{"id": name, "class": "Cup", "pose": {"position": [x, 0.1, 0.8]}}]})


def _ids(kb) -> set[str]:
    return {o["id"] for o in Run(kb).json("list", "objects")}


def test_each_document_is_a_write_and_a_bad_one_is_skipped(tmp_path):
    kb = tmp_path / "s.kb"
    stream = "\n---\n".join(["pmk: 1\nobjects:\n- {id: c1, class: Cup, pose: {position: [0.3, 0.1, 0.8]}}",
                             "pmk: 1\nobjects:\n- {id: c2, class: Nope, pose: {position: [0.3, 0.1, 0.8]}}",
                             "pmk: 1\nobjects:\n- {id: c1, class: Cup, pose: {position: [0.4, 0.1, 0.8]}}"]) + "\n"
    done = subprocess.run([sys.executable, "-m", "pmk_cli", "assert", "--follow", "-", "--kb", str(kb), "--json"],
                          input=stream, capture_output=True, text=True, env=ENV, cwd=tempfile.gettempdir())
    assert done.returncode == 1, done.stderr  # a document was refused; the others are written
    summary = json.loads(done.stdout)
    assert (summary["documents"], summary["writes"]) == (3, 2)
    assert summary["refused"][0]["documents"] == [2] and "Nope" in summary["refused"][0]["error"]
    assert "document 2:" in done.stderr and "nothing written, following on" in done.stderr
    features = Run(kb).json("query", "features", "c1")
    assert features["position"][0] == 0.4  # the later document's pose
    assert "c2" not in _ids(kb)


def test_json_lines_and_echo_documents(tmp_path):
    kb, once = tmp_path / "f.kb", tmp_path / "o.kb"
    lines = "\n".join([_cup("c1", 0.3), _cup("c2", 0.5)]) + "\n"
    done = subprocess.run([sys.executable, "-m", "pmk_cli", "assert", "--follow", "-", "--kb", str(kb)], input=lines,
                          capture_output=True, text=True, env=ENV, cwd=tempfile.gettempdir())
    assert done.returncode == 0, done.stderr
    assert {"c1", "c2"} <= _ids(kb)
    echo = str(EXAMPLES / "ar_pose_marker.txt")  # two rostopic echo documents
    assert Run(kb)("assert", "--follow", echo).exit_code == 0
    assert Run(once)("assert", echo).exit_code == 0
    assert {o["id"] for o in Run(kb).json("list", "objects")} - {"c1", "c2"} == _ids(once)


def test_readers_see_each_write_while_the_stream_runs_and_ctrl_c_ends_it(tmp_path):
    kb = tmp_path / "live.kb"
    follower = subprocess.Popen([sys.executable, "-m", "pmk_cli", "assert", "--follow", "-", "--kb", str(kb)],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, cwd=tempfile.gettempdir())
    try:
        for i, name in enumerate(["c1", "c2"]):
            follower.stdin.write(_cup(name, 0.3 + 0.1 * i) + "\n")
            follower.stdin.flush()
            deadline = time.monotonic() + 30
            while not (kb.exists() and name in _ids(kb)):  # written while the stream is still open
                assert time.monotonic() < deadline and follower.poll() is None
                time.sleep(0.1)
        follower.send_signal(signal.SIGINT)
        out, err = follower.communicate(timeout=30)
    finally:
        follower.kill()
    assert follower.returncode == 0, err
    assert "stopped by Ctrl-C after 2 writes" in err and "holds every write above" in err
    assert "Traceback" not in err


def test_rate_writes_what_arrived_meanwhile_together(tmp_path):
    kb = tmp_path / "r.kb"
    lines = "".join(_cup(f"c{i}", 0.2 + 0.05 * i) + "\n" for i in range(6))
    done = subprocess.run([sys.executable, "-m", "pmk_cli", "assert", "--follow", "-", "--rate", "0.5", "--kb", str(kb), "--json"],
                          input=lines, capture_output=True, text=True, env=ENV, cwd=tempfile.gettempdir())
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["documents"] == 6 and 1 <= summary["writes"] < 6
    assert {f"c{i}" for i in range(6)} <= _ids(kb)
    bad = Run(kb)("assert", "--follow", "-", "--rate", "0")
    assert bad.exit_code == 2 and "--rate takes writes per second" in bad.output
