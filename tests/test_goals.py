"""Issue 27, goals: `pmk plan --goal FILE` on a lab of the user's own (examples/tidy-lab.yaml)
and on the case study; every plan replayed here on the boxes with this test's own checks (not
pmk's replay), the final relations read by `pmk query spatial`'s functions; the reasons when
there is no plan; names and contradictions refused; only what the goal involves in the
problem; the PDDL read by the `pddl` package and searched breadth-first by pyperplan."""

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from conftest import Run
from pmk_cli.assertion.ontologies import init_kb
from pmk_cli.assertion.scenes import assert_data
from pmk_cli.situation.relations import Box, relations

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# the tidy lab's figures, written here once more so that the replay below is the test's own
MUG, PLATE, CRATE = (0.08, 0.08, 0.10), (0.20, 0.20, 0.02), (0.30, 0.30, 0.15)
TABLE_TOP = 0.0
REACH = ((0.1, -0.8, -0.1), (1.0, 0.8, 0.8))
EPS = 0.01


@pytest.fixture(scope="session")
def tidy_template(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("tidy") / "tidy.kb"
    init_kb(str(path), labs=[str(EXAMPLES / "tidy-lab.yaml")])
    return path


@pytest.fixture
def tidy(tidy_template, tmp_path) -> Run:
    """A KB of the tidy lab with the example scene asserted."""
    path = tmp_path / "tidy.kb"
    shutil.copy(tidy_template, path)
    run = Run(path)
    assert run("assert", str(EXAMPLES / "tidy-scene.yaml")).exit_code == 0
    return run


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def boxes_of(run: Run) -> dict[str, Box]:
    """Every box, as `pmk query features` would give it: read from the KB's asserted poses."""
    from pmk_cli.situation.layout import boxes
    from pmk_cli.storage.reader import opened

    with opened(str(run.kb)) as reader:
        return {b.id: b for b in boxes(reader.store)}


def extent(b: Box):
    half = [s / 2 for s in b.size]  # the tidy lab's boxes are axis-aligned
    return [c - h for c, h in zip(b.center, half)], [c + h for c, h in zip(b.center, half)]


def overlap(a: Box, b: Box) -> bool:
    (alo, ahi), (blo, bhi) = extent(a), extent(b)
    return all(min(ahi[k], bhi[k]) - max(alo[k], blo[k]) > EPS for k in range(3))


def replayed(start: dict[str, Box], plan: list[dict], containers=("crate",), fixed=("table",)) -> dict[str, Box]:
    """The test's own replay: picks of clear objects only, placed boxes within reach, free and
    resting on a top (or on a container's floor); the boxes at the end."""
    world = dict(start)
    held = None
    for k, step in enumerate(plan, 1):
        obj = step["object"]
        box = world[obj]
        if step["action"] in ("pick", "pick-off"):
            assert held is None, f"step {k}: the hand is full"
            lo, hi = extent(box)
            assert all(REACH[0][i] <= box.center[i] <= REACH[1][i] for i in range(3)), f"step {k}: {obj} out of reach"
            on_top = [o for o, b in world.items() if o != obj and _rests_on(b, box)]
            assert not on_top, f"step {k}: {obj} is picked from under {on_top}"
            held = obj
            continue
        assert step["action"] in ("place", "place-on", "put-in", "push"), step
        assert step["action"] == "push" or held == obj, f"step {k}: {obj} is placed without being held"
        moved = Box(obj, tuple(step["position"]), box.size, box.orientation)
        assert all(REACH[0][i] <= moved.center[i] <= REACH[1][i] for i in range(3)), f"step {k}: {obj} placed out of reach"
        for other, b in world.items():
            if other != obj and overlap(moved, b):
                assert other in containers and _inside(moved, b), f"step {k}: {obj} at {moved.center} overlaps {other}"
        bottom = moved.center[2] - moved.size[2] / 2
        supports = [o for o, b in world.items() if o != obj and (_rests_on(moved, b) or (o in containers and _inside(moved, b)
                                                                                         and abs(bottom - extent(b)[0][2]) <= EPS + 1e-9))]
        assert supports, f"step {k}: {obj} at {moved.center} rests on nothing"
        world[obj] = moved
        held = None
    assert held is None
    return world


def _rests_on(a: Box, b: Box) -> bool:
    (alo, ahi), (blo, bhi) = extent(a), extent(b)
    return abs(alo[2] - bhi[2]) <= EPS and all(alo[k] >= blo[k] - EPS and ahi[k] <= bhi[k] + EPS for k in (0, 1))


def _inside(a: Box, b: Box) -> bool:
    (alo, ahi), (blo, bhi) = extent(a), extent(b)
    return all(alo[k] >= blo[k] - EPS and ahi[k] <= bhi[k] + EPS for k in range(3))


def holds(final: dict[str, Box], item) -> bool:
    facts = {(f.subject, f.relation, f.object) for f in relations(list(final.values()))}
    if isinstance(item, list):
        return tuple(item) in facts
    if "position" in item:
        return max(abs(a - b) for a, b in zip(final[item["object"]].center, item["position"])) <= item.get("tolerance", 0.03) + 1e-9
    raise AssertionError(item)


# ---- goals as relations ------------------------------------------------------------------------


def test_tidy_up_plan_is_valid_and_the_goal_holds(tidy):
    result = tidy.json("plan", "--goal", str(EXAMPLES / "tidy-goal.yaml"))
    assert result["goal"] == [["mug1", "inside", "crate"], ["mug2", "inside", "crate"], ["plate2", "on", "plate1"]]
    final = replayed(boxes_of(tidy), result["plan"])
    assert all(holds(final, i) for i in result["goal"])
    assert "mug3" not in {s["object"] for s in result["plan"]}  # kept
    assert {s["action"] for s in result["plan"]} == {"pick", "place-on", "put-in"}
    assert all("position" in s for s in result["plan"] if s["action"] != "pick")


def test_an_object_on_top_moves_first(tidy, tmp_path):
    """plate2 on plate1, and the goal moves plate1: plate2 must come off first."""
    write(tmp_path, "s.yaml", "pmk: 1\nobjects:\n  - {id: plate2, pose: {position: [0.30, 0.20, 0.03]}}\n")
    assert tidy("assert", str(tmp_path / "s.yaml")).exit_code == 0
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: plate1, position: [0.30, -0.30, 0.01]}\n")
    result = tidy.json("plan", "--goal", goal)
    order = [s["object"] for s in result["plan"] if s["action"].startswith("pick")]
    assert order.index("plate2") < order.index("plate1")
    final = replayed(boxes_of(tidy), result["plan"])
    assert holds(final, result["goal"][0])


def test_a_swap_uses_a_free_spot_as_buffer(tidy, tmp_path):
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.45, -0.50, 0.05]}\n"
                                     "  - {object: mug2, position: [0.30, -0.50, 0.05]}\n")
    result = tidy.json("plan", "--goal", goal)
    assert len(result["plan"]) == 6  # one of them parked, the other moved, the first put back
    final = replayed(boxes_of(tidy), result["plan"])
    assert all(holds(final, i) for i in result["goal"])


def test_an_object_in_the_way_is_moved_out_of_it(tidy, tmp_path):
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.60, -0.50, 0.05]}\n")
    result = tidy.json("plan", "--goal", goal)
    assert [s["object"] for s in result["plan"]] == ["mug3", "mug3", "mug1", "mug1"]
    assert holds(replayed(boxes_of(tidy), result["plan"]), result["goal"][0])


def test_interchangeable_objects_take_the_nearest_goal_places(tidy):
    """The example target scene names the mugs as a simulator did: any mug may take any place."""
    result = tidy.json("plan", "--goal", str(EXAMPLES / "tidy-target.yaml"))
    assert result["matched"] == {"mug1": "mug2", "mug2": "mug3", "mug3": "mug1"}  # mug1 already stands at mug3's place
    assert len(result["plan"]) == 6
    final = replayed(boxes_of(tidy), result["plan"])
    named = {v: k for k, v in result["matched"].items()}
    for item in result["goal"]:
        if isinstance(item, dict):
            assert holds(final, {**item, "object": result["matched"].get(item["object"], item["object"])})
        else:
            assert holds(final, [result["matched"].get(item[0], item[0]), item[1], result["matched"].get(item[2], item[2])]), named
    exact = tidy.json("plan", "--goal", str(EXAMPLES / "tidy-target.yaml"), "--match", "identity")
    assert "matched" not in exact and len(exact["plan"]) == 8  # mug1 must make way for mug3 too
    assert all(holds(replayed(boxes_of(tidy), exact["plan"]), i) for i in exact["goal"])


def test_a_simulators_names_are_matched_by_class(tidy, tmp_path):
    scene = (EXAMPLES / "tidy-target.yaml").read_text().replace("id: mug1,", "id: sim_mug_a, class: Mug,").replace(
        "id: mug2,", "id: sim_mug_b, class: Mug,")
    result = tidy.json("plan", "--goal", write(tmp_path, "sim.yaml", scene))
    assert result["matched"] == {"sim_mug_a": "mug2", "sim_mug_b": "mug3", "mug3": "mug1"}
    assert {i["object"] for i in result["goal"] if isinstance(i, dict)} >= {"sim_mug_a", "sim_mug_b"}  # as the scene names them
    assert len(result["plan"]) == 6
    four = scene.replace("  - {id: plate1", "  - {id: sim_mug_c, class: Mug, pose: {position: [0.9, 0.6, 0.05]}}\n  - {id: plate1")
    refused = tidy("plan", "--goal", write(tmp_path, "four.yaml", four))
    assert refused.exit_code == 2 and "the target scene has 3 Mug objects the knowledge base does not name" in refused.output
    unknown = tidy("plan", "--goal", write(tmp_path, "u.yaml", "pmk: 1\nobjects:\n  - {id: thing, pose: {position: [0.3, 0.2, 0.05]}}\n"))
    assert unknown.exit_code == 2 and "needs `class:`" in unknown.output


def test_the_same_plan_in_every_process(tidy):
    """Planners ground in set order, which follows Python's string hash seed."""
    import os
    import subprocess

    from conftest import PMK

    out = {subprocess.run([PMK, "plan", "--goal", str(EXAMPLES / "tidy-goal.yaml"), "--kb", str(tidy.kb)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("0", "1", "2")}
    assert len(out) == 1 and "put-in" in out.pop()


def test_a_goal_that_already_holds_is_an_empty_plan(tidy, tmp_path):
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - [mug1, on, table]\n  - {object: mug3, position: [0.6, -0.5, 0.06]}\n")
    result = tidy("plan", "--goal", goal)
    assert result.exit_code == 0 and "the goal already holds; nothing to do" in result.stdout
    assert tidy.json("plan", "--goal", goal)["plan"] == []


# ---- no plan, and refused goals ----------------------------------------------------------------


def test_a_kept_object_in_the_way_is_the_reason(tidy, tmp_path):
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.60, -0.50, 0.05]}\nkeep: [mug3]\n")
    result = tidy("plan", "--goal", goal)
    assert result.exit_code == 1
    assert "mug1 at (0.60, -0.50, 0.05) within 0.03 m: the place is taken by mug3, which the goal keeps where it is" in result.stdout
    assert bfs(tidy("pddl", "domain").stdout, tidy("pddl", "problem", "--goal", goal).stdout) is None  # and there is none


def test_too_wide_for_the_gripper_is_the_reason_with_its_figures(tidy, tmp_path):
    lab = (EXAMPLES / "tidy-lab.yaml").read_text().replace(
        "  Table: {parent: Furniture}", "  Pot: {parent: MovableObject, size: [0.12, 0.12, 0.12], mass: 1.0, grasp: [{part: body, width: 0.11}]}\n"
                                        "  Table: {parent: Furniture}")
    write(tmp_path, "tidy-lab.yaml", lab)
    write(tmp_path, "s.yaml", "pmk: 1\nlab: tidy-lab.yaml\nobjects:\n  - {id: pot1, class: Pot, pose: {position: [0.75, -0.2, 0.06]}}\n")
    run = Run(tmp_path / "pot.kb")
    assert run("assert", str(tmp_path / "s.yaml")).exit_code == 0
    result = run("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - [pot1, on, table]\n  - {object: pot1, position: [0.4, 0.0, 0.06]}\n"))
    assert result.exit_code == 1
    assert "pot1 (0.11 m wide) fits no gripper of ur (max 0.08 m)" in result.stdout


@pytest.mark.parametrize("text, message", [
    ("pmk-goal: 1\ngoal:\n  - [mugg1, inside, crate]\n", "unknown object 'mugg1'"),
    ("pmk-goal: 1\ngoal:\n  - {object: mug1, region: PR5}\n", "PR5"),
    ("pmk-goal: 1\ngoal:\n  - [mug1, inside, crate]\n  - [crate, inside, mug1]\n",
     "line 4, field 'goal[1]': mug1 and crate cannot each be on or inside the other (goal[0] and goal[1])"),
    ("pmk-goal: 1\ngoal:\n  - [mug1, inside, mug1]\n", "mug1 cannot be inside itself"),
    ("pmk-goal: 1\ngoal:\n  - [mug1, inside, crate]\nkeep: [mug1]\n", "must not be moved, and the goal says where it must end"),
    ("pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.3, 0.2]}\n", "field 'goal[0].position': must be a list of 3 numbers, got a list of 2"),
    ("pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.3, 0.2, 0.05], tolerance: 5}\n", "tolerance"),
    ("pmk-goal: 1\ngoal:\n  - [mug1, under, crate]\n", "'under' is not a relation a goal takes: on or inside"),
    ("pmk-goal: 1\ngoal:\n  - [mug1, inside]\n", "a relation is [object, on|inside, what], got a list of 2"),
    ("pmk-goal: 1\ngoal:\n  - [mugg1, inside, crate]\n  - {object: mug2, region: table}\nkeep: [mug9]\n", "3 problems found"),
    ("pmk-goal: 1\ngoal: []\nmatch: any\n", "match"),
    ("pmk-goal: 2\ngoal:\n  - [mug1, inside, crate]\n", "must be the integer 1"),
])
def test_unknown_names_and_contradictions_exit_2(tidy, tmp_path, text, message):
    before = Path(tidy.kb).read_bytes()
    result = tidy("plan", "--goal", write(tmp_path, "g.yaml", text))
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert Path(tidy.kb).read_bytes() == before


def test_a_position_with_nothing_under_it_is_the_reason(tidy, tmp_path):
    result = tidy("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.3, 0.2, 0.4]}\n"))
    assert result.exit_code == 1 and "nothing to rest on there" in result.stdout


# ---- the case study: the task is one goal --------------------------------------------------------


def test_a_region_goal_plans_as_the_task(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    task = run.json("plan", "serve", "wineglass01", "--to", "PR5")
    goal = run.json("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: wineglass01, region: PR5}\n"))
    keys = ("action", "arm", "object", "from", "to")
    # the same steps (the goal search clears the hand-over region before it picks the glass up;
    # the task's planner picks first): the hand-over through PR3, can01 pushed to PR4
    assert sorted(tuple(s[k] for k in keys) for s in goal["plan"]) == sorted(tuple(s[k] for k in keys) for s in task["plan"])


def test_objects_the_goal_does_not_involve_stay_out_of_the_problem(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    extra = {"pmk": 1, "objects": [{"id": f"o{i}", "class": "Cup", "pose": {"position": [3.0 + 0.15 * (i % 20), -2.0 + 0.15 * (i // 20), 0.05]}}
                                   for i in range(200)]}
    assert run("assert", write(tmp_path, "extra.json", json.dumps(extra))).exit_code == 0
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: wineglass01, region: PR5}\n")
    problem = run.json("pddl", "problem", "--goal", goal)
    movable = [line for line in problem["problem"].splitlines() if line.strip().endswith("- movable")][0]
    assert set(movable.split()[:-2]) == {"wineglass01", "can01"}  # the glass, and the can in PR3 on its way
    task = run.json("pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5")
    assert not any(f[1].startswith("o") and f[1][1:].isdigit() for f in task["init"] if len(f) > 1)


# ---- pictures, PDDL, the server --------------------------------------------------------------------


def test_show_draws_the_goal_plan(tidy, tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "goal.svg"
    result = tidy.json("show", "--goal", str(EXAMPLES / "tidy-goal.yaml"), "--out", str(out))
    assert out.stat().st_size > 1000 and len(result["plan"]) == 6
    svg = out.read_text()
    assert 'id="step6.label"' in svg and 'id="step7.label"' not in svg  # a label per step: the 6th is the last


def test_the_goal_problem_reads_with_the_pddl_package_and_pyperplan_solves_it(tidy, tmp_path):
    from pddl import parse_domain, parse_problem

    domain = tidy("pddl", "domain").stdout
    problem = tidy("pddl", "problem", "--goal", str(EXAMPLES / "tidy-goal.yaml")).stdout
    d, p = write(tmp_path, "d.pddl", domain), write(tmp_path, "p.pddl", problem)
    assert {a.name for a in parse_domain(d).actions} >= {"pick", "place", "place-on", "pick-off", "put-in"}
    parsed = parse_problem(p)
    assert len(parsed.goal.operands) == 3
    assert bfs(domain, problem) is not None
    data = tidy.json("pddl", "problem", "--goal", str(EXAMPLES / "tidy-goal.yaml"))
    assert data["locations"]["goal-mug1"]["mug1"][2] == pytest.approx(0.06)


def test_serve_answers_goal_plans(tidy):
    requests = [{"id": 1, "query": "plan_goal", "args": {"goal": {"pmk-goal": 1, "goal": [["mug1", "inside", "crate"]]}}},
                {"id": 2, "query": "plan_goal", "args": {"goal": str(EXAMPLES / "tidy-goal.yaml")}},
                {"id": 3, "query": "pddl_problem_goal", "args": {"goal": str(EXAMPLES / "tidy-goal.yaml")}},
                {"id": 4, "query": "plan_goal", "args": {"goal": {"pmk-goal": 1, "goal": [["nothing", "inside", "crate"]]}}}]
    result = tidy("serve", input="\n".join(json.dumps(r) for r in requests) + "\n")
    replies = [json.loads(line) for line in result.stdout.splitlines()]
    assert [s["action"] for s in replies[0]["result"]["plan"]] == ["pick", "put-in"]
    assert replies[1]["result"]["plan"] == tidy.json("plan", "--goal", str(EXAMPLES / "tidy-goal.yaml"))["plan"]
    assert replies[2]["result"]["problem"].startswith("(define (problem goal-ur)")
    assert replies[3]["error"]["code"] == 2 and "nothing" in replies[3]["error"]["message"]


def bfs(domain: str, problem: str):
    """The test's own search: pyperplan's breadth-first search, complete and blind."""
    from pyperplan import grounding
    from pyperplan.pddl.parser import Parser
    from pyperplan.search import breadth_first_search

    parser = Parser(None)
    parser.domInput, parser.probInput = domain, problem
    task = grounding.ground(parser.parse_problem(parser.parse_domain(read_from_file=False), read_from_file=False))
    return breadth_first_search(task)


# ---- random scenes and goals -----------------------------------------------------------------------

CELLS = [(x, y) for x in (0.30, 0.45, 0.60, 0.75) for y in (-0.50, -0.35, -0.20)]
PLATE_CELLS = [(0.25, 0.15), (0.25, 0.45)]


@st.composite
def situations(draw):
    mugs = draw(st.integers(1, 3))
    cells = draw(st.permutations(CELLS))
    scene = [{"id": f"mug{k}", "class": "Mug", "pose": {"position": [*cells[k], 0.05]}} for k in range(mugs)]
    scene.append({"id": "crate", "class": "Crate", "pose": {"position": [0.6, 0.4, 0.075]}})
    stacked = draw(st.booleans())
    scene.append({"id": "plate1", "class": "Plate", "pose": {"position": [*PLATE_CELLS[0], 0.01]}})
    scene.append({"id": "plate2", "class": "Plate", "pose": {"position": [*PLATE_CELLS[0 if stacked else 1], 0.03 if stacked else 0.01]}})
    goal: list = []
    free = [c for c in CELLS if c not in cells[:mugs]]
    for k in range(mugs):
        choice = draw(st.sampled_from(["none", "crate", "cell", "cell-taken"]))
        if choice == "crate":
            goal.append([f"mug{k}", "inside", "crate"])
        elif choice == "cell" and free:
            goal.append({"object": f"mug{k}", "position": [*free.pop(draw(st.integers(0, len(free) - 1))), 0.05]})
        elif choice == "cell-taken" and mugs > 1:  # where another mug stands now (it must make way, unless kept)
            other = draw(st.sampled_from([j for j in range(mugs) if j != k]))
            goal.append({"object": f"mug{k}", "position": [*cells[other], 0.05]})
    plates = draw(st.sampled_from(["none", "stack", "unstack", "flip"]))
    if plates == "stack":
        goal.append(["plate2", "on", "plate1"])
    elif plates == "unstack":
        goal.append({"object": "plate2", "position": [*PLATE_CELLS[1], 0.01]})
    elif plates == "flip":
        goal.append(["plate1", "on", "plate2"])
    if not goal:
        goal.append(["mug0", "on", "table"])
    named = {n for i in goal for n in ([i[0], i[2]] if isinstance(i, list) else [i["object"]])}
    keep = draw(st.lists(st.sampled_from([o["id"] for o in scene if o["id"] not in named] or ["table"]), unique=True, max_size=2))
    return scene, {"pmk-goal": 1, "goal": goal, **({"keep": keep} if keep and keep != ["table"] else {})}


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(situations())
def test_random_goals_plans_are_valid_and_none_is_missed(tidy_template, tmp_path_factory, situation):
    scene, goal = situation
    path = tmp_path_factory.mktemp("random") / "r.kb"
    shutil.copy(tidy_template, path)
    assert_data(str(path), [("scene.json", json.dumps({"pmk": 1, "objects": scene}).encode())])
    run = Run(path)
    goal_file = write(path.parent, "goal.json", json.dumps(goal))
    result = run("plan", "--goal", goal_file, "--json")
    assert result.exit_code in (0, 1), result.output
    data = json.loads(result.stdout)
    event(f"exit {result.exit_code}")  # pytest --hypothesis-show-statistics: how many of each
    if result.exit_code == 0:
        final = replayed(boxes_of(run), data["plan"])
        assert all(holds(final, i) for i in data["goal"]), (goal, data["plan"])
        return
    problem = run("pddl", "problem", "--goal", goal_file)
    if problem.exit_code == 0:  # pmk's problem has no plan: the test's blind search must find none either
        assert bfs(run("pddl", "domain").stdout, problem.stdout) is None, (goal, data["reasons"])


# ---- issue 35: what users met, each seen ---------------------------------------------------
def test_contradictions_and_insides_of_what_is_no_container_are_exit_2_at_reading(run, scene_file, tmp_path):
    run("assert", scene_file("serve-wineglass"))
    both = run("plan", "--goal", write(tmp_path, "b.yaml", "pmk-goal: 1\ngoal:\n  - [wineglass01, on, servingTable]\n"
                                                        "  - [wineglass01, inside, box01]\n"))
    assert both.exit_code == 2 and "line 4" in both.output
    assert "wineglass01 cannot be on servingTable and inside box01: it rests on or in one thing" in both.output
    solid = run("plan", "--goal", write(tmp_path, "s.yaml", "pmk-goal: 1\ngoal:\n  - [wineglass01, inside, can01]\n"))
    assert solid.exit_code == 2 and "can01 is not a container: nothing goes inside it" in solid.output


def test_a_sunk_target_box_rests_on_its_support_and_cups_nest(tidy, tmp_path):
    """A target scene whose box sinks 2 mm into the table is on it, not inside it; a mug into
    the crate by its position; both plan (the replay and the final check pass), never exit 3."""
    target = write(tmp_path, "t.yaml", "pmk: 1\nobjects:\n  - {id: mug1, pose: {position: [0.40, 0.10, 0.048]}}\n"
                                       "  - {id: mug2, pose: {position: [0.55, 0.40, 0.06]}}\n")
    result = tidy("plan", "--goal", target, "--json", "--match", "identity")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert ["mug1", "on", "table"] in data["goal"] and ["mug2", "inside", "crate"] in data["goal"]


def test_an_object_standing_at_a_position_goal_makes_way_first(tidy, tmp_path):
    """mug1's goal is where mug2 stands, and mug2 is not in the goal: mug2 goes aside, mug1 goes there."""
    result = tidy.json("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.45, -0.50, 0.05]}\n"))
    assert [(s["action"], s["object"], s.get("why")) for s in result["plan"]][:2] == [("pick", "mug2", "aside"), ("place", "mug2", "aside")]
    assert result["plan"][-1]["object"] == "mug1" and result["plan"][-1]["position"] == pytest.approx([0.45, -0.50, 0.05])


def test_a_turn_is_one_grasp_when_the_grasp_keeps_its_axis_level(tidy, tmp_path):
    """A mug laid on its side, about its x axis: held across its x, it turns in one pick and place."""
    result = tidy.json("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.60, -0.20, 0.04], "
                                                                 "rpy: [1.5708, 0, 0]}\n"))
    assert [s["action"] for s in result["plan"]] == ["pick", "place"]
    assert result["plan"][0]["grasp"]["axis"] == "x"
    assert result["plan"][1]["orientation"] == pytest.approx([0.7071, 0, 0, 0.7071], abs=1e-3)
    stays = tidy.json("plan", "--goal", write(tmp_path, "h.yaml", "pmk-goal: 1\ngoal:\n  - {object: mug1, position: [0.30, -0.50, 0.05], "
                                                                "rpy: [0, 0, 3.1416]}\n"))
    assert stays["plan"] == []  # a half-turn about z is the same box: the goal holds


def test_timeout_cuts_a_search_off_and_says_so(tidy, tmp_path):
    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - [mug1, inside, crate]\n")
    result = tidy("plan", "--goal", goal, "--timeout", "0", "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["cut_off"] is True and "cut off by --timeout" in data["reasons"][0]


# ---- what a newcomer's kitting cell found (issue 35, after the search) -----------------------
KIT_LAB = """pmk-lab: 1
lab: kit-cell
classes:
  Tray: {parent: [Container, MovableObject], size: [0.30, 0.20, 0.04], mass: 0.5, grasp: [{part: rim, width: 0.01}]}
  Bearing: {parent: MovableObject, size: [0.047, 0.047, 0.014], mass: 0.1, symmetry: cylinder, grasp: [{part: outer_ring, width: 0.047}]}
  Bracket: {parent: MovableObject, size: [0.06, 0.04, 0.02], mass: 0.1, grasp: [{part: flange, width: 0.04}]}
  Spacer: {parent: MovableObject, size: [0.08, 0.08, 0.05], mass: 0.2, grasp: [{part: body, width: 0.08}]}
  Table: {parent: Furniture}
robots:
  ur:
    arms:
      arm:
        payload: 3.0
        reach: [{name: front, min: [0.1, -0.8, -0.1], max: [1.0, 0.8, 0.8]}]
        gripper: {kind: parallel, max_aperture: 0.085, max_push_force: 20.0}
furniture:
  table: {class: Table, pose: {position: [0.55, 0.0, -0.025]}, size: [0.9, 1.6, 0.05]}
regions:
  KIT: {on: table, min: [0.50, 0.20], max: [0.80, 0.40]}
objects:
  tray01: {class: Tray, regions: [KIT]}
"""


@pytest.fixture
def kit(tmp_path) -> Run:
    write(tmp_path, "kit.yaml", KIT_LAB)  # a grasp part named with _ (outer_ring) is accepted
    write(tmp_path, "s.yaml", "pmk: 1\nlab: kit.yaml\nobjects:\n  - {id: tray01, pose: {position: [0.65, 0.30, 0.02]}}\n"
                              + "".join(f"  - {{id: b{k}, class: Bearing, pose: {{position: [{0.25 + 0.1 * k}, -0.3, 0.007]}}}}\n" for k in range(4))
                              + "  - {id: br1, class: Bracket, pose: {position: [0.3, 0.0, 0.03], rpy: [1.5708, 0, 0]}}\n"
                              + "  - {id: sp1, class: Spacer, pose: {position: [0.5, 0.0, 0.025]}}\n")
    run = Run(tmp_path / "kit.kb")
    assert run("assert", str(tmp_path / "s.yaml")).exit_code == 0
    return run


def test_parts_packed_into_a_tray_on_a_region_keep_clear_of_each_other(kit, tmp_path):
    from pmk_cli.planning.goals.places import Extent
    from pmk_cli.situation.relations import Box

    goal = write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n" + "".join(f"  - [b{k}, inside, tray01]\n" for k in range(4)))
    plan = kit.json("plan", "--goal", goal)["plan"]
    placed = [Extent.of(Box(s["object"], tuple(s["position"]), (0.047, 0.047, 0.014), tuple(s["orientation"])))
              for s in plan if s["action"] == "put-in"]
    assert len(placed) == 4
    assert all(not a.overlaps(b, gap=0.01 + 0.004) for i, a in enumerate(placed) for b in placed[i + 1:])  # 4 mm apart at least
    problem = kit("pddl", "problem", "--goal", goal)  # the tray's inside is not the KIT region it stands on: solvable
    from pmk_cli.planning.planners import pyperplan
    assert pyperplan(kit("pddl", "domain").stdout, problem.stdout, optimal=False) is not None


def test_a_grasp_that_would_close_vertically_is_not_taken(kit, tmp_path):
    """br1 lies on its side, its only grasp (across its thickness, y) pointing up: a finger would go into the table."""
    result = kit("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: br1, position: [0.3, 0.2, 0.03], "
                                                          "rpy: [1.5708, 0, 0]}\n"), "--json")
    assert result.exit_code == 1, result.output
    assert "no grasp of its (flange) turns it as the goal asks" in json.loads(result.stdout)["reasons"][0]


def test_on_a_top_smaller_than_the_object_is_the_reason(kit, tmp_path):
    result = kit("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - [sp1, on, b0]\n"), "--json")
    assert result.exit_code == 1
    assert "sp1's footprint (0.080 x 0.080 m) is larger than b0's top (0.047 x 0.047 m)" in json.loads(result.stdout)["reasons"][0]


def test_a_region_goal_moves_what_stands_in_the_region(kit, tmp_path):
    kit("assert", write(tmp_path, "m.yaml", "pmk: 1\nobjects:\n  - {id: tray01, pose: {position: [0.30, 0.40, 0.02]}}\n"
                                            "  - {id: b0, pose: {position: [0.65, 0.30, 0.007]}}\n"))
    plan = kit.json("plan", "--goal", write(tmp_path, "g.yaml", "pmk-goal: 1\ngoal:\n  - {object: tray01, region: KIT}\n"))["plan"]
    assert [(s["object"], s.get("why")) for s in plan if s["action"] == "place"] == [("b0", "aside"), ("tray01", None)]
