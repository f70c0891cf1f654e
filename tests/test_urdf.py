"""Issue 26, a robot from its URDF: real descriptions (example-robot-data, from the package
index) give arms whose reach comes from their kinematics: points well inside and well outside
the published reach answer as published (Panda 0.855 m, UR5 0.85 m, xArm7 0.70 m from the
shoulder), a two-arm robot's arms each reach their own side, the gripper's opening is read off
the finger joints, and every command answers from the reach map the knowledge base holds."""

import json
import math
import shutil
import site
from pathlib import Path

import pytest

from conftest import Run

ROBOTS = next((p for root in site.getsitepackages() if (p := Path(root) / "cmeel.prefix" / "share" / "example-robot-data" / "robots").is_dir()),
              None)
pytestmark = pytest.mark.skipif(ROBOTS is None, reason="example-robot-data is not installed (the test extra has it)")
SHARE = str(ROBOTS.parents[1]) if ROBOTS else ""

# (arm, URDF, base link, tip link, shoulder height, published reach from the shoulder)
ARMS = [("panda_arm", "panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp", 0.333, 0.855),
        ("ur5_arm", "ur_description/urdf/ur5_robot.urdf", "base_link", "tool0", 0.089159, 0.85),
        ("xarm_arm", "xarm_description/urdf/xarm7.urdf", "link_base", "link_eef", 0.267, 0.70)]


def _lab(tmp_path: Path, arm: str, urdf: str, base: str, tip: str, extra: str = "") -> Path:
    """A lab of one URDF arm: 10 lines beyond the URDF, the robot at the world's origin (10 cm
    voxels: the published reach is tested well inside and well outside; the 5 cm maps'
    accuracy is bench/reach_map.py's)."""
    lab = tmp_path / f"{arm}.yaml"
    lab.write_text(f"""pmk-lab: 1
lab: {arm}-cell
robots:
  robot:
    arms:
      {arm}:
        urdf: package://example-robot-data/robots/{urdf}
        base_link: {base}
        tip_link: {tip}
        payload: 3.0
        resolution: 0.1
{extra}""")
    return lab


def _probe(tmp_path: Path, points: dict[str, tuple[float, float, float]]) -> Path:
    scene = tmp_path / "probes.yaml"
    scene.write_text("pmk: 1\nobjects:\n" + "".join(
        f"  - {{id: {name}, class: MovableObject, pose: {{position: [{x}, {y}, {z}]}}, size: [0.02, 0.02, 0.02]}}\n"
        for name, (x, y, z) in points.items()))
    return scene


@pytest.mark.parametrize(("arm", "urdf", "base", "tip", "shoulder", "reach"), ARMS)
def test_published_reach_answers_as_published(tmp_path, monkeypatch, arm, urdf, base, tip, shoulder, reach):
    monkeypatch.setenv("PMK_PACKAGE_PATH", SHARE)
    monkeypatch.delenv("PMK_LAB")
    lab = _lab(tmp_path, arm, urdf, base, tip)
    assert len(lab.read_text().splitlines()) - 1 <= 15  # a real URDF arm in at most 15 lines beyond the URDF
    inside, outside = 0.6 * reach, reach + 0.45  # well inside; beyond the arm and any tool on it
    points = {"near_ahead": (inside, 0, shoulder), "near_aside": (0, -inside, shoulder), "near_up": (0.2, 0.2, shoulder + inside),
              "far_ahead": (outside, 0, shoulder), "far_aside": (0, outside, shoulder), "far_up": (0, 0, shoulder + outside)}
    run = Run(tmp_path / "k.kb")
    done = run("assert", "--lab", str(lab), str(_probe(tmp_path, points)))
    assert done.exit_code == 0, done.output
    for name in points:
        answer = run.json("reach", name)
        assert (answer["arms"] == [arm]) == (not name.startswith("far")), (name, answer)
    why = run.json("feasible", "far_ahead", "--action", "push")["actions"][0]["reasons"]
    assert any("outside its reach map" in r and f"{math.hypot(outside, shoulder):.2f} m from the arm's base" in r for r in why), why


def test_a_two_arm_robot_from_one_urdf(tmp_path, monkeypatch):
    """Baxter: both arms from baxter.urdf, each its own chain; grippers from the finger joints."""
    monkeypatch.setenv("PMK_PACKAGE_PATH", SHARE)
    lab = tmp_path / "baxter.yaml"
    lab.write_text("""pmk-lab: 1
lab: baxter-cell
robots:
  baxter:
    pose: {position: [0.0, 0.0, 0.9]}
    arms:
      left:
        urdf: package://example-robot-data/robots/baxter_description/urdf/baxter.urdf
        base_link: left_arm_mount
        tip_link: left_gripper
        payload: 2.2
        resolution: 0.1
      right:
        urdf: package://example-robot-data/robots/baxter_description/urdf/baxter.urdf
        base_link: right_arm_mount
        tip_link: right_gripper
        payload: 2.2
        resolution: 0.1
""")
    run = Run(tmp_path / "b.kb")
    points = {"left_side": (0.3, 1.2, 1.0), "right_side": (0.3, -1.2, 1.0), "front": (0.6, 0.0, 1.0)}  # 0.22 m either side of the centre: the mounts
    assert run("assert", "--lab", str(lab), str(_probe(tmp_path, points))).exit_code == 0
    assert run.json("reach", "left_side")["arms"] == ["left"]
    assert run.json("reach", "right_side")["arms"] == ["right"]
    assert run.json("reach", "front")["arms"] == ["left", "right"]
    grippers = {a["id"]: a["gripper"] for a in run.json("list", "arms")}
    assert grippers == {"left": "left_gripper", "right": "right_gripper"}
    opening = run.json("query", "sparql", "SELECT ?a WHERE { ?g pmk:maxAperture ?a } LIMIT 1")[0]["a"]
    assert opening == pytest.approx(0.041666)  # two fingers of 0.020833 m travel each (a mimic)


def test_the_kb_answers_from_its_reach_map_without_the_urdf(tmp_path, monkeypatch):
    """The map is in the knowledge base: the URDF may be gone (another machine, a server KB);
    feasibility takes the Panda's gripper from its finger joints; the picture draws the map;
    the lab exported carries the map, and a KB given it answers the same."""
    copy = tmp_path / "panda.urdf"
    shutil.copy(ROBOTS / "panda_description" / "urdf" / "panda.urdf", copy)
    lab = tmp_path / "cell.yaml"
    lab.write_text("pmk-lab: 1\nlab: cell\nclasses:\n  Jar: {parent: MovableObject, size: [0.07, 0.07, 0.12], mass: 0.4, "
                   "grasp: [{part: body, width: 0.07}]}\nrobots:\n  panda:\n    arms:\n      arm:\n        urdf: panda.urdf\n"
                   "        base_link: panda_link0\n        tip_link: panda_hand_tcp\n        payload: 3.0\n")
    scene = tmp_path / "jar.yaml"
    scene.write_text("pmk: 1\nlab: cell.yaml\nobjects:\n  - {id: jar01, class: Jar, pose: {position: [0.5, 0.1, 0.06]}}\n")
    run = Run(tmp_path / "k.kb")
    assert run("assert", str(scene)).exit_code == 0
    copy.unlink()
    pick = run.json("feasible", "jar01", "--action", "pick")["actions"][0]
    assert pick["feasible"] and "body 0.07 m within the 0.08 m aperture" in pick["figures"][0]
    picture = tmp_path / "p.svg"
    assert run("show", "--out", str(picture)).exit_code == 0 and 'id="arm.reach"' in picture.read_text()
    side = tmp_path / "s.svg"
    assert run("show", "--view", "side", "--out", str(side)).exit_code == 0 and 'id="arm.reach"' in side.read_text()
    exported = tmp_path / "exported.yaml"
    exported.write_text(run("lab", "export").stdout)
    again, plain = Run(tmp_path / "again.kb"), tmp_path / "jar-only.yaml"  # the same scene, its lab given by --lab
    plain.write_text("pmk: 1\nobjects:\n  - {id: jar01, class: Jar, pose: {position: [0.5, 0.1, 0.06]}}\n")
    assert again("assert", "--lab", str(exported), str(plain)).exit_code == 0
    assert again.json("reach", "jar01") == run.json("reach", "jar01")


def test_urdf_problems_are_the_labs_with_key_paths(tmp_path, monkeypatch):
    monkeypatch.setenv("PMK_PACKAGE_PATH", SHARE)
    xacro = tmp_path / "robot.urdf"
    xacro.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="a" value="1"/></robot>')
    lab = tmp_path / "bad.yaml"
    lab.write_text("""pmk-lab: 1
lab: bad
robots:
  r:
    arms:
      a1: {urdf: robot.urdf, base_link: base, tip_link: tool}
      a2: {urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf, base_link: panda_link0, tip_link: panda_hand_tpc}
      a3: {urdf: package://nowhere/robot.urdf, base_link: b, tip_link: t}
      a4: {urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf, base_link: panda_link0, tip_link: panda_link8,
           reach: [{name: box, min: [0, 0, 0], max: [1, 1, 1]}]}
""")
    done = Run(tmp_path / "k.kb")("assert", "--lab", str(lab))
    assert done.exit_code == 2, done.output
    err = done.stderr
    assert "field 'robots.r.arms.a1.urdf'" in err and "xacro" in err and "expand it first: `xacro" in err
    assert "field 'robots.r.arms.a2.tip_link': no link 'panda_hand_tpc' in the URDF (did you mean 'panda_hand_tcp'?)" in err
    assert "field 'robots.r.arms.a3.urdf': no file 'package://nowhere/robot.urdf' on the package paths" in err, err
    assert "field 'robots.r.arms.a4.reach': give reach boxes or a urdf" in err
    assert not (tmp_path / "k.kb").exists()


def test_a_reach_map_is_built_once_per_urdf_and_chain(tmp_path, monkeypatch):
    from pmk_cli.kinematics import reachmap

    monkeypatch.setenv("PMK_PACKAGE_PATH", SHARE)
    arm, urdf, base, tip, *_ = ARMS[1]
    lab = _lab(tmp_path, arm, urdf, base, tip)
    for k in (1, 2):  # two knowledge bases of the same lab
        assert Run(tmp_path / f"{k}.kb")("assert", "--lab", str(lab)).exit_code == 0
    kept = list(reachmap.cache_dir().glob("*.json"))
    data = (ROBOTS / urdf).read_bytes()
    import numpy as np

    assert reachmap.cache_dir() / f"{reachmap.key(data, base, tip, np.eye(4), 0.1)}.json" in kept
    maps = {json.loads(Run(tmp_path / f"{k}.kb")("query", "sparql", "SELECT ?m WHERE { ?a pmk:reachMap ?m }", "--json").stdout)[0]["m"]
            for k in (1, 2)}
    assert len(maps) == 1  # the same map in both
