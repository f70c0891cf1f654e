"""What a newcomer tripped over (issue 39), each as they hit it, in a kitting cell of the test's
own (tests/data/kitting: a UR10-sized arm, a parts bench, a kit table, a wrist camera that
observes both surfaces)."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import Run

LAB = Path(__file__).parent / "data" / "kitting" / "kit-lab.yaml"


@pytest.fixture
def kit(tmp_path) -> Run:
    scene = tmp_path / "parts.yaml"
    scene.write_text(f"pmk: 1\nlab: {LAB}\nobjects:\n"
                     "  - {id: bearing01, class: Bearing, pose: {position: [0.6, 0.5, 0.8075]}}\n"
                     "  - {id: bearing02, class: Bearing, pose: {position: [0.6, -0.5, 0.8075]}}\n")
    run = Run(tmp_path / "kit.kb")
    result = run("assert", str(scene))
    assert result.exit_code == 0, result.output
    return run


def test_a_sensor_that_observes_two_surfaces_sees_both(kit):
    """wristCam observes partsBench and kitTable: bearing01, on the kit table, is seen by it
    without the overhead camera (which observes the bench only)."""
    data = kit.json("query", "perception", "--object", "bearing01", "--without", "overheadCam")
    assert [s["sensor"] for s in data["sensors"]] == ["wristCam"], data
    wrist = data["sensors"][0]
    assert wrist["regions"] == ["kitTable", "partsBench"] and wrist["region"] == "kitTable, partsBench"
    both = kit.json("query", "perception", "--object", "bearing02")
    assert sorted(s["sensor"] for s in both["sensors"]) == ["overheadCam", "wristCam"]
    only = kit.json("query", "perception", "--object", "bearing01")
    assert [s["sensor"] for s in only["sensors"]] == ["wristCam"]
    assert any("not on or above partsBench" in e["reason"] for e in only["excluded"] if e["sensor"] == "overheadCam")


def test_a_typo_in_retract_gets_the_closest_names(kit):
    result = kit("retract", "bearing9")
    assert result.exit_code == 2 and "did you mean bearing01 or bearing02?" in result.output, result.output


def test_a_missing_scene_file_says_check_the_path(kit, tmp_path):
    result = kit("assert", str(tmp_path / "nothere.yaml"))
    assert result.exit_code == 2 and "check the path" in result.output and "fix the listed fields" not in result.output, result.output


def test_reach_in_a_kb_with_no_robot_says_how_to_describe_one(tmp_path, monkeypatch):
    monkeypatch.delenv("PMK_LAB", raising=False)  # the metaontology alone: no robot
    scene = tmp_path / "bare.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: box1, class: Artifact, pose: {position: [0.5, 0, 0.05]}, size: [0.1, 0.1, 0.1]}\n")
    run = Run(tmp_path / "bare.kb")
    assert run("kb", "init").exit_code == 0 and run("assert", str(scene)).exit_code == 0
    for args in (["reach", "box1"], ["feasible", "box1"]):
        result = run(*args)
        assert result.exit_code == 2 and "has no robot" in result.output and "lab-format.md" in result.output, (args, result.output)


def test_ctrl_c_is_heard_while_a_fifos_writer_keeps_it_open(kit, tmp_path):
    """`pmk assert --follow FIFO`: Ctrl-C ends it at once, not when the writer closes."""
    import os
    import signal
    import subprocess
    import sys
    import time

    fifo = tmp_path / "stream.fifo"
    os.mkfifo(fifo)
    proc = subprocess.Popen([sys.executable, "-m", "pmk_cli", "assert", "--follow", str(fifo), "--kb", str(kit.kb)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)  # the installed pmk, not the tree's
    writer = os.open(fifo, os.O_WRONLY)  # the writer stays: the stream has not ended
    try:
        os.write(writer, b'{"pmk": 1, "objects": [{"id": "bearing01", "pose": {"position": [0.62, 0.5, 0.8075]}}]}\n')
        time.sleep(2.5)  # started, reading (a write may be under way: Ctrl-C is heard in either)
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        out, err = proc.communicate(timeout=10)
        assert time.monotonic() - start < 5, err
        assert proc.returncode in (0, 130), (proc.returncode, err)
    finally:
        os.close(writer)
        if proc.poll() is None:
            proc.kill()


def test_an_empty_goal_says_it_is_empty(kit, tmp_path):
    goal = tmp_path / "goal.yaml"
    goal.write_text("pmk-goal: 1\ngoal: []\n")
    result = kit("plan", "--goal", str(goal))
    assert result.exit_code == 2 and "an empty list: there is nothing to plan for" in result.output, result.output
