"""Issue 35, pushes go through other parts: a push is offered only when the pushed object's box,
slid along the straight way from where it stands to where the push leaves it, passes through
no other box but its surface (pmk_cli.situation.sweep). The geometry against brute-force
sampling every millimetre, then a bench of a lab file of its own: a bearing too wide to grasp
is pushed, never through the pin between the regions; a graspable hub is picked and placed
instead; nor through what the plan itself would put on the way first; and the same for goals."""

import json
import math
import os
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import Run
from pmk_cli.planning import pddl
from pmk_cli.situation.relations import DEFAULT_EPS, Box
from pmk_cli.situation.sweep import in_the_way, sweep_hits, swept_free
from pmk_cli.storage.reader import opened
from pmk_cli.world.model import World

MM = 0.001

# ---- the geometry -------------------------------------------------------------------------


def _brute(half, start, end, lo, hi, eps: float):
    """Every other box the moving box overlaps (by more than eps on every axis) at one of the
    centres sampled every millimetre or less along the way, the ends included."""
    s, e = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    n = max(1, math.ceil(float(np.linalg.norm(e - s)) / MM))
    c = s + np.linspace(0.0, 1.0, n + 1)[:, None] * (e - s)
    h = np.asarray(half, dtype=float)
    overlap = np.minimum((c + h)[:, None, :], hi[None]) - np.maximum((c - h)[:, None, :], lo[None])
    return (overlap > eps).all(axis=2).any(axis=0)


coordinate = st.floats(-0.6, 0.6, allow_nan=False, allow_infinity=False)
extent = st.floats(0.0, 0.25, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate, coordinate)
halves = st.tuples(extent, extent, extent)


@st.composite
def sweeps(draw):
    half, start = draw(halves), draw(point)
    # the end: anywhere, or moved along one axis or in a plane (a push on a table), or not at all
    how = draw(st.sampled_from(["any", "axis", "plane", "still"]))
    if how == "any":
        end = draw(point)
    elif how == "still":
        end = start
    else:
        end = list(start)
        for k in draw(st.sampled_from([[0], [1], [2]] if how == "axis" else [[0, 1], [0, 2], [1, 2]])):
            end[k] = draw(coordinate)
        end = tuple(end)
    others = draw(st.lists(st.tuples(point, halves), min_size=1, max_size=6))
    lo = np.array([[c[k] - h[k] for k in range(3)] for c, h in others])
    hi = np.array([[c[k] + h[k] for k in range(3)] for c, h in others])
    return half, start, end, lo, hi


@settings(max_examples=400, deadline=None)
@given(sweeps(), st.sampled_from([0.0, DEFAULT_EPS, 0.03]))
def test_the_sweep_agrees_with_sampling_every_millimetre(case, eps):
    half, start, end, lo, hi = case
    exact = sweep_hits(half, start, end, lo, hi, eps)
    # an overlap a sample sees is one the sweep sees (1e-9 m for the rounding of the samples)...
    assert not (_brute(half, start, end, lo, hi, eps + 1e-9) & ~exact).any()
    # ...and one the sweep sees lasts long enough that a 1 mm sample sees it with 1 mm less tolerance:
    # at 1 mm less, each axis' interval of the way grows by at least one sample step at both ends
    assert not (exact & ~_brute(half, start, end, lo, hi, eps - MM)).any()
    # vectorised over the other boxes: each one alone gives the same answer
    assert [bool(sweep_hits(half, start, end, lo[i:i + 1], hi[i:i + 1], eps)[0]) for i in range(len(lo))] == exact.tolist()


@settings(max_examples=300, deadline=None)
@given(sweeps())
def test_the_sweep_is_the_same_from_start_to_end_and_back(case):
    half, start, end, lo, hi = case
    assert sweep_hits(half, start, end, lo, hi).tolist() == sweep_hits(half, end, start, lo, hi).tolist()


def test_a_sweep_leaves_out_the_box_itself_and_its_support_and_touching_is_not_passing_through():
    bearing = Box("bearing01", (0.5, -0.45, 0.01), (0.12, 0.12, 0.06), (0.0, 0.0, 0.0, 1.0))  # 2 cm into the bench
    bench = Box("bench", (0.5, 0.0, -0.025), (0.6, 1.6, 0.05), (0.0, 0.0, 0.0, 1.0))
    pin = Box("pin01", (0.5, 0.0, 0.04), (0.03, 0.03, 0.08), (0.0, 0.0, 0.0, 1.0))
    beside = Box("beside", (0.5 + 0.06 + 0.015, 0.0, 0.04), (0.03, 0.03, 0.08), (0.0, 0.0, 0.0, 1.0))  # touches the swept side
    start, end = bearing.center, (0.5, 0.35, 0.01)
    assert in_the_way(bearing, start, end, [bearing, bench, pin, beside], support="bench") == ["pin01"]
    assert in_the_way(bearing, start, end, [bearing, bench, beside]) == ["bench"]  # sunk into it: only the support is left out
    assert swept_free(bearing, start, end, [bench, beside], support="bench")
    assert not swept_free(bearing, end, start, [bench, pin], support="bench")
    # a diagonal push passes beside a box that the bounding box of its two ends would cover
    corner = Box("corner", (0.72, -0.42, 0.04), (0.04, 0.04, 0.08), (0.0, 0.0, 0.0, 1.0))
    assert swept_free(bearing, (0.5, -0.45, 0.03), (0.75, -0.20, 0.03), [corner], support="bench")
    assert not swept_free(bearing, (0.5, -0.45, 0.03), (0.75, -0.45, 0.03), [corner], support="bench")


# ---- a bench of its own ---------------------------------------------------------------------

LAB = """pmk-lab: 1
lab: kit-lab
classes:
  Bearing:                     # too wide for the gripper: it can only be pushed (0.2 x 2 kg x 9.81 = 3.92 N of 20 N)
    parent: MovableObject
    size: [0.12, 0.12, 0.06]
    mass: 2.0
    material: Metal
    friction: 0.2
    grasp: [{part: outer ring, width: 0.12, approach: side}]
    push: [{region: outer ring side, id: BearingSide}]
  Hub:                         # graspable and pushable
    parent: MovableObject
    size: [0.06, 0.06, 0.06]
    mass: 0.5
    material: Metal
    friction: 0.3
    grasp: [{part: shaft, width: 0.04, approach: side}]
    push: [{region: flange, id: HubFlange}]
  Pin:
    parent: MovableObject
    size: [0.03, 0.03, 0.08]
    mass: 0.05
    material: Metal
    grasp: [{part: body, width: 0.03, approach: top}]
  Bench: {parent: Furniture}
robots:
  panda:
    arms:
      panda_arm:
        payload: 3.0
        reach: [{name: front, min: [0.0, -1.0, -0.05], max: [1.2, 1.0, 0.8]}]
        gripper: {kind: parallel, max_aperture: 0.08, max_push_force: 20.0}
furniture:
  bench: {class: Bench, pose: {position: [0.50, 0.0, -0.025]}, size: [0.60, 1.60, 0.05]}
regions:                       # along y at x = 0.50: BUFFER_A, BUFFER_B, BUFFER, BUFFER_C
  BUFFER_A: {on: bench, min: [0.45, -0.50], max: [0.55, -0.40]}
  BUFFER_B: {on: bench, min: [0.45, -0.05], max: [0.55, 0.05]}
  BUFFER: {on: bench, min: [0.45, 0.30], max: [0.55, 0.40]}
  BUFFER_C: {on: bench, min: [0.45, 0.60], max: [0.55, 0.70]}
objects:
  bearing01: {class: Bearing, regions: [BUFFER_A, BUFFER]}
  bearing02: {class: Bearing, regions: [BUFFER, BUFFER_C]}
  hub01: {class: Hub, regions: [BUFFER_A, BUFFER]}
  hub02: {class: Hub, regions: [BUFFER, BUFFER_B]}
tasks:
  kitBearing: {for: Bearing, steps: [FindObject, Move, PickUp, MoveHolding, Place]}
  kitHub: {for: Hub, steps: [FindObject, Move, PickUp, MoveHolding, Place]}
"""
ON_THE_LINE, OFF_THE_LINE = (0.50, 0.0, 0.04), (0.70, 0.0, 0.04)  # pin01: between BUFFER_A and BUFFER, or beside the way


@pytest.fixture(scope="module")
def bench_kb(tmp_path_factory):
    """A KB of the lab alone (no IOC-Lab: PMK_LAB unset), reasoned once, copied per test."""
    folder = tmp_path_factory.mktemp("bench")
    (folder / "kit-lab.yaml").write_text(LAB)
    (folder / "empty.yaml").write_text("pmk: 1\nobjects: []\n")
    kept = os.environ.pop("PMK_LAB", None)
    try:
        done = Run(folder / "bench.kb")("assert", "--lab", str(folder / "kit-lab.yaml"), str(folder / "empty.yaml"))
        assert done.exit_code == 0, done.output
    finally:
        if kept is not None:
            os.environ["PMK_LAB"] = kept
    return folder / "bench.kb"


@pytest.fixture
def bench(bench_kb, tmp_path):
    """Assert the objects given as {id: (class, position)} on a copy of the bench's KB."""
    def make(objects: dict[str, tuple[str, tuple[float, float, float]]]) -> Run:
        kb = tmp_path / f"k{len(list(tmp_path.glob('k*.kb')))}.kb"
        shutil.copy(bench_kb, kb)
        run = Run(kb)
        scene = "pmk: 1\nobjects:\n" + "".join(f"  - {{id: {i}, class: {c}, pose: {{position: [{p[0]}, {p[1]}, {p[2]}]}}}}\n"
                                              for i, (c, p) in objects.items())
        done = run("assert", "-", input=scene)
        assert done.exit_code == 0, done.output
        return run
    return make


def _steps(result):
    return [(s["action"], s["object"], s["from"], s["to"]) for s in result["plan"]]


def _problem(run: Run, task: str, obj: str, to: str) -> set[tuple[str, ...]]:
    with opened(str(run.kb)) as reader:
        return set(pddl.build_problem(World.of(reader), task, obj, to).init)


def _check(run: Run, task: str, obj: str, to: str, plan) -> None:
    """The plan replayed against the domain on the problem's own facts."""
    with opened(str(run.kb)) as reader:
        world = World.of(reader)
        ops, problem = pddl.operators(world), pddl.build_problem(world, task, obj, to)
    raw = [tuple(problem.names.get(a, a) for a in s["pddl"].strip("()").split()) for s in plan]
    assert pddl.simulate(ops, problem.init, problem.goal, raw) is None


BEARING = ("Bearing", (0.50, -0.45, 0.03))  # in BUFFER_A, on the bench
HUB = ("Hub", (0.50, -0.45, 0.03))


def test_a_push_never_goes_through_the_part_in_the_way(bench):
    run = bench({"bearing01": BEARING, "pin01": ("Pin", ON_THE_LINE)})
    result = run("plan", "kitBearing", "bearing01", "--to", "BUFFER", "--json")
    assert result.exit_code == 1, result.output
    data = json.loads(result.stdout)
    assert data["plan"] == []
    assert data["reasons"] == ["the push of bearing01 from BUFFER_A to BUFFER would pass through pin01"]
    facts = _problem(run, "kitBearing", "bearing01", "BUFFER")
    assert ("adjacent", "BUFFER_A", "BUFFER") in facts  # the regions share the bench...
    assert ("path-free", "bearing01", "BUFFER_A", "BUFFER") not in facts  # ...but this push is not offered
    assert ("pushable", "bearing01", "panda_arm") in facts and not any(f[0] == "graspable" for f in facts)


def test_with_the_part_off_the_line_the_push_plans(bench):
    run = bench({"bearing01": BEARING, "pin01": ("Pin", OFF_THE_LINE)})
    result = run.json("plan", "kitBearing", "bearing01", "--to", "BUFFER")
    assert _steps(result) == [("push", "bearing01", "BUFFER_A", "BUFFER")]
    push = result["plan"][0]["push"]
    assert push["path"] == "free" and push["force"] == pytest.approx(0.2 * 2.0 * 9.81) and push["max_force"] == 20.0
    _check(run, "kitBearing", "bearing01", "BUFFER", result["plan"])
    assert "(path-free bearing01 buffer_a buffer)" in run("pddl", "problem", "--task", "kitBearing", "--object", "bearing01",
                                                          "--to", "BUFFER").stdout


def test_a_graspable_part_is_picked_and_placed_instead_of_pushed_through(bench):
    blocked = bench({"hub01": HUB, "pin01": ("Pin", ON_THE_LINE)}).json("plan", "kitHub", "hub01", "--to", "BUFFER")
    assert _steps(blocked) == [("pick", "hub01", "BUFFER_A", None), ("place", "hub01", "BUFFER_A", "BUFFER")]
    free = bench({"hub01": HUB, "pin01": ("Pin", OFF_THE_LINE)}).json("plan", "kitHub", "hub01", "--to", "BUFFER")
    assert _steps(free) == [("push", "hub01", "BUFFER_A", "BUFFER")]  # one step: the shortest plan, now that the way is free


def test_a_push_does_not_go_through_what_the_plan_would_put_on_its_way(bench):
    # hub02 stands in BUFFER and can only make way to BUFFER_B, in the middle of the bearing's way there
    run = bench({"bearing01": BEARING, "pin01": ("Pin", OFF_THE_LINE), "hub02": ("Hub", (0.50, 0.35, 0.03))})
    result = run("plan", "kitBearing", "bearing01", "--to", "BUFFER", "--json")
    assert result.exit_code == 1, result.output
    assert json.loads(result.stdout)["reasons"] == [
        "the push of bearing01 from BUFFER_A to BUFFER would pass through hub02 (if put in BUFFER_B first)"]
    facts = _problem(run, "kitBearing", "bearing01", "BUFFER")
    assert ("path-free", "hub02", "BUFFER", "BUFFER_B") in facts  # hub02's own way is free


def test_a_blocker_that_can_only_be_pushed_says_what_is_in_its_way(bench):
    # bearing02 occupies BUFFER, where the hub goes; its only other region is BUFFER_C, behind pin02
    run = bench({"hub01": HUB, "bearing02": ("Bearing", (0.50, 0.35, 0.03)), "pin02": ("Pin", (0.50, 0.52, 0.04))})
    result = run("plan", "kitHub", "hub01", "--to", "BUFFER", "--json")
    assert result.exit_code == 1, result.output
    assert json.loads(result.stdout)["reasons"] == [
        "BUFFER is occupied by bearing02, which can be pushed but has nowhere to go: its placement regions are BUFFER (where it is), "
        "BUFFER_C (free, but the push of bearing02 from BUFFER to BUFFER_C would pass through pin02, and it can only be pushed)"]
    moved = bench({"hub01": HUB, "bearing02": ("Bearing", (0.50, 0.35, 0.03)), "pin02": ("Pin", (0.70, 0.52, 0.04))})
    assert _steps(moved.json("plan", "kitHub", "hub01", "--to", "BUFFER")) == [
        ("push", "bearing02", "BUFFER", "BUFFER_C"), ("push", "hub01", "BUFFER_A", "BUFFER")]


def test_goal_plans_check_the_whole_way_of_their_pushes_too(bench, tmp_path):
    goal = tmp_path / "goal.yaml"
    goal.write_text("pmk-goal: 1\ngoal:\n  - {object: bearing01, region: BUFFER}\n")
    blocked = bench({"bearing01": BEARING, "pin01": ("Pin", ON_THE_LINE)})("plan", "--goal", str(goal), "--json")
    assert blocked.exit_code == 1, blocked.output
    reasons = json.loads(blocked.stdout)["reasons"]
    assert "bearing01 in BUFFER: the push of bearing01 from BUFFER_A to BUFFER would pass through pin01" in reasons
    free = bench({"bearing01": BEARING, "pin01": ("Pin", OFF_THE_LINE)}).json("plan", "--goal", str(goal))
    assert [(s["action"], s["object"], s["from"], s["to"]) for s in free["plan"]] == [("push", "bearing01", "BUFFER_A", "BUFFER")]
    assert free["plan"][0]["position"] == pytest.approx([0.50, 0.35, 0.03])
    hub = tmp_path / "hub.yaml"
    hub.write_text("pmk-goal: 1\ngoal:\n  - {object: hub01, region: BUFFER}\n")
    picked = bench({"hub01": HUB, "pin01": ("Pin", ON_THE_LINE)}).json("plan", "--goal", str(hub))
    assert [s["action"] for s in picked["plan"]] == ["pick", "place"]


def test_a_domain_without_path_free_offers_a_push_only_where_every_way_is_free(bench, monkeypatch):
    """A KB reasoned with an older pmk.ttl: its push has no path-free precondition, so the
    problem states `adjacent` only between regions whose every candidate push is free."""
    real = pddl.operators

    def older(world):
        return [pddl.Operator(op.name, op.subtask, op.params, tuple(lit for lit in op.pre if lit.name != pddl.PATH_FREE), op.eff)
                for op in real(world)]

    monkeypatch.setattr(pddl, "operators", older)
    for position, offered in ((ON_THE_LINE, False), (OFF_THE_LINE, True)):
        facts = _problem(bench({"bearing01": BEARING, "pin01": ("Pin", position)}), "kitBearing", "bearing01", "BUFFER")
        assert (("adjacent", "BUFFER_A", "BUFFER") in facts) is offered
        assert not any(f[0] == pddl.PATH_FREE for f in facts)
