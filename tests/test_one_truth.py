"""One truth: `plan`, `reach`, `feasible`, `query placement` and the PDDL problem agree wherever
an object stands (issue 13). A property test moves an object to random places (on, beside and
off the tables, inside or on other objects, in the air), with random classes and masses, for
the YuMi and for a robot known only from a user ontology, and checks that

1. `plan` finds a plan when the answers imply a direct one, and none when the object can be
   neither picked nor pushed where it stands;
2. the first step that moves the object is by an arm that `pmk reach` and `pmk feasible` list;
3. every step, replayed on the KB (each moved object asserted where the step leaves it), is
   feasible by `pmk feasible` for the arm the step names;
4. the exported `pddl domain` + `pddl problem`, solved by an independent search (pyperplan's
   breadth-first search, and the strict `pddl` parser reading both), give the same length."""

import json
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from conftest import SCENES, Run
from pmk_cli.storage.reader import opened
from pmk_cli.world.model import World

ROBOT2 = Path(__file__).parent / "data" / "single-arm-robot.ttl"
ROBOTS = {"yumi": [], "ur5e": ["--robot", "ur5e"]}


@pytest.fixture(scope="module")
def bases(template_kb, tmp_path_factory):
    out = {}
    for robot in ROBOTS:
        kb = tmp_path_factory.mktemp(f"truth-{robot}") / "pmk.kb"
        shutil.copy(template_kb, kb)
        extra = ["--ontology", str(ROBOT2)] if robot == "ur5e" else []
        assert Run(kb)("assert", *extra, str(SCENES / "serve-wineglass.yaml")).exit_code == 0
        out[robot] = kb
    return out


def _assert_at(run: Run, obj: str, cls: str, pos, mass=None) -> None:
    mass_field = f", mass: {mass}" if mass is not None else ""
    scene = f"pmk: 1\nobjects:\n  - {{id: {obj}, class: {cls}, pose: {{position: [{pos[0]}, {pos[1]}, {pos[2]}]}}{mass_field}}}\n"
    result = run("assert", "-", input=scene)
    assert result.exit_code == 0, result.output


@contextmanager
def _moved(base: Path, obj: str, cls: str, pos, mass=None) -> Iterator[Run]:
    """A throwaway copy of ``base`` with ``obj`` asserted at ``pos``."""
    with tempfile.TemporaryDirectory() as tmp:
        kb = Path(tmp) / "pmk.kb"
        shutil.copy(base, kb)
        run = Run(kb)
        _assert_at(run, obj, cls, pos, mass)
        yield run


def _arms(run: Run, obj: str, action: str, flags: list[str]) -> list[str]:
    return run.json("feasible", obj, "--action", action, *flags)["actions"][0]["arms"]


def _leave_at(run: Run, obj: str, region: str) -> None:
    """Assert ``obj`` standing in the middle of ``region``, as a place or push leaves it."""
    with opened(str(run.kb)) as reader:
        world = World.of(reader)
        centre = world.region(world.resolve(region)).centre
        size = world.view.size(world.object_term(obj))
        cls = world.view.asserted_types(world.object_term(obj))
    _assert_at(run, obj, str(cls[0]).rsplit("#", 1)[-1].rstrip(">"), (centre[0], centre[1], round(centre[2] + size[2] / 2 + 1e-3, 4)))


def _independent_length(run: Run, obj: str, flags: list[str]) -> int | None:
    """The plan length of pmk's exported PDDL by another search, after the strict parser."""
    import pddl
    from pyperplan import grounding
    from pyperplan.pddl.parser import Parser
    from pyperplan.search import breadth_first_search

    domain = run("pddl", "domain").stdout
    problem = run("pddl", "problem", "--task", "serve", "--object", obj, "--to", "PR5", *flags).stdout
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "d.pddl").write_text(domain)
        (Path(tmp) / "p.pddl").write_text(problem)
        pddl.parse_domain(Path(tmp) / "d.pddl")
        pddl.parse_problem(Path(tmp) / "p.pddl")
    parser = Parser(None)
    parser.domInput, parser.probInput = domain, problem
    task = grounding.ground(parser.parse_problem(parser.parse_domain(read_from_file=False), read_from_file=False))
    found = breadth_first_search(task)
    return None if found is None else len(found)


PLACES = st.one_of(
    st.tuples(st.floats(0.17, 0.73), st.floats(-0.78, 0.78), st.just(0.09)),  # standing on the main table
    st.tuples(st.floats(0.27, 0.53), st.floats(0.32, 0.58), st.just(0.14)),  # on the serving table
    st.tuples(st.floats(-0.2, 1.2), st.floats(-1.0, 1.0), st.floats(0.0, 0.5)),  # anywhere: beside, off, in the air
    st.just((0.40, -0.35, 0.11)),  # inside box01
)
STATES = st.tuples(st.sampled_from(["wineglass01", "cup01"]), st.sampled_from(["Wineglass", "Cup", "Can"]),
                   PLACES.map(lambda p: tuple(round(v, 3) for v in p)), st.one_of(st.none(), st.floats(0.05, 1.5).map(lambda m: round(m, 2))))


def _check_state(base: Path, robot: str, state) -> None:
    obj, cls, pos, mass = state
    flags = ROBOTS[robot]
    with _moved(base, obj, cls, pos, mass) as run:
        reach = run.json("reach", obj, *flags)["arms"]
        pick, push = _arms(run, obj, "pick", flags), _arms(run, obj, "push", flags)
        pr5 = next(r for r in run.json("query", "placement", obj, *flags)["regions"] if r["region"] == "PR5")
        result = run("plan", "serve", obj, "--to", "PR5", *flags, "--json")
        assert result.exit_code in (0, 1), result.output
        answer_ = json.loads(result.stdout)
        plan, found = answer_["plan"], result.exit_code == 0  # found with no step: it is there already
        # 1. the answers' verdicts
        if not pick and not push:
            assert not plan, f"{obj} can be neither picked nor pushed where it stands, yet: {plan}"
        if pr5["free"] and set(pick) & set(pr5["arms"]):
            assert found, f"{obj}: {pick} pick it and reach the free PR5, yet no plan: {answer_.get('reasons')}"
        # 2. the first move of the object is by an arm that reaches it and may do that action
        first = next((s for s in plan if s["object"] == obj), None)
        if first:
            assert first["arm"] in reach and first["arm"] in (pick if first["action"] == "pick" else push)
        # 4. an independent reading and search of the exported PDDL
        assert _independent_length(run, obj, flags) == (len(plan) if found else None)
        # 3. replayed step by step, each step is feasible where the objects then are
        for step in plan:
            action, arm, thing = step["action"], step["arm"], step["object"]
            answer = run.json("feasible", thing, "--action", action, "--arm", arm, *flags)["actions"][0]
            assert answer["feasible"], f"step {step['pddl']}: {answer['reasons']}"
            if action == "place":
                assert step["to"] in answer["checks"][0]["regions"]
            if action in ("place", "push"):
                _leave_at(run, thing, step["to"])


@settings(max_examples=8, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate], suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(state=STATES)
def test_plan_agrees_with_reach_feasible_and_placement(bases, state):
    _check_state(bases["yumi"], "yumi", state)


@settings(max_examples=4, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate], suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(state=STATES)
def test_the_same_for_a_robot_of_a_user_ontology(bases, state):
    _check_state(bases["ur5e"], "ur5e", state)


def test_a_glass_on_the_left_of_the_main_table_is_served_by_the_left_arm(bases):
    """The issue's example: reach and feasible said the left arm, plan said no arm."""
    with _moved(bases["yumi"], "wineglass01", "Wineglass", (0.40, 0.30, 0.09)) as run:
        assert run.json("reach", "wineglass01")["arms"] == ["yumi_left_arm"]
        for planner in ("pyperplan", "fd"):
            steps = [(s["action"], s["arm"], s["from"], s["to"]) for s in run.json("plan", "serve", "wineglass01", "--to", "PR5",
                                                                                  "--planner", planner)["plan"]]
            assert steps == [("pick", "yumi_left_arm", "mainTable", None), ("place", "yumi_left_arm", "mainTable", "PR5")]


def test_an_object_on_nothing_is_a_state_with_a_reason(bases):
    with _moved(bases["yumi"], "wineglass01", "Wineglass", (0.90, 0.00, 0.09)) as run:
        result = run("plan", "serve", "wineglass01", "--to", "PR5")
        assert result.exit_code == 1
        assert "no arm of yumi reaches wineglass01 at (0.90, 0.00, 0.09)" in result.output


def test_a_task_for_cups_refuses_a_wineglass(bases):
    run = Run(bases["yumi"])
    result = run("plan", "serveCan", "wineglass01", "--to", "PR5")
    assert result.exit_code == 2
    assert "serveCan is a task for Cup objects" in result.output and "serveWine" in result.output


@pytest.mark.parametrize("args", [("feasible", "PR5"), ("reach", "PR5"), ("query", "constraints", "PR5")])
def test_a_region_is_not_an_object(bases, args):
    result = Run(bases["yumi"])(*args)
    assert result.exit_code == 2
    assert "'PR5' is a placement region, not an object" in result.output
