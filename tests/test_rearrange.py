"""Real rearrangement (docs/goals.md): 44 initial -> target scene pairs of household objects on a
benchmark-like tabletop (tests/data/tidy-pairs: a UR5e-like arm with a 0.085 m parallel gripper,
a 0.9 x 1.5 m table; objects laid flat, stood up, turned over, bowls on plates, lids, stacks,
nested cups and bowls, fruit into a box, books into a holder, utensils into a holder, copies
matched, objects in each other's places, trays on regions filled, objects in the way, goals of
6 to 12 items). Every plan is checked by tests/tidy_check.py, a replay of its own, and scored as
table-organisation benchmarks do: an object succeeds when the 3-D IoU of its box at the plan's
end and its target box exceeds 0.2. Random pairs (hypothesis) never get exit 3."""

from __future__ import annotations

import json
import math
import random
from pathlib import Path

import pytest
import tidy_check
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import Run

DATA = Path(__file__).parent / "data" / "tidy-pairs"
PAIRS = json.loads((DATA / "pairs" / "index.json").read_text())


def _plan(tmp: Path, pair: Path, target: Path | None = None, *args: str) -> tuple[int, dict, str]:
    """Assert the pair's initial scene into a fresh KB and plan to its target: (exit, JSON, output)."""
    run = Run(tmp / "pair.kb")
    done = run("assert", str(pair / "initial.yaml"))
    assert done.exit_code == 0, done.output
    result = run("plan", "--goal", str(target or pair / "target.yaml"), "--json", *args)
    assert result.exit_code in (0, 1), result.output  # never 2 (the pairs are good input), never 3
    return result.exit_code, json.loads(result.stdout), result.output


@pytest.fixture(scope="module")
def plans(tmp_path_factory) -> dict[str, tuple[int, dict]]:
    """Every pair planned once, for the tests below."""
    out = {}
    for entry in PAIRS:
        tmp = tmp_path_factory.mktemp(entry["name"])
        code, data, _ = _plan(tmp, DATA / "pairs" / entry["name"])
        out[entry["name"]] = (code, data)
    return out


@pytest.mark.parametrize("entry", PAIRS, ids=[e["name"] for e in PAIRS])
def test_each_pair_plans_or_says_why_and_the_checker_passes_the_plan(plans, entry):
    code, data = plans[entry["name"]]
    if entry["expect"] == "no-plan":  # a book held only across its thickness cannot lie flat; a melon fits no gripper
        assert code == 1 and data["reasons"], data
        return
    assert code == 0, data.get("reasons")
    report = tidy_check.check(DATA / "pairs" / entry["name"], data)
    assert report.ok, report.failures
    assert report.score >= 0.9, report.iou


def test_the_benchmark_score_over_every_pair(plans):
    scores = [tidy_check.check(DATA / "pairs" / name, data).score for name, (_code, data) in plans.items()]
    assert sum(scores) / len(scores) >= 0.9, scores


def test_every_place_says_its_orientation_and_every_pick_its_grasp(plans):
    code, data = plans["p05_shampoo_stand"]
    places = [s for s in data["plan"] if s["action"] in ("place", "place-on", "put-in", "push")]
    picks = [s for s in data["plan"] if s["action"] in ("pick", "pick-off")]
    assert places and all(len(s["orientation"]) == 4 and len(s["position"]) == 3 for s in places)
    assert picks and all(s["grasp"]["axis"] in "xyz" and s["grasp"]["part"] for s in picks)


def test_a_turn_no_grasp_makes_names_the_object_and_its_grasp(plans):
    _code, data = plans["p02_book_flat_infeasible"]
    assert any("no grasp of its (cover) turns it as the goal asks" in r for r in data["reasons"]), data["reasons"]


def test_too_wide_names_the_figure(plans):
    _code, data = plans["p40_too_wide"]
    assert any("(0.16 m wide) fits no gripper of ur5e (max 0.085 m)" in r for r in data["reasons"]), data


def test_objects_in_each_others_places_go_aside_and_come_back(plans):
    _code, data = plans["p32_swap_boxes"]
    assert len(data["plan"]) == 6 and [s.get("why") for s in data["plan"]].count("aside") == 2  # one waits on a free spot
    # a bowl 3 mm into the plate's goal footprint (within the relations' 0.01 m) does not block
    # it: the plate goes first, then the bowl onto it
    _code, data = plans["p34_bowl_in_plate_footprint"]
    placed = [s["object"] for s in data["plan"] if s["action"] not in ("pick", "pick-off")]
    assert placed == sorted(placed, key=lambda o: not o.startswith("pl")), placed


def test_the_initial_scene_as_its_own_target_is_an_empty_plan(tmp_path):
    pair = DATA / "pairs" / "p06_drill_stand"
    target = yaml.safe_load((pair / "initial.yaml").read_text())  # the initial scene as its own target: nothing to do
    target["lab"] = str(DATA / "lab.yaml")
    path = tmp_path / "same.yaml"
    path.write_text(yaml.safe_dump(target))
    code, data, _ = _plan(tmp_path, pair, path)
    assert code == 0 and data["plan"] == [], data


# ---- random pairs -------------------------------------------------------------------------
LAB = yaml.safe_load((DATA / "lab.yaml").read_text())
SMALL = ["Apple", "Orange", "Mug", "CupSmall", "ShampooBottle", "ChipsCan", "SnackBox", "Notebook", "BowlSmall", "PlateSmall"]
TOP = 0.0  # the table's top


def _resting(cls: str, lying: int, yaw: float) -> tuple[list[float], list[float]]:
    """A class's box resting on the table: (rpy, its vertical half extent)."""
    size = LAB["classes"][cls]["size"]
    rpy = [[0.0, 0.0, yaw], [math.pi / 2, 0.0, yaw], [0.0, math.pi / 2, yaw]][lying]
    up = [size[2], size[1], size[0]][lying]
    return rpy, up / 2


@st.composite
def pairs(draw):
    rng = random.Random(draw(st.integers(0, 10_000)))
    n = draw(st.integers(1, 5))
    cells = [(0.20 + 0.16 * i, -0.45 + 0.16 * j) for i in range(4) for j in range(6)]
    rng.shuffle(cells)
    objects, targets = [], []
    for k in range(n):
        cls = rng.choice(SMALL)
        for place, out in ((cells[2 * k], objects), (cells[2 * k + 1], targets)):
            lying = rng.choice([0, 0, 1, 2]) if cls not in ("PlateSmall", "BowlSmall") else 0
            rpy, half = _resting(cls, lying, rng.choice([0.0, math.pi / 2, rng.uniform(-0.5, 0.5)]))
            noise = [rng.uniform(-0.003, 0.003) for _ in range(3)] if out is targets else [0, 0, 0]
            out.append({"id": f"o{k}", "class": cls, "pose": {"position": [round(place[0] + noise[0], 4), round(place[1] + noise[1], 4),
                                                                            round(TOP + half + noise[2], 4)],
                                                              "rpy": [round(v, 4) for v in rpy]}})
    if len(targets) > 1 and rng.random() < 0.4:  # one target where another object stands now: it must make way
        targets[0]["pose"]["position"][:2] = objects[1]["pose"]["position"][:2]
    keep = [t for t in targets if rng.random() < 0.8]
    return objects, keep or targets[:1]


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pairs())
def test_random_pairs_plan_or_say_why_and_never_exit_3(tmp_path_factory, pair):
    _random_pair(tmp_path_factory, pair)


@pytest.mark.long
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pairs())
def test_random_pairs_plan_or_say_why_and_never_exit_3_at_length(tmp_path_factory, pair):
    _random_pair(tmp_path_factory, pair)


def _random_pair(tmp_path_factory, pair):
    objects, targets = pair
    tmp = tmp_path_factory.mktemp("random")
    folder = tmp / "pair"
    folder.mkdir()
    for name, objs in (("initial", objects), ("target", targets)):
        (folder / f"{name}.yaml").write_text(yaml.safe_dump({"pmk": 1, "lab": str(DATA / "lab.yaml"), "objects": objs}))
    code, data, output = _plan(tmp, folder)
    if code == 1:
        assert data["reasons"] and all(isinstance(r, str) and r for r in data["reasons"]), output
        return
    report = tidy_check.check(folder, data)
    assert report.ok, (report.failures, data["plan"])
