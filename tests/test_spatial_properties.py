"""Properties of the spatial relations (relations.md), over random boxes."""

from hypothesis import given, settings
from hypothesis import strategies as st

from pmk_cli.situation.geometry import quat_from_rpy
from pmk_cli.situation.relations import Box, relations

coord = st.floats(-1, 1, allow_nan=False).map(lambda v: round(v, 2))
extent = st.floats(0.02, 0.6, allow_nan=False).map(lambda v: round(v, 2))
angle = st.sampled_from([0.0, 0.3, 1.5707963267948966])


@st.composite
def scenes(draw):
    n = draw(st.integers(2, 7))
    out = []
    for i in range(n):
        q = quat_from_rpy(0.0, 0.0, draw(angle))
        out.append(Box(f"b{i}", (draw(coord), draw(coord), draw(coord)), (draw(extent), draw(extent), draw(extent)), q))
    return out


CONVERSE = {"above": "below", "below": "above", "inside": "contains", "contains": "inside",
            "left": "right", "right": "left", "behind": "in_front_of", "in_front_of": "behind"}


@settings(max_examples=200, deadline=None)
@given(scenes())
def test_converse_pairs_agree(boxes):
    facts = {(f.subject, f.relation, f.object) for f in relations(boxes)}
    for s, r, o in facts:
        if r in CONVERSE:
            assert (o, CONVERSE[r], s) in facts


@settings(max_examples=200, deadline=None)
@given(scenes())
def test_on_implies_above_and_nothing_relates_to_itself(boxes):
    facts = {(f.subject, f.relation, f.object) for f in relations(boxes)}
    assert all(s != o for s, _, o in facts)
    assert all((s, "above", o) in facts for s, r, o in facts if r == "on")


@settings(max_examples=100, deadline=None)
@given(scenes(), st.randoms())
def test_order_of_input_does_not_matter(boxes, rnd):
    shuffled = list(boxes)
    rnd.shuffle(shuffled)
    assert relations(boxes) == relations(shuffled)


def test_rotated_box_uses_its_aabb():
    # a 0.4 x 0.02 plank turned 90 degrees about z spans y, not x
    plank = Box("plank", (0.0, 0.0, 0.11), (0.4, 0.02, 0.02), quat_from_rpy(0, 0, 1.5707963267948966))
    table = Box("table", (0.0, 0.0, 0.05), (0.1, 0.5, 0.1), (0, 0, 0, 1))
    facts = {(f.subject, f.relation, f.object) for f in relations([plank, table])}
    assert ("plank", "on", "table") in facts


def _as_set(pairs):
    return {(name, i, j) for name, (ii, jj) in pairs.items() for i, j in zip(ii.tolist(), jj.tolist())}


@settings(max_examples=150, deadline=None)
@given(scenes(), st.sampled_from([0.0, 0.01, 0.05]), st.sampled_from([None, 0.0, 0.3]))
def test_sweep_equals_dense_on_random_scenes(boxes, eps, max_distance):
    from pmk_cli.situation.relations import relation_pairs

    dense = relation_pairs(boxes, eps, max_distance=max_distance, dense=True)
    sweep = relation_pairs(boxes, eps, max_distance=max_distance, dense=False)
    assert _as_set(sweep) == _as_set(dense)


def test_sweep_equals_dense_on_1000_objects():
    import random

    from pmk_cli.situation.relations import relation_pairs

    rng = random.Random(11)
    for spread in (1.0, 8.0):  # crowded (300,000 facts) and spread out
        boxes = [Box(f"b{i}", (rng.uniform(0, spread), rng.uniform(0, spread), rng.choice([0.05, 0.1, rng.uniform(0, 0.5)])),
                     (rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.3)),
                     quat_from_rpy(0.0, 0.0, rng.uniform(0, 3)) if rng.random() < 0.3 else (0.0, 0.0, 0.0, 1.0))
                 for i in range(1000)]
        dense = relation_pairs(boxes, dense=True)
        sweep = relation_pairs(boxes, dense=False)
        assert _as_set(sweep) == _as_set(dense) and len(_as_set(dense)) > 1000


@st.composite
def nested(draw):
    """Boxes on a coarse grid, some standing on others, some inside others (trays, floors a
    few millimetres thick): where the resting rule decides."""
    n = draw(st.integers(3, 9))
    grid = st.sampled_from([0.0, 0.1, 0.2])
    out = []
    for i in range(n):
        w, h = draw(st.sampled_from([0.06, 0.25, 0.5])), draw(st.sampled_from([0.02, 0.05, 0.1]))
        z = draw(st.sampled_from([0.0, 0.003, 0.05, 0.1, 0.105])) + h / 2
        out.append(Box(f"b{i}", (draw(grid), draw(grid), z), (w, w, h), (0.0, 0.0, 0.0, 1.0)))
    return out


def _table1(lo, hi, eps):
    """relations.md's on and inside, pair by pair, from the text (not pmk's arrays)."""
    n = len(lo)

    def within(a, b, k):
        return lo[a][k] >= lo[b][k] - eps and hi[a][k] <= hi[b][k] + eps

    on = {(a, b) for a in range(n) for b in range(n) if a != b and within(a, b, 0) and within(a, b, 1)
          and abs(lo[a][2] - hi[b][2]) <= eps}
    inside = {(a, b) for a in range(n) for b in range(n) if a != b and within(a, b, 0) and within(a, b, 1)
              and min(hi[a][2], hi[b][2]) - max(lo[a][2], lo[b][2]) > eps}
    return on, inside


@settings(max_examples=200, deadline=None)
@given(nested(), st.sampled_from([0.0, 0.01]))
def test_on_is_table_1_less_what_rests_in_a_container_over_it(boxes, eps):
    """on(A,B) is Table 1's unless some third C holds A (A inside C, C not inside A, A's bottom
    above C's) and C is on B (Table 1's), both in the whole computation and re-computed for a
    few boxes against the rest."""
    import numpy as np

    from pmk_cli.situation.relations import aabbs, pairs_against, pairs_of

    lo, hi = aabbs(boxes)
    lo, hi = lo.tolist(), hi.tolist()
    on, inside = _table1(lo, hi, eps)
    def holds(c, a):
        return (a, c) in inside and (c, a) not in inside and lo[a][2] - lo[c][2] > 1e-6

    expected = {(a, b) for a, b in on if not any(holds(c, a) and (c, b) in on for c in range(len(boxes)) if c not in (a, b))}
    lo, hi = np.array(lo), np.array(hi)
    whole = pairs_of(lo, hi, eps)
    assert set(zip(*(x.tolist() for x in whole["on"]))) == expected
    rows = np.array([0, len(boxes) - 1])
    part = pairs_against(lo, hi, rows, eps)
    assert set(zip(*(x.tolist() for x in part["on"]))) == {(a, b) for a, b in expected if a in rows or b in rows}


# ---- the stored situation under random edits: deltas against a fresh computation -----------
_CLASSES = ["Wineglass", "Can", "Cup", "Box"]


@st.composite
def _placed(draw):
    """(class, position, size): half the objects stand on the main table (its top is z = 0 in
    ioc-lab), where they are `on` it and may occupy its placement regions."""
    h = draw(st.sampled_from([0.06, 0.1, 0.15]))
    kind = draw(st.sampled_from(["stand", "float", "tray", "in a tray"]))
    if kind in ("tray", "in a tray"):  # trays on a coarse grid, parts on their 4 mm floors
        x, y = draw(st.sampled_from([0.3, 0.55])), draw(st.sampled_from([-0.4, 0.0, 0.4]))
        if kind == "tray":
            return "Box", [x, y, 0.025], [0.24, 0.24, 0.05]
        return draw(st.sampled_from(_CLASSES)), [x + draw(st.sampled_from([-0.05, 0.05])), y, 0.004 + h / 2], [0.08, 0.08, h]
    x, y = draw(st.integers(20, 70)) / 100, draw(st.integers(-70, 70)) / 100
    z = h / 2 if kind == "stand" else draw(st.integers(0, 30)) / 100
    return draw(st.sampled_from(_CLASSES)), [x, y, z], [0.08, 0.08, h]


@st.composite
def edit_runs(draw):
    """A scene of 15-40 objects on and around the lab's main table, then three edits, each
    moving, adding or retracting a few objects."""
    n = draw(st.integers(15, 40))
    scene = {f"o{i}": draw(_placed()) for i in range(n)}
    edits = []
    for _ in range(3):
        kind = draw(st.sampled_from(["move", "add", "retract"]))
        ids = draw(st.lists(st.integers(0, n + 5), min_size=1, max_size=4, unique=True))
        edits.append((kind, [f"o{i}" for i in ids], [draw(_placed()) for _ in ids]))
    return scene, edits


@settings(max_examples=12, deadline=None)
@given(edit_runs())
def test_edits_stored_as_deltas_equal_a_fresh_computation(tmp_path_factory, template_kb, run_data):
    import json
    import shutil

    import pytest

    from conftest import Run
    from pmk_cli.situation import stored as situation

    scene, edits = run_data
    tmp = tmp_path_factory.mktemp("edits")
    kb, fresh = tmp / "edited.kb", tmp / "fresh.kb"
    shutil.copy(template_kb, kb)
    shutil.copy(template_kb, fresh)

    def write(name, objects):
        path = tmp / name
        path.write_text(json.dumps({"pmk": 1, "objects": [{"id": i, "class": c, "pose": {"position": p}, "size": z}
                                                          for i, (c, p, z) in objects.items()]}))
        return str(path)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(situation, "INCREMENTAL_SHARE", 1.0)
        mp.setattr(situation, "DELTA_SHARE", 10.0)
        assert Run(kb)("assert", write("s.json", scene)).exit_code == 0
        for k, (kind, ids, placed) in enumerate(edits):
            if kind == "retract":
                gone = [i for i in ids if i in scene]
                if gone:
                    assert Run(kb)("retract", *gone).exit_code == 0
                    for i in gone:
                        del scene[i]
                continue
            changed = {i: (scene[i][0] if i in scene else c, p, z) for i, (c, p, z) in zip(ids, placed)}
            assert Run(kb)("assert", write(f"e{k}.json", changed)).exit_code == 0
            scene.update(changed)
    if scene:
        assert Run(fresh)("assert", write("final.json", scene)).exit_code == 0
        assert Run(kb).json("query", "spatial") == Run(fresh).json("query", "spatial")
        some = sorted(scene)[:3]
        for i in some:
            assert Run(kb).json("query", "spatial", "--subject", i) == Run(fresh).json("query", "spatial", "--subject", i)
        checked = Run(kb).json("kb", "check")
        assert checked["ok"] is True and checked["triples"] == Run(fresh).json("kb", "check")["triples"]
        assert Run(kb).json("query", "placement", some[0]) == Run(fresh).json("query", "placement", some[0])
        assert Run(kb).json("query", "spatial", "--relation", "on")  # the table holds some: the strategy works
