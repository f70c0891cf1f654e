"""Planning with real planners: the PDDL pmk exports, the case-study plans, a variant with no
plan and its reasons, and a second, independent reading of the PDDL."""

import importlib.util

import pytest

from conftest import PREFIXES, Run
from pmk_cli.planning import pddl, planners
from pmk_cli.storage.reader import opened
from pmk_cli.world.model import World

HAS_FD = all(importlib.util.find_spec(m) for m in ("unified_planning", "up_fast_downward"))
PLANNERS = ["pyperplan"] + (["fd"] if HAS_FD else [])


def _steps(plan):
    return [(s["action"], s["arm"], s["object"], s["from"], s["to"]) for s in plan]


def _check(kb, task, obj, to, plan):
    """Replay the plan on the KB's situation with the domain's own preconditions and effects."""
    with opened(str(kb)) as reader:
        world = World.of(reader)
        ops = pddl.operators(world)
        problem = pddl.build_problem(world, task, obj, to)
    raw = [tuple(problem.names.get(a, a) for a in s["pddl"].strip("()").split()) for s in plan]  # the planner's own step
    assert pddl.simulate(ops, problem.init, problem.goal, raw) is None


@pytest.mark.parametrize("planner", PLANNERS)
def test_serve_wineglass_plan_is_the_papers(run, scene_file, planner):
    run("assert", scene_file("serve-wineglass"))
    result = run.json("plan", "serve", "wineglass01", "--to", "PR5", "--planner", planner)
    steps = _steps(result["plan"])
    assert result["planner"] == ("fast-downward" if planner == "fd" else "pyperplan")
    # push can01 PR3 -> PR4 (either arm reaches the middle); right arm box01 -> PR3; left arm PR3 -> PR5
    push = [s for s in steps if s[0] == "push"]
    assert [(s[2], s[3], s[4]) for s in push] == [("can01", "PR3", "PR4")]
    moves = [s for s in steps if s[0] != "push"]
    assert moves == [("pick", "yumi_right_arm", "wineglass01", "box01", None),
                     ("place", "yumi_right_arm", "wineglass01", "box01", "PR3"),
                     ("pick", "yumi_left_arm", "wineglass01", "PR3", None),
                     ("place", "yumi_left_arm", "wineglass01", "PR3", "PR5")]
    assert steps.index(push[0]) < steps.index(moves[1])  # PR3 is cleared before the glass goes there
    pick = result["plan"][steps.index(moves[0])]
    assert pick["grasp"]["approach"] == "side" and pick["grasp"]["part"] == "stem"
    assert result["plan"][steps.index(push[0])]["push"]["force"] == pytest.approx(0.3 * 0.55 * 9.81)
    _check(run.kb, "serve", "wineglass01", "PR5", result["plan"])


@pytest.mark.parametrize("planner", PLANNERS)
def test_serve_coffee_plan_is_the_papers(run, scene_file, planner):
    run("assert", scene_file("serve-coffee"))
    result = run.json("plan", "serveCan", "cup01", "--to", "PR5", "--planner", planner)
    assert _steps(result["plan"]) == [
        ("pick", "yumi_right_arm", "wineglass01", "PR3", None),
        ("place", "yumi_right_arm", "wineglass01", "PR3", "PR1"),   # parked on its free region PR1
        ("pick", "yumi_right_arm", "cup01", "box01", None),
        ("place", "yumi_right_arm", "cup01", "box01", "PR3"),
        ("pick", "yumi_left_arm", "cup01", "PR3", None),
        ("place", "yumi_left_arm", "cup01", "PR3", "PR5")]
    assert result["plan"][2]["grasp"]["approach"] == "top"
    _check(run.kb, "serveCan", "cup01", "PR5", result["plan"])


HEAVY = PREFIXES + """@prefix ex: <https://example.org/heavy#> .
ex:PaintCan a owl:Class ; rdfs:subClassOf ioc:Can , [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 3.0 ] .
"""


def test_no_plan_exits_1_and_names_the_blocker(run, tmp_path):
    onto = tmp_path / "heavy.ttl"
    onto.write_text(HEAVY)
    scene = tmp_path / "blocked.yaml"
    scene.write_text("pmk: 1\nobjects:\n"
                     "  - {id: wineglass01, class: Wineglass, pose: {position: [0.40, -0.35, 0.11]}}\n"
                     "  - {id: can01, class: PaintCan, pose: {position: [0.40, -0.06, 0.175]}}\n")
    assert run("assert", "--ontology", str(onto), str(scene)).exit_code == 0
    result = run("plan", "serve", "wineglass01", "--to", "PR5", "--json")
    assert result.exit_code == 1
    import json

    data = json.loads(result.stdout)
    assert data["plan"] == []
    assert data["reasons"] == [
        "PR3, on the way, is occupied by can01, which can be neither picked (graspable part body 0.10 m wider than the 0.05 m aperture; "
        "mass 3 kg over the 0.5 kg payload) nor pushed (sliding it takes 8.83 N (friction 0.30 x 3 kg x 9.81), over the 5 N push force)"]


def test_no_plan_for_a_region_the_object_may_not_go_to(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    result = run("plan", "serve", "wineglass01", "--to", "PR6")
    assert result.exit_code == 1
    assert "PR6 is not one of wineglass01's placement regions (PR1, PR3, PR5)" in result.stdout


def test_exported_pddl_is_solved_by_pyperplans_own_parser(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    domain, problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text(run("pddl", "domain").stdout)
    problem.write_text(run("pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5").stdout)
    from pyperplan.planner import search_plan
    from pyperplan.search import breadth_first_search

    solution = search_plan(str(domain), str(problem), breadth_first_search, None)
    assert solution is not None and len(solution) == 5


@pytest.mark.skipif(not HAS_FD, reason="unified-planning / up-fast-downward not installed (pip install '.[fd]')")
def test_exported_pddl_read_by_unified_planning(run, scene_file):
    from unified_planning.io import PDDLReader

    run("assert", scene_file("serve-coffee"))
    domain = run("pddl", "domain").stdout
    problem = run("pddl", "problem", "--task", "serve", "--object", "cup01", "--to", "PR5").stdout
    parsed = PDDLReader().parse_problem_string(domain, problem)
    assert {a.name for a in parsed.actions} == {"pick", "place", "push", "pick-off", "place-on", "put-in"}
    assert planners.fast_downward(domain, problem) is not None


def test_an_operator_added_in_an_ontology_reaches_the_planner(run, scene_file, tmp_path):
    # a hand-over between arms, known only from this file
    onto = tmp_path / "handover.ttl"
    onto.write_text("""@prefix pmk: <https://w3id.org/pmk#> . @prefix ex: <https://example.org/h#> .
ex:handOver a pmk:SubTask ; pmk:pddlName "lift-out" ;
  pmk:precondition "(holding ?arm ?object)" ; pmk:effect "(located ?object)" .
""")
    assert run("assert", "--ontology", str(onto), scene_file("serve-wineglass")).exit_code == 0
    assert "(:action lift-out" in run("pddl", "domain").stdout


def test_unknown_task_object_region_and_planner(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    for args, word in [(("plan", "brew", "wineglass01", "--to", "PR5"), "brew"),
                       (("plan", "serve", "nothing01", "--to", "PR5"), "nothing01"),
                       (("plan", "serve", "wineglass01", "--to", "mainTable"), "mainTable"),
                       (("plan", "serve", "cup01", "--to", "PR5"), "cup01")]:
        result = Run(run.kb)(*args)
        assert result.exit_code == 2, (args, result.output)
        assert word in result.stderr
