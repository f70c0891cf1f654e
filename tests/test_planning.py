"""Reasoning for planning: the case-study answers of ioc-lab.md, with their reasons; a second
robot from an ontology file; object state; unknown names."""

import json
import os
from pathlib import Path

import pytest

from conftest import GOLDEN, PREFIXES, Run, golden

ROBOT2 = Path(__file__).parent / "data" / "single-arm-robot.ttl"
ARMS = ("yumi_left_arm", "yumi_right_arm")
MOVABLE = ("box01", "can01", "cup01", "wineglass01")


def _answers(run: Run, scene: str) -> dict:
    """The decisions of the case study, in one small sorted document."""
    perceived = {f["subject"] for f in run.json("query", "spatial")} & set(MOVABLE)
    out = {
        "reach": {o: run.json("reach", o)["arms"] for o in sorted(perceived)},
        "placement_by_arm": {a: run.json("reach", "--arm", a, "--placement")["regions"] for a in ARMS},
        "placement": {o: {r["region"]: {"occupied_by": r["occupied_by"], "free": r["free"], "arms": r["arms"]}
                          for r in run.json("query", "placement", o)["regions"]}
                      for o in sorted(perceived) if o != "box01"},
        "feasible": {o: {a["action"]: [a["feasible"], a["arms"], a["reasons"]] for a in run.json("feasible", o)["actions"]}
                     for o in sorted(perceived)},
    }
    return out


@pytest.mark.parametrize("scene", ["serve-wineglass", "serve-coffee"])
def test_case_study_decisions_match_golden(run, scene_file, scene):
    assert run("assert", scene_file(scene)).exit_code == 0
    got = _answers(run, scene)
    name = f"{scene}.planning.json"
    if os.environ.get("PMK_WRITE_GOLDEN"):  # rewritten only on purpose, then reviewed by eye
        (GOLDEN / name).write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
    assert got == golden(name)


def test_serve_wineglass_answers_of_the_paper(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    perception = run.json("query", "perception")
    assert perception["robot"] == "yumi"
    assert {s["sensor"]: s["process"] for s in perception["sensors"]} == {"fixedCam": "FixedCamNode", "attachedCam": "AttachedCamNode"}
    fixed = next(s for s in perception["sensors"] if s["sensor"] == "fixedCam")
    assert (fixed["fixed"], fixed["mounted_on"], fixed["range"], fixed["region"], fixed["feature_of_interest"]) == \
        (True, None, [0.3, 1.5], "mainTable", "Image")
    assert fixed["observes"] == ["ID", "location"]
    assert run.json("reach", "wineglass01") == {"object": "wineglass01", "arms": ["yumi_right_arm"], "position": [0.4, -0.35, 0.11]}
    assert run.json("reach", "--arm", "yumi_right_arm", "--placement")["regions"] == ["PR1", "PR2", "PR3", "PR4"]
    assert run.json("reach", "--arm", "yumi_left_arm", "--placement")["regions"] == ["PR3", "PR4", "PR5", "PR6"]
    regions = {r["region"]: r for r in run.json("query", "placement", "wineglass01")["regions"]}
    assert (regions["PR1"]["free"], regions["PR5"]["free"], regions["PR3"]["occupied_by"]) == (True, True, ["can01"])
    can = {a["action"]: a for a in run.json("feasible", "can01")["actions"]}
    assert not can["pick"]["feasible"] and can["push"]["feasible"]
    assert can["pick"]["reasons"] == ["graspable part body 0.10 m wider than the 0.05 m aperture",
                                      "mass 0.55 kg over the 0.5 kg payload"]
    glass = run.json("feasible", "wineglass01", "--action", "pick")["actions"][0]
    assert glass["arms"] == ["yumi_right_arm"]
    assert next(c for c in glass["checks"] if c["arm"] == "yumi_right_arm")["grasps"][0]["approach"] == "side"


def test_serve_coffee_answers_of_the_paper(run, scene_file):
    run("assert", scene_file("serve-coffee"))
    constraints = run.json("query", "constraints", "cup01")
    assert constraints == {"object": "cup01", "material": "ceramic", "mass": 0.25, "friction": 0.5, "damping": None,
                           "restitution": None, "grasp": [{"part": "rim wall", "id": "CupRimWall", "width": 0.006, "approach": "top"}],
                           "push": [{"region": "band below the centre of mass", "id": "CupPushBand"}]}
    glass = {a["action"]: a for a in run.json("feasible", "wineglass01")["actions"]}
    assert glass["pick"]["feasible"] and not glass["push"]["feasible"]
    assert glass["push"]["reasons"] == ["wineglass01 has no push region"]
    regions = {r["region"]: r for r in run.json("query", "placement", "wineglass01")["regions"]}
    assert regions["PR1"]["free"] and regions["PR1"]["arms"] == ["yumi_right_arm"]
    assert run.json("reach", "cup01")["arms"] == ["yumi_right_arm"]
    cup = {r["region"]: r for r in run.json("query", "placement", "cup01")["regions"]}
    assert cup["PR3"]["occupied_by"] == ["wineglass01"] and cup["PR5"]["arms"] == ["yumi_left_arm"]


def test_exit_codes_make_feasible_a_shell_condition(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    assert run("feasible", "can01", "--action", "pick").exit_code == 1
    assert run("feasible", "can01", "--action", "push").exit_code == 0
    assert run("feasible", "can01").exit_code == 0  # a report, not a question


def test_perception_without_the_fixed_camera(run, scene_file):
    run("assert", scene_file("serve-coffee"))
    seen = run.json("query", "perception", "--object", "wineglass01")
    assert [s["sensor"] for s in seen["sensors"]] == ["fixedCam"]
    alone = run("query", "perception", "--object", "wineglass01", "--without", "fixedCam", "--json")
    assert alone.exit_code == 0
    assert json.loads(alone.stdout)["sensors"] == []
    assert "no sensor can observe wineglass01 without fixedCam" in alone.stderr
    reasons = {e["sensor"]: e["reason"] for e in json.loads(alone.stdout)["excluded"]}
    assert reasons["attachedCam"].startswith("wineglass01 is not on or above servingTable")


def test_task_decomposition_comes_from_the_action_class(run):
    task = run.json("query", "task", "serveWine")
    assert task["target"] == "Wineglass"
    assert [(s["order"], s["type"]) for s in task["subtasks"]] == \
        [(1, "find object"), (2, "move"), (3, "pick up"), (4, "move holding"), (5, "place")]
    pick = task["subtasks"][2]
    assert pick["atomic_functions"] == ["ApproachGrasp", "CloseGripper", "Lift", "OpenGripper"]
    assert "(graspable ?object ?arm)" in pick["preconditions"] and "(holding ?arm ?object)" in pick["effects"]
    assert task["subtasks"][0]["atomic_functions"] == ["AttachedCamNode", "FixedCamNode"]
    assert run.json("query", "task", "serveCan")["target"] == "Cup"


def test_a_second_robot_from_an_ontology_file_gets_its_own_answers(run, scene_file):
    assert run("assert", "--ontology", str(ROBOT2), scene_file("serve-wineglass")).exit_code == 0
    assert run("feasible", "can01").exit_code == 2  # two robots now: which one?
    ur5 = {a["action"]: a for a in run.json("feasible", "can01", "--robot", "ur5e")["actions"]}
    # 1 kg payload: the can's mass is no longer a reason; the 0.08 m gripper is still too narrow
    assert ur5["pick"]["reasons"] == ["graspable part body 0.10 m wider than the 0.08 m aperture"]
    # 2 N push force: 0.3 x 0.55 kg x 9.81 = 1.62 N still slides it
    assert ur5["push"]["feasible"] and ur5["push"]["arms"] == ["ur5e_arm"]
    assert run.json("reach", "wineglass01")["arms"] == ["ur5e_arm", "yumi_right_arm"]
    assert run.json("reach", "wineglass01", "--robot", "yumi")["arms"] == ["yumi_right_arm"]
    assert run.json("reach", "--arm", "ur5e_arm", "--placement")["regions"] == ["PR1", "PR2", "PR3", "PR4", "PR5", "PR6"]
    wrist = run.json("query", "perception", "--robot", "ur5e")["sensors"]
    assert {s["sensor"]: (s["mounted_on"], s["process"]) for s in wrist} == \
        {"wristCam": ("ur5e_arm", "PointCloudSegmentation"), "fixedCam": (None, "FixedCamNode")}


HEAVY = PREFIXES + """@prefix ex: <https://example.org/heavy#> .
ex:SoupCup a owl:Class ; rdfs:subClassOf ioc:Cup , [ a owl:Restriction ; owl:onProperty pmk:contentMass ; owl:hasValue 0.45 ] .
"""


def test_state_changes_feasibility(run, tmp_path):
    onto = tmp_path / "heavy.ttl"
    onto.write_text(HEAVY)
    scene = tmp_path / "s.yaml"

    def pick_push(filled: bool, extra: str = "") -> tuple[bool, bool, list[str]]:
        scene.write_text(f"pmk: 1\nobjects:\n  - {{id: c1, class: SoupCup, pose: {{position: [0.40, -0.35, 0.07]}}, filled: {str(filled).lower()}{extra}}}\n")
        assert run("assert", "--ontology", str(onto), str(scene)).exit_code == 0
        acts = {a["action"]: a for a in run.json("feasible", "c1")["actions"]}
        return acts["pick"]["feasible"], acts["push"]["feasible"], acts["pick"]["reasons"]

    assert pick_push(False)[:2] == (True, True)  # empty: 0.15 kg
    pick, push, reasons = pick_push(True)  # soup: 0.15 + 0.45 kg
    assert (pick, push) == (False, True)
    assert "mass 0.6 kg over the 0.5 kg payload" in reasons
    assert pick_push(False, ", mass: 0.3")[:2] == (True, True)  # a re-assert replaces the state


@pytest.mark.parametrize("args, word", [
    (("feasible", "nothing01"), "nothing01"),
    (("feasible", "can01", "--arm", "third_arm"), "third_arm"),
    (("feasible", "can01", "--robot", "tiago"), "tiago"),
    (("reach", "nothing01"), "nothing01"),
    (("reach", "--arm", "nothing_arm", "--placement"), "nothing_arm"),
    (("query", "placement", "nothing01"), "nothing01"),
    (("query", "constraints", "nothing01"), "nothing01"),
    (("query", "perception", "--without", "nothingCam"), "nothingCam"),
    (("query", "task", "serveTea"), "serveTea"),
    (("query", "task", "can01"), "can01"),
    (("reach", "cup01"), "cup01"),  # known, but not perceived: no pose
    (("reach",), "object id"),
    (("reach", "--placement"), "--arm"),
    (("reach", "can01", "--arm", "yumi_left_arm"), "--placement"),
])
def test_unknown_names_exit_2_naming_them(run, scene_file, args, word):
    run("assert", scene_file("serve-wineglass"))
    result = run(*args)
    assert result.exit_code == 2, result.output
    assert word in result.stderr and "Traceback" not in result.output
