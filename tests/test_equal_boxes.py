"""The box of an equality class (docs/reasoning.md): a scene object made the same as an ontology
individual lends it its box, by whatever rule the equality comes (an inverse-functional tag,
a key, a maximum of one pmk:on), and a retract or re-assert that undoes the equality takes
the box back. After any sequence of writes, the knowledge base holds what a fresh one given
only the remaining objects holds (issue 29: box01 kept the facts computed at a retracted cup's
place, and `pmk kb check` saw nothing)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from conftest import PREFIXES, Run, kbs_with_ontologies, without_provenance
from pmk_cli.situation.stored import differences
from pmk_cli.storage import backends, dataset
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G

ONTOLOGIES = {
    # the finding's: ioc:box01 has tag 4, and a tag names one object
    "tag": PREFIXES + "pmk:tagId a owl:InverseFunctionalProperty .\n",
    # equality from the spatial facts (a wineglass stands on one thing at most: what it stands on
    # is one individual), from a key, and stated of a scene id: the complete path, the situation
    # closed in
    "support": PREFIXES + f"""@prefix xsd: <http://www.w3.org/2001/XMLSchema#> . @prefix kb: <{t.KB}> .
@prefix ex: <https://example.org/kb#> .
ioc:Wineglass rdfs:subClassOf [ owl:onProperty pmk:on ; owl:maxCardinality "1"^^xsd:nonNegativeInteger ] .
ioc:Box owl:hasKey ( pmk:tagId ) .
kb:b2 owl:sameAs ex:crate . ex:crate a pmk:Artifact .
""",
}
EXAMPLES = int(os.environ.get("PMK_EQUAL_BOX_EXAMPLES", "2"))  # more for a hunt: each is a few writes
PR2 = (0.55, -0.60)  # on the main table, in placement region PR2 (ioc-lab.ttl)
SLOTS = [PR2, (0.30, -0.20), (0.55, -0.20), (0.30, 0.30)]


@pytest.fixture(scope="module")
def base_kbs(tmp_path_factory) -> dict[str, Path]:
    """One KB per ontology with the case study's lab (PMK_LAB, conftest), made once."""
    return kbs_with_ontologies(tmp_path_factory, ONTOLOGIES)


def _object(oid: str, cls: str, slot: int, tag: int | None = None, z: float = 0.05,
            size: tuple[float, float, float] = (0.08, 0.08, 0.1)) -> dict:
    x, y = SLOTS[slot]
    obj = {"id": oid, "class": cls, "pose": {"position": [x, y, z]}, "size": list(size)}
    if tag is not None:
        obj["tag"] = tag
    return obj


def _mat(slot: int) -> dict:
    """A thin mat on the main table: a wineglass on it is on the table too (within eps)."""
    return _object("mat1", "Box", slot, z=0.002, size=(0.3, 0.3, 0.004))


def _glass(slot: int) -> dict:
    return _object("wg1", "Wineglass", slot, z=0.054)


def _assert(run: Run, folder: Path, objects: list[dict]) -> None:
    scene = folder / "scene.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": objects}))
    result = run("assert", str(scene))
    assert result.exit_code == 0, result.output


def _state(kb: Path) -> tuple[set, list[str]]:
    """The KB's whole SPARQL dataset (rows and situation), and how its situation differs
    from what its facts give (kb check's test)."""
    store = backends.open_read(kb)
    try:
        return without_provenance(dataset.dataset_quads(store)), differences(store)
    finally:
        store.close()


def _fresh(base: Path, folder: Path, objects: dict[str, dict]) -> Path:
    kb = folder / "fresh.kb"
    shutil.copy(base, kb)
    if objects:
        _assert(Run(kb), folder, list(objects.values()))
    return kb


def _box(kb: Path, name: str) -> list[float] | None:
    store = backends.open_read(kb)
    try:
        terms, blob = store.boxes() or ([], b"")
        at = [t.local_name(x) for x in terms]
        return np.frombuffer(blob, dtype="<f8").reshape(-1, 6)[at.index(name)].round(4).tolist() if name in at else None
    finally:
        store.close()


def _occupying(kb: Path, region: str) -> set[str]:
    store = backends.open_read(kb)
    try:
        return {t.local_name(o) for o, r in store.meta("occupancy", []) or [] if t.local_name(r) == region}  # type: ignore[union-attr]
    finally:
        store.close()


def _spatial(run: Run) -> set[tuple[str, str, str]]:
    return {(f["subject"], f["relation"], f["object"]) for f in run.json("query", "spatial")}


def test_a_retracted_tagged_cup_takes_its_box_back_from_box01(base_kbs, tmp_path):
    """Issue 29's finding: a cup with box01's tag 4 is box01, seen where the cup is (in PR2);
    retracted, box01 is back at its own pose, with the facts a fresh KB computes there."""
    kb = tmp_path / "pmk.kb"
    shutil.copy(base_kbs["tag"], kb)
    run = Run(kb)
    t3 = _object("t3", "Can", 1)
    _assert(run, tmp_path, [t3])
    own = _box(kb, "box01")
    _assert(run, tmp_path, [_object("cup9", "Cup", 0, tag=4)])
    assert _box(kb, "box01") == _box(kb, "cup9") != own  # the cup's box: what perception saw
    assert {"box01", "cup9"} <= _occupying(kb, "PR2")
    assert _state(kb)[1] == []
    assert run("retract", "cup9").exit_code == 0
    facts = _spatial(run)
    assert {("box01", "right", "t3"), ("box01", "right", "smallTable"), ("box01", "right", "servingTable")} <= facts
    assert _occupying(kb, "PR2") == set()
    assert _box(kb, "box01") == own
    assert _state(kb) == _state(_fresh(base_kbs["tag"], tmp_path, {"t3": t3}))
    assert run.json("kb", "check")["problems"] == []


def test_a_mat_the_same_as_the_table_lends_it_its_box(base_kbs, tmp_path):
    """The other way equality arises: a wineglass on a mat and (within eps) on the main table,
    with at most one support, makes the mat the table; the table then has the mat's box, as a
    fresh KB computes it, and gets its own back when the wineglass goes."""
    kb = tmp_path / "pmk.kb"
    shutil.copy(base_kbs["support"], kb)
    run = Run(kb)
    _assert(run, tmp_path, [_mat(1)])
    own = _box(kb, "mainTable")
    _assert(run, tmp_path, [_glass(1)])
    assert _box(kb, "mainTable") == _box(kb, "mat1") != own
    assert _state(kb) == _state(_fresh(base_kbs["support"], tmp_path, {"mat1": _mat(1), "wg1": _glass(1)}))
    assert run("retract", "wg1").exit_code == 0
    assert _box(kb, "mainTable") == own
    assert _state(kb) == _state(_fresh(base_kbs["support"], tmp_path, {"mat1": _mat(1)}))


def test_kb_check_notices_a_situation_its_facts_do_not_give(base_kbs, tmp_path):
    """A pose changed under the situation (as a missed incremental update leaves it): `pmk kb
    check` names the box and the facts that differ, and fails."""
    kb = tmp_path / "pmk.kb"
    shutil.copy(base_kbs["tag"], kb)
    run = Run(kb)
    _assert(run, tmp_path, [_object("t3", "Can", 1)])
    assert run.json("kb", "check")["problems"] == []
    store = backends.open_write(kb)
    try:
        with store.transaction():
            rows = [(g, s, p, o) for g, s, p, o in store.rows_for_subjects([t.kb("t3.pose")]) if g == G.ASSERTED]
            kept = [(g, s, p, o) for g, s, p, o in store.rows_for_subjects([t.kb("t3")]) if g == G.ASSERTED]
            store.delete_src(G.ASSERTED, ["t3"])
            moved = [(g, s, p, t.double(0.55) if p == t.pmk("x") else o) for g, s, p, o in rows]
            store.insert((int(g), s, p, o, "t3") for g, s, p, o in kept + moved)
    finally:
        store.close()
    result = run("kb", "check")
    assert result.exit_code == 1, result.output
    problems = " ".join(run.json("kb", "check")["problems"])
    assert "boxes of t3" in problems and "box01 right t3" in problems, problems


# ---- random sequences ------------------------------------------------------------------------

# the objects a step may write: a cup and a box with box01's tag or none, a can, the mat and
# the wineglass (each at one of the slots)
objects = st.one_of(
    st.builds(lambda slot, tag: _object("cup9", "Cup", slot, tag=tag), st.integers(0, 3), st.sampled_from([4, None])),
    st.builds(lambda slot, tag: _object("b2", "Box", slot, tag=tag, z=0.2), st.integers(0, 3), st.sampled_from([4, None])),
    st.builds(lambda slot: _object("t3", "Can", slot), st.integers(0, 3)),
    st.builds(_mat, st.integers(1, 2)),
    st.builds(_glass, st.integers(1, 2)),
)
steps = st.one_of(
    st.tuples(st.just("assert"), st.lists(objects, min_size=1, max_size=3, unique_by=lambda o: o["id"])),
    st.tuples(st.just("retract"), st.sampled_from(["cup9", "b2", "t3", "mat1", "wg1"])),
)


@pytest.mark.parametrize("name", sorted(ONTOLOGIES))
def test_any_sequence_leaves_what_a_fresh_kb_computes(name, base_kbs):
    @settings(max_examples=EXAMPLES, deadline=None, database=None, phases=[Phase.explicit, Phase.generate],  # no shrinking: slow
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(st.lists(steps, min_size=2, max_size=4))
    # the finding's shape with both ways to equality: a box with box01's tag (inverse-functional
    # or a key) in PR2, a wineglass on a mat on the table, then the box retracted
    @example([("assert", [_object("t3", "Can", 1), _object("b2", "Box", 0, tag=4)]), ("assert", [_mat(2), _glass(2)]),
              ("retract", "b2")])
    def check(sequence):
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            kb = folder / "pmk.kb"
            shutil.copy(base_kbs[name], kb)
            run = Run(kb)
            # one object stays throughout: a KB nothing is asserted in has no situation computed yet
            anchor = {**_object("anchor", "Can", 0), "pose": {"position": [0.70, 0.70, 0.05]}}
            _assert(run, folder, [anchor])
            remaining: dict[str, dict] = {"anchor": anchor}
            for kind, payload in sequence:
                if kind == "retract":
                    assert run("retract", payload).exit_code in (0, 2)  # 2: not asserted
                    remaining.pop(payload, None)
                else:
                    _assert(run, folder, payload)
                    remaining.update({o["id"]: o for o in payload})
            got, stale = _state(kb)
            assert stale == [], sequence
            assert got == _state(_fresh(base_kbs[name], folder, remaining))[0], sequence
    check()
