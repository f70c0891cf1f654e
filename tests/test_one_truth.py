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
from hypothesis import HealthCheck, Phase, example, given, settings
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


# ---- one truth for clear: `feasible --action pick` and the PDDL problems' (clear ?o) ------------
# Random stacks on the main table: boxes, cups and wineglasses on one another or inside a box
# (the IOC-Lab's classes; a box is a container), a few towers apart, every centre within the
# right arm's reach. What rests on or in each object is decided here again from the boxes, by
# relations.md's definitions (on: footprint within, bottom at the other's top; inside: footprint
# within, heights overlapping, into a container), and must be what pmk says:
#
# 1. `feasible X --action pick` names exactly those ("s01 stands on s00", "s01 is inside s00"),
#    for every arm, and a cup or a wineglass (otherwise pickable there) is pickable exactly when
#    there are none;
# 2. the task PDDL problem has (clear X) exactly when there are none;
# 3. `plan serve X --to PR5` for a covered X finds no plan and says what rests on it.
EPS = 0.01  # relations.md's default tolerance, which the case-study KB uses
SPOTS = ((0.25, -0.62), (0.60, -0.62), (0.62, -0.05))  # tower bases: apart, clear of box01, in the right arm's reach
OFFSETS = (-0.03, 0.0, 0.03)  # a level's shift from its tower's spot: never a margin of exactly EPS with these sizes
LEVEL = st.tuples(st.sampled_from(["Box", "Cup", "Wineglass"]), st.sampled_from(["on", "inside"]), st.sampled_from(OFFSETS),
                  st.sampled_from(OFFSETS))
TOWERS = st.lists(st.lists(LEVEL, min_size=1, max_size=4), min_size=1, max_size=len(SPOTS))
HIGHEST = 0.55  # a level whose centre would be higher is left out (the right arm works up to z = 0.60)


@pytest.fixture(scope="module")
def class_sizes(template_kb) -> dict[str, tuple[float, float, float]]:
    """The stacked classes' default sizes, from the knowledge base (the lab's <Class>Size)."""
    from pmk_cli.storage import terms as t

    with opened(str(template_kb)) as reader:
        ns = reader.resolve("box01")[1:].rsplit("#", 1)[0] + "#"
        return {c: tuple(reader.number(t.iri(f"{ns}{c}Size"), t.pmk(k)) for k in ("dx", "dy", "dz")) for c in ("Box", "Cup", "Wineglass")}


def _stack(towers, sizes) -> list[tuple[str, str, tuple[float, float, float], tuple[float, float, float]]]:
    """(id, class, lo, hi) of every object: each level on its tower's previous one (its bottom at
    that one's top), or inside it when that one is a box (its bottom 2 cm above that one's)."""
    out = []
    for k, (tower, (x, y)) in enumerate(zip(towers, SPOTS)):
        below = None
        for i, (cls, how, dx, dy) in enumerate(tower):
            size = sizes[cls]
            bottom = 0.0 if below is None else below[2][2] + 0.02 if how == "inside" and below[1] == "Box" else below[3][2]
            if bottom + size[2] / 2 > HIGHEST:
                break
            cx, cy = round(x + dx, 3), round(y + dy, 3)
            lo = (cx - size[0] / 2, cy - size[1] / 2, bottom)
            hi = (cx + size[0] / 2, cy + size[1] / 2, bottom + size[2])
            below = (f"s{k}{i}", cls, lo, hi)
            out.append(below)
    return out


def _rests(objs) -> dict[str, list[str]]:
    """id -> what rests on it or in it, as pmk's reasons say it, in id order."""
    def within(a, b):
        return all(a[2][k] >= b[2][k] - EPS and a[3][k] <= b[3][k] + EPS for k in (0, 1))

    out: dict[str, list[str]] = {}
    for b in objs:
        found = []
        for a in sorted(objs):
            if a is b or not within(a, b):
                continue
            if abs(a[2][2] - b[3][2]) <= EPS:
                found.append(f"{a[0]} stands on {b[0]}")
            elif b[1] == "Box" and min(a[3][2], b[3][2]) - max(a[2][2], b[2][2]) > EPS:
                found.append(f"{a[0]} is inside {b[0]}")
        out[b[0]] = found
    return out


@contextmanager
def _stacked(template: Path, objs) -> Iterator[Run]:
    with tempfile.TemporaryDirectory() as tmp:
        kb = Path(tmp) / "pmk.kb"
        shutil.copy(template, kb)
        run = Run(kb)
        centres = [(i, c, ", ".join(f"{(a + b) / 2:.4f}" for a, b in zip(lo, hi))) for i, c, lo, hi in objs]
        lines = [f"  - {{id: {i}, class: {c}, pose: {{position: [{xyz}]}}}}" for i, c, xyz in centres]
        result = run("assert", "-", input="pmk: 1\nobjects:\n" + "\n".join(lines) + "\n")
        assert result.exit_code == 0, result.output
        yield run


def _about(reasons: list[str], obj: str) -> list[str]:
    return [r for r in reasons if r.endswith((f" stands on {obj}", f" is inside {obj}"))]


@settings(max_examples=30, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(towers=TOWERS)
@example(towers=[[("Box", "on", 0.0, 0.0), ("Box", "on", 0.0, 0.0)]])  # the user's: box03 stands on box02, and pick said yes
@example(towers=[[("Box", "on", 0.0, 0.0), ("Cup", "inside", 0.0, 0.0), ("Wineglass", "on", 0.0, 0.0)],  # on the cup and on the box
                 [("Cup", "on", 0.0, 0.0), ("Wineglass", "on", 0.03, 0.0)]])  # wider than the cup's top: on nothing
def test_pick_is_infeasible_exactly_while_something_rests_on_or_in_the_object(template_kb, class_sizes, towers):
    objs = _stack(towers, class_sizes)
    rests = _rests(objs)
    with _stacked(template_kb, objs) as run:
        for obj, cls, _lo, _hi in objs:
            answer = run.json("feasible", obj, "--action", "pick")["actions"][0]
            for check in answer["checks"]:
                assert _about(check["reasons"], obj) == rests[obj], (obj, check)
            if rests[obj]:
                assert not answer["feasible"], (obj, answer)
            elif cls != "Box":  # a box has no grasp part; a cup or a glass here is pickable by the right arm when clear
                assert "yumi_right_arm" in answer["arms"], (obj, answer)
            init = run.json("pddl", "problem", "--task", "serve", "--object", obj, "--to", "PR5")["init"]
            assert (["clear", obj] in init) == (not rests[obj]), (obj, rests[obj])
        covered = next((o for o, _c, _lo, _hi in objs if rests[o]), None)
        if covered:
            result = run("plan", "serve", covered, "--to", "PR5", "--json")
            assert result.exit_code == 1, result.output
            reasons = json.loads(result.stdout)["reasons"]
            assert all(any(r.startswith(why) for r in reasons) for why in rests[covered]), reasons


def test_a_goal_problem_agrees_on_what_is_clear(template_kb, class_sizes, tmp_path):
    objs = _stack([[("Box", "on", 0.0, 0.0), ("Cup", "inside", 0.0, 0.0), ("Wineglass", "on", 0.0, 0.0)]], class_sizes)
    renamed = [("z0" if i == "s00" else i, c, lo, hi) for i, c, lo, hi in objs]  # the box last in name order
    rests = _rests(renamed)
    assert rests["s01"] == ["s02 stands on s01"] and rests["z0"] == ["s01 is inside z0", "s02 stands on z0"]
    goal = tmp_path / "goal.yaml"
    goal.write_text("pmk-goal: 1\ngoal:\n  - {object: s01, region: PR5}\n")
    with _stacked(template_kb, renamed) as run:
        init = run.json("pddl", "problem", "--goal", str(goal))["init"]
        for obj in {f[1] for f in init if f[0] == "at"}:
            assert (["clear", obj] in init) == (not rests[obj]), (obj, rests[obj])
