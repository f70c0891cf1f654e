"""What a newcomer tripped over (issue 39), each as they hit it, in a kitting cell of the test's
own (tests/data/kitting: a UR10-sized arm, a parts bench, a kit table, a wrist camera that
observes both surfaces)."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import Run, asserted

LAB = Path(__file__).parent / "data" / "kitting" / "kit-lab.yaml"


@pytest.fixture
def kit(tmp_path) -> Run:
    return asserted(tmp_path, "kit", f"pmk: 1\nlab: {LAB}\nobjects:\n"
                    "  - {id: bearing01, class: Bearing, pose: {position: [0.6, 0.5, 0.8075]}}\n"
                    "  - {id: bearing02, class: Bearing, pose: {position: [0.6, -0.5, 0.8075]}}\n")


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


TRAYS = (f"pmk: 1\nlab: {LAB}\nobjects:\n"
         "  - {id: tray01, class: Tray, pose: {position: [0.45, -0.5, 0.825]}}\n"   # on STAGING, partsBench
         "  - {id: tray02, class: Tray, pose: {position: [0.6, 0.5, 0.825]}}\n"     # on KIT_OUT, kitTable
         "  - {id: bearing05, class: Bearing, pose: {position: [0.6, 0.5, 0.8125]}}\n"  # in tray02, on its 5 mm floor
         "  - {id: bearing01, class: Bearing, pose: {position: [0.75, -0.5, 0.8075]}}\n")


@pytest.fixture
def trays(tmp_path) -> Run:
    return asserted(tmp_path, "trays", TRAYS)


def test_a_part_in_a_tray_is_not_on_the_table_the_tray_stands_on(trays, tmp_path):
    """bearing05 lies in tray02 on a 5 mm floor: its bottom is within eps of kitTable's top, yet
    it is in the tray, not on the table, and the tray, not the part, occupies KIT_OUT. Moving
    the tray away (an incremental write) puts the part on the table; `why --not` says why not."""
    on = {(f["subject"], f["object"]) for f in trays.json("query", "spatial", "--relation", "on")}
    assert ("tray02", "kitTable") in on and ("bearing05", "kitTable") not in on, on
    assert ("bearing05", "tray02") in {(f["subject"], f["object"]) for f in trays.json("query", "spatial", "--relation", "inside")}
    regions = {r["region"]: r["occupied_by"] for r in trays.json("query", "placement", "tray01")["regions"]}
    assert regions["KIT_OUT"] == ["tray02"], regions
    why = trays("why", "--not", "bearing05", "on", "kitTable")
    assert why.exit_code == 0 and "bearing05 is inside tray02, which is on kitTable" in why.output, why.output
    # a dozen more parts, so that moving the tray is an incremental write
    more = tmp_path / "more.yaml"
    more.write_text("pmk: 1\nobjects:\n" + "".join(
        f"  - {{id: part{k}, class: Bearing, pose: {{position: [{0.35 + 0.06 * k:.2f}, -0.35, 0.8075]}}}}\n" for k in range(10)))
    assert trays("assert", str(more)).exit_code == 0
    away = tmp_path / "away.yaml"
    away.write_text("pmk: 1\nobjects:\n  - {id: tray02, class: Tray, pose: {position: [0.6, 0.42, 0.9]}}\n")  # lifted off
    assert trays("assert", str(away)).exit_code == 0
    assert ("bearing05", "kitTable") in {(f["subject"], f["object"]) for f in trays.json("query", "spatial", "--relation", "on")}
    assert trays.json("kb", "check")["ok"] is True  # the delta equals a fresh computation


def test_a_blocker_that_is_not_movable_is_named_so_not_untagged(trays):
    """tray01 (a Container, not a MovableObject) stands on STAGING and is tagged STAGING and
    KIT_OUT: the no-plan reason says it is not movable, not that it has no tagged region."""
    result = trays("plan", "kitBearing", "bearing01", "--to", "STAGING")
    assert result.exit_code == 1, result.output
    assert "tray01, which is not a MovableObject (a Tray)" in result.output, result.output
    assert "no placement region is tagged" not in result.output, result.output


def test_five_problems_are_named_at_once_the_class_typo_too(kit, tmp_path):
    """A scene with four field problems and a class typo: one refusal names all five, in the
    file's order, and the knowledge base is as it was."""
    scene = tmp_path / "five.yaml"
    scene.write_text("pmk: 1\nobjects:\n"
                     "  - {id: bearing03, class: Bearing, pose: {position: [0.6, 0.5]}}\n"
                     "  - {id: bearing04, class: Bearing, pose: {position: [0.6, -0.5, 0.8075], rpy: [0, 0]}}\n"
                     "  - {id: bearing05, class: Bearing, mass: -1, pose: {position: [0.5, 0.5, 0.8075]}}\n"
                     "  - {id: bearing06, class: Bearing, colour: red, pose: {position: [0.7, 0.5, 0.8075]}}\n"
                     "  - {id: bearing07, class: Bearng, pose: {position: [0.4, 0.5, 0.8075]}}\n")
    before = kit.json("kb", "check")
    result = kit("assert", str(scene))
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip().startswith("- ") and "five.yaml: object" in line]
    assert [line.split("object '")[1].split("'")[0] for line in lines] == [f"bearing0{k}" for k in range(3, 8)], result.output
    assert "got a list of 2" in lines[0] and "unknown class 'Bearng' (did you mean 'Bearing'?)" in lines[4], result.output
    assert kit.json("kb", "check") == before


def test_five_problems_in_a_first_assert_leave_no_knowledge_base(tmp_path):
    scene = tmp_path / "five.yaml"
    scene.write_text(f"pmk: 1\nlab: {LAB}\nobjects:\n"
                     "  - {id: bearing01, class: Bearing, pose: {position: [0.6, 0.5]}}\n"
                     "  - {id: bearing02, class: Bearng, pose: {position: [0.4, 0.5, 0.8075]}}\n")
    run = Run(tmp_path / "new.kb")
    result = run("assert", str(scene))
    assert result.exit_code == 2 and "unknown class 'Bearng'" in result.output and "got a list of 2" in result.output, result.output
    assert not (tmp_path / "new.kb").exists()


MILLIMETRES = ("pmk: 1\nobjects:\n"
               "  - {id: bearing03, class: Bearing, mass: 120, pose: {position: [450, -300, 7.5]}, size: [52, 52, 15]}\n"
               "  - {id: bearing04, class: Bearing, pose: {position: [0.6, 0.45, 0.8075], rpy: [0, 0, 90]}}\n"
               "  - {id: bearing05, class: Bearing, pose: {position: [0.4, 0.5, 0.8075]}}\n"
               "  - {id: bearing06, class: Bearing, pose: {position: [0.41, 0.505, 0.8075]}}\n")


def test_likely_mistakes_are_warned_of_naming_the_object_and_field(kit, tmp_path):
    """A scene in millimetres, rpy in degrees, two bearings in one place: accepted, each with a
    warning that names the object and the field; a plain scene (the fixture's) has none."""
    scene = tmp_path / "mm.yaml"
    scene.write_text(MILLIMETRES)
    result = kit("assert", str(scene))
    assert result.exit_code == 0, result.output
    warned = [line for line in result.stderr.splitlines() if line.startswith("pmk: warning:")]
    fields = [(w.split("object '")[1].split("'")[0], w.split("field '")[1].split("'")[0]) for w in warned]
    assert fields == [("bearing03", "pose.position"), ("bearing03", "size"), ("bearing04", "pose.rpy"), ("bearing05", "pose.position")], warned
    assert "positions are in metres (is the scene in millimetres?)" in warned[0]
    assert "52 m across, larger than any furniture (the largest, kitTable, is 0.8 m)" in warned[1]
    assert "90 rad is more than a full turn (2π): rpy is in radians (90° would be 1.571)" in warned[2]
    assert "its box and bearing06's share" in warned[3] and "--refuse-doubtful makes this an error" in warned[0]


def test_refuse_doubtful_makes_them_errors_and_changes_nothing(kit, tmp_path):
    scene = tmp_path / "mm.yaml"
    scene.write_text(MILLIMETRES)
    before = kit.json("kb", "check")
    result = kit("assert", str(scene), "--refuse-doubtful")
    assert result.exit_code == 2 and "refused: 4 problems found, nothing was changed" in result.output, result.output
    assert kit.json("kb", "check") == before


def test_no_doubt_of_a_part_in_a_tray_or_a_plain_scene(trays, tmp_path):
    """A Container's content shares its box, and things side by side on a bench share none."""
    scene = tmp_path / "again.yaml"
    scene.write_text(TRAYS.replace(f"lab: {LAB}\n", ""))
    result = trays("assert", str(scene), "--refuse-doubtful")
    assert result.exit_code == 0 and "warning" not in result.stderr, result.output


def test_tail_follows_a_log_that_grows_until_ctrl_c(kit, tmp_path):
    """`pmk assert --follow LOG --tail`: documents appended after the start are written, as
    `tail -F` would show them, a line written in two parts once whole; Ctrl-C ends it."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    log = tmp_path / "detections.log"
    log.write_text(json.dumps({"pmk": 1, "objects": [{"id": "bearing01", "pose": {"position": [0.61, 0.5, 0.8075]}}]}) + "\n")

    def x_of(name: str) -> float:
        return kit.json("query", "features", name)["position"][0]

    def waits_for(name: str, x: float) -> None:
        deadline = time.monotonic() + 20
        while abs(x_of(name) - x) > 1e-9:
            assert time.monotonic() < deadline and proc.poll() is None, proc.communicate(timeout=5)
            time.sleep(0.2)

    proc = subprocess.Popen([sys.executable, "-m", "pmk_cli", "assert", "--follow", str(log), "--tail", "--kb", str(kit.kb)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        waits_for("bearing01", 0.61)
        line = json.dumps({"pmk": 1, "objects": [{"id": "bearing02", "pose": {"position": [0.63, -0.5, 0.8075]}}]}) + "\n"
        with log.open("a") as f:  # the log grows after the end was reached, half a line at a time
            f.write(line[:20])
            f.flush()
            time.sleep(0.5)
            f.write(line[20:])
        waits_for("bearing02", 0.63)
        with log.open("a") as f:  # a YAML document begun, its closing '---' not yet written
            f.write("pmk: 1\nobjects:\n  - {id: bearing01, pose: {position: [0.65, 0.5, 0.8075]}}\n")
        time.sleep(0.8)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
        assert proc.returncode in (0, 130), (proc.returncode, err)
        assert "stopped by Ctrl-C after 2 writes" in err, err
        assert "the last document had begun but not ended (no '---' line after it yet): it was not written" in err, err
    finally:
        if proc.poll() is None:
            proc.kill()
    assert os.path.exists(log)


def test_tail_needs_a_file(kit):
    result = kit("assert", "--follow", "-", "--tail")
    assert result.exit_code == 2 and "--tail reads a file as it grows" in result.output, result.output


def _ur10_lab(tmp_path, urdf: str) -> Path:
    lab = tmp_path / "ur10-cell.yaml"
    lab.write_text(f"pmk-lab: 1\nlab: ur10-cell\nrobots:\n  ur10:\n    arms:\n      ur10_arm:\n        urdf: {urdf}\n"
                   "        base_link: base_link\n        tip_link: tool0\n        payload: 10.0\n        resolution: 0.2\n")
    return lab


def test_an_unfound_package_names_the_folder_it_is_installed_in(tmp_path, monkeypatch):
    """The UR10 of example-robot-data (pip), named package://: with no package path given, the
    refusal names PMK_PACKAGE_PATH and the cmeel.prefix/share folder that holds it."""
    import site

    share = next((Path(r) / "cmeel.prefix" / "share" for r in site.getsitepackages()
                  if (Path(r) / "cmeel.prefix" / "share" / "example-robot-data").is_dir()), None)
    if share is None:
        pytest.skip("example-robot-data is not installed (the test extra has it)")
    monkeypatch.delenv("PMK_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    lab = _ur10_lab(tmp_path, "package://example-robot-data/robots/ur_description/urdf/ur10_robot.urdf")
    result = _lab_check(lab)
    assert result.exit_code == 2, result.output
    assert f"it is installed in {share}: give --package-path {share} (or PMK_PACKAGE_PATH={share})" in result.output, result.output
    monkeypatch.setenv("PMK_PACKAGE_PATH", str(share))
    assert _lab_check(lab).exit_code == 0


def test_a_xacro_file_with_no_macros_is_read_as_the_urdf_it_is(tmp_path, monkeypatch):
    import site

    urdf = next((Path(r) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur10_robot.urdf"
                 for r in site.getsitepackages()
                 if (Path(r) / "cmeel.prefix" / "share" / "example-robot-data").is_dir()), None)
    if urdf is None:
        pytest.skip("example-robot-data is not installed (the test extra has it)")
    plain = tmp_path / "ur10.urdf.xacro"
    plain.write_bytes(urdf.read_bytes())
    result = _lab_check(_ur10_lab(tmp_path, str(plain)))
    assert result.exit_code == 0, result.output
    macros = tmp_path / "macro.urdf.xacro"
    macros.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="a" value="1"/></robot>')
    refused = _lab_check(_ur10_lab(tmp_path, str(macros)))
    assert refused.exit_code == 2 and "expand it first: `xacro" in refused.output, refused.output


def _lab_check(lab: Path):
    from typer.testing import CliRunner

    from pmk_cli.cli import app

    return CliRunner().invoke(app, ["lab", "check", str(lab)], catch_exceptions=False)


def test_target_scene_matching_says_which_objects_their_regions_rule_out(kit, tmp_path):
    """Two unnamed bearings in a target scene; of the KB's two, bearing01 has a tagged region
    (the lab's `regions: [STAGING]`): the refusal names it and why, not only 'the KB 1'."""
    target = tmp_path / "target.yaml"
    target.write_text("pmk: 1\nobjects:\n"
                      "  - {id: part_a, class: Bearing, pose: {position: [0.5, 0.45, 0.8075]}}\n"
                      "  - {id: part_b, class: Bearing, pose: {position: [0.7, 0.45, 0.8075]}}\n")
    result = kit("plan", "--goal", str(target))
    assert result.exit_code == 2, result.output
    text = " ".join(result.output.split())
    assert "and the KB 1 that may take their places: bearing02" in text, text
    assert "bearing01 is of that class but placement regions are tagged for it (the class's `placement:` in the lab" in text, text


def test_hints_name_this_labs_arms_and_objects(kit):
    """`pmk reach --placement` without --arm, in the kitting cell: the hint names ur10_arm, not
    the case study's yumi_left_arm."""
    result = kit("reach", "--placement")
    assert result.exit_code == 2 and "pmk reach --arm ur10_arm --placement" in result.output, result.output
    assert "yumi" not in result.output
    result = kit("reach")
    assert result.exit_code == 2 and "pmk reach bearing01" in result.output and "wineglass01" not in result.output, result.output


def _svg_ids(path: Path) -> set[str]:
    import xml.etree.ElementTree as ET

    return {e.get("id") for e in ET.parse(path).getroot().iter() if e.get("id")}


def test_show_around_a_bench_draws_that_part_of_the_cell(kit, tmp_path):
    """A zoom: `--around partsBench` frames the bench (the UR10's 1.3 m reach no longer makes
    it small): what stands on it is drawn and named, what stands on the kit table is not."""
    pytest.importorskip("matplotlib")
    out = tmp_path / "bench.svg"
    data = kit.json("show", "--around", "partsBench", "--out", str(out))
    assert "partsBench" in data["elements"] and "bearing02" in data["elements"] and "bearing01" not in data["elements"], data
    ids = _svg_ids(out)
    assert {"partsBench", "bearing02", "bearing02.label"} <= ids and "bearing01" not in ids
    typo = kit("show", "--around", "partsBnch", "--out", str(out))
    assert typo.exit_code == 2 and "did you mean partsBench?" in typo.output, typo.output


def test_a_box_stacked_on_another_is_outlined_and_named_from_above(tmp_path):
    pytest.importorskip("matplotlib")
    scene = tmp_path / "stack.yaml"
    scene.write_text(f"pmk: 1\nlab: {LAB}\nobjects:\n"
                     "  - {id: box1, class: Bearing, pose: {position: [0.5, 0.5, 0.8075]}, size: [0.1, 0.1, 0.015]}\n"
                     "  - {id: box2, class: Bearing, pose: {position: [0.5, 0.5, 0.8225]}, size: [0.1, 0.1, 0.015]}\n")
    run = Run(tmp_path / "stack.kb")
    assert run("assert", str(scene)).exit_code == 0
    out = tmp_path / "stack.svg"
    assert run("show", "--out", str(out)).exit_code == 0
    import xml.etree.ElementTree as ET

    root = ET.parse(out).getroot()
    label = next(e for e in root.iter() if e.get("id") == "box1.label")
    assert "box1 (under box2)" in " ".join("".join(label.itertext()).split())
    assert "box1.under" in _svg_ids(out) and "box2.under" not in _svg_ids(out)


def test_a_crowded_picture_leaves_names_out_and_says_so(tmp_path, monkeypatch):
    """Past LABELLED objects in the frame their names are left out (they would cover one
    another; at 2,000 they were most of the 6.9 s), with a warning; every element keeps its id."""
    pytest.importorskip("matplotlib")
    from pmk_cli.picture import draw

    monkeypatch.setattr(draw, "LABELLED", 10)
    scene = tmp_path / "many.yaml"
    scene.write_text(f"pmk: 1\nlab: {LAB}\nobjects:\n" + "".join(
        f"  - {{id: part{k:02d}, class: Bearing, pose: {{position: [{0.35 + 0.1 * (k % 6):.2f}, {0.35 + 0.1 * (k // 6):.2f}, 0.8075]}}}}\n"
        for k in range(12)))
    run = Run(tmp_path / "many.kb")
    assert run("assert", str(scene)).exit_code == 0
    out = tmp_path / "many.svg"
    result = run("show", "--out", str(out))
    assert result.exit_code == 0 and "12 objects in the picture: their names are left out (more than 10" in result.stderr, result.output
    ids = _svg_ids(out)
    assert {f"part{k:02d}" for k in range(12)} <= ids and not {f"part{k:02d}.label" for k in range(12)} & ids
    zoomed = run("show", "--around", "part00", "--margin", "0.02", "--out", str(out))
    assert zoomed.exit_code == 0 and "left out" not in zoomed.stderr and "part00.label" in _svg_ids(out), zoomed.output


RESTOCK = Path(__file__).parent / "data" / "restock"  # a newcomer's shelf cell (a crate, cans lying, boxes stacked)


def test_a_set_aside_object_is_not_put_back_where_the_next_one_goes(tmp_path):
    """The shelf cell's goal `can01 to P2` (snack03 retracted): snack01 goes aside to the upper
    shelf's region, where can03 lies; can03 was set aside within that same place, so the plan
    did not replay (exit 3). Now it is set aside outside it, and the plan replays."""
    run = Run(tmp_path / "restock.kb")
    assert run("assert", str(RESTOCK / "delivery.yaml")).exit_code == 0
    assert run("retract", "snack03").exit_code == 0
    goal = tmp_path / "g5.yaml"
    goal.write_text("pmk-goal: 1\ngoal:\n  - {object: can01, region: P2}\n")
    result = run("plan", "--goal", str(goal), "--json")
    assert result.exit_code == 0, result.output
    import json

    steps = json.loads(result.stdout)["plan"]
    assert steps[-1]["object"] == "can01" and steps[-1]["to"] == "P2", steps


def test_a_quarter_pitch_reads_as_one_not_as_gimbal_noise():
    """A box laid on its side by a quarter turn about y is rpy (0, pi/2, 0), not (pi, pi/2, pi):
    the picture's legend said the latter (a newcomer's shelf)."""
    import math
    import random

    from pmk_cli.situation.geometry import quat_from_rpy, rpy_of

    assert [round(v, 6) for v in rpy_of((0.0, 0.707108, 0.0, 0.707105))] == [0.0, round(math.pi / 2, 6), 0.0]
    rng = random.Random(7)
    for _ in range(500):
        rpy = (rng.uniform(-math.pi, math.pi), rng.choice([rng.uniform(-1.5, 1.5), math.pi / 2, -math.pi / 2]), rng.uniform(-math.pi, math.pi))
        q = quat_from_rpy(*rpy)
        back = quat_from_rpy(*rpy_of(q))
        assert min(max(abs(a - b) for a, b in zip(q, back)), max(abs(a + b) for a, b in zip(q, back))) < 1e-9, rpy


def test_a_class_typo_is_listed_where_its_object_is(kit, tmp_path):
    """The knowledge base's problems (a class typo) and the file's own (a short position) in
    the file's order, not the file's first."""
    scene = tmp_path / "two.yaml"
    scene.write_text("pmk: 1\nobjects:\n"
                     "  - {id: bearing08, class: Bearng, pose: {position: [0.4, 0.5, 0.8075]}}\n"
                     "  - {id: bearing09, class: Bearing, pose: {position: [0.6, 0.5]}}\n")
    result = kit("assert", str(scene))
    lines = [line for line in result.output.splitlines() if "two.yaml: object" in line]
    assert result.exit_code == 2 and ["bearing08" in lines[0], "bearing09" in lines[1]] == [True, True], result.output


def test_a_push_weighs_what_slides_along(tmp_path):
    """The shelf cell's crate holds two 0.4 kg cans: pushing it slides them too, so the force is
    friction x (0.8 + 0.8 kg) x g, not the empty crate's (4.71 N, a newcomer's finding)."""
    run = Run(tmp_path / "restock.kb")
    assert run("assert", str(RESTOCK / "delivery.yaml")).exit_code == 0
    push = next(a for a in run.json("feasible", "crate01")["actions"] if a["action"] == "push")
    assert push["feasible"] and push["figures"] == ["9.42 N of the 20 N push force (0.8 kg + 0.8 kg on or in it)"], push
    stacked = next(a for a in run.json("feasible", "snack01")["actions"] if a["action"] == "push")
    assert stacked["figures"] == ["2.45 N of the 20 N push force (0.25 kg + 0.25 kg on or in it)"], stacked


def test_why_not_occupies_says_which_condition_fails(trays):
    """`why --not bearing05 occupies KIT_OUT`: not "nothing asserts it" but the occupancy's own
    conditions, down to the tray bearing05 rests in."""
    result = trays("why", "--not", "bearing05", "occupies", "KIT_OUT")
    assert result.exit_code == 0, result.output
    assert "bearing05 is not on kitTable, the surface of KIT_OUT" in result.output, result.output
    assert "bearing05 is inside tray02, which is on kitTable" in result.output and "nothing asserts" not in result.output, result.output
