"""The SPARQL index after a write, made from the earlier index and the write's logged delta
(storage/delta/index.py), holds exactly what an index built whole from the same state holds;
and the write's touched set bounds what changed (dataset.touched_quads, store.last_touched).
Random small scenes and sequences of assert / move / re-class / retract / stamped asserts
(episodes) through the real write path."""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from conftest import Run
from pmk_cli.storage import dataset, sparql
from pmk_cli.storage.delta import index as index_delta
from pmk_cli.storage.delta.log import Change
from pmk_cli.storage.sqlite import SQLiteStore

CLASSES = ["Cup", "Can", "Box", "Wineglass"]
SLOTS = [(0.30, -0.40), (0.30, 0.00), (0.55, -0.20), (0.55, 0.20), (0.42, -0.10)]
IDS = ["u0", "u1", "u2", "u3"]
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }"


def _object(oid: str, cls: str, slot: int, level: int) -> dict:
    x, y = SLOTS[slot]
    return {"id": oid, "class": cls, "pose": {"position": [x, y, round(0.05 + 0.1 * level, 3)]}, "size": [0.08, 0.08, 0.1]}


objects = st.builds(_object, st.sampled_from(IDS), st.sampled_from(CLASSES), st.integers(0, len(SLOTS) - 1), st.integers(0, 2))
steps = st.one_of(
    st.tuples(st.just("assert"), st.lists(objects, min_size=1, max_size=3, unique_by=lambda o: o["id"]), st.booleans()),
    st.tuples(st.just("retract"), st.sampled_from(IDS), st.just(False)),
)


def _quads(folder: Path) -> set:
    import pyoxigraph as ox

    return set(ox.Store.read_only(str(folder)))


def _whole(kb: Path) -> set:
    """The quads of an index built whole from the KB's state."""
    store = SQLiteStore.open_read(kb)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            token = sparql._build(store, Path(tmp))
            return _quads(Path(tmp) / token)
    finally:
        store.close()


def _dataset(kb: Path) -> set:
    store = SQLiteStore.open_read(kb)
    try:
        return dataset.dataset_quads(store)
    finally:
        store.close()


WRITES: list = []  # each write's Touched, beside its last_touched


@pytest.fixture
def touched(monkeypatch) -> list:
    """Each write's store.last_touched, as the write path's store had it when it closed."""
    seen: list = []
    close = SQLiteStore.close

    def closing(self) -> None:
        if self.writable:
            seen.append(self.last_touched)
            WRITES.append(self.last_write)
        close(self)
    monkeypatch.setattr(SQLiteStore, "close", closing)
    return seen


@pytest.fixture
def followed(monkeypatch) -> list:
    """What index_delta.follow returned for each query that made an index (None: built whole)."""
    made: list = []
    follow = index_delta.follow

    def spy(store, root):
        made.append(follow(store, root))
        return made[-1]
    monkeypatch.setattr(index_delta, "follow", spy)
    return made


@settings(max_examples=3, deadline=None, database=None, phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.lists(objects, min_size=2, max_size=4, unique_by=lambda o: o["id"]), st.lists(steps, min_size=2, max_size=3))
def test_the_index_after_a_delta_is_the_index_built_whole(template_kb, touched, followed, first, then):
    with tempfile.TemporaryDirectory() as tmp:
        kb = Path(tmp) / "pmk.kb"
        shutil.copy(template_kb, kb)
        run = Run(kb)
        assert run("assert", _scene(Path(tmp), first, None)).exit_code == 0
        assert run.json("query", "sparql", COUNT)  # the first index: built whole
        for k, (kind, payload, stamped) in enumerate(then):
            earlier = Path(tmp) / "before.kb"
            shutil.copy(kb, earlier)
            touched.clear()
            if kind == "retract":
                result = run("retract", payload)
                assert result.exit_code in (0, 2), result.output  # 2: not asserted
                if result.exit_code == 2:
                    continue
            else:
                assert run("assert", _scene(Path(tmp), payload, 10.0 + k if stamped else None)).exit_code == 0
            # the write's touched set bounds what changed: touched_quads' promise
            assert len(touched) == 1 and touched[0] is not None, touched
            subjects, terms = touched[0]
            a, b = _dataset(earlier), _dataset(kb)
            ta, tb = _touched(earlier, subjects, terms), _touched(kb, subjects, terms)
            assert a - b == ta - tb and b - a == tb - ta, (k, kind)
            assert _difference(earlier, kb, subjects, terms) == (ta - tb, tb - ta), (k, kind)
            # and the write's logged change says the same (a server write's difference)
            assert _logged(earlier, kb, WRITES[-1]) in (None, (a - b, b - a)), (k, kind)
            followed.clear()
            got = run.json("query", "sparql", COUNT)
            assert followed and followed[0] is not None, (k, kind)  # made from the earlier index by the delta
            token = SQLiteStore.open_read(kb).generation()
            assert _quads(kb.parent / f"{kb.name}.sparql" / str(token)) == _whole(kb), (k, kind, payload)
            assert int(got[0]["n"]) == len(dataset.union_triples(SQLiteStore.open_read(kb)))


def _touched(kb: Path, subjects, terms) -> set:
    store = SQLiteStore.open_read(kb)
    try:
        return dataset.touched_quads(store, subjects, terms)
    finally:
        store.close()


def _logged(earlier: Path, kb: Path, touched) -> tuple | None:
    change = Change.of(touched) if touched is not None else None
    before, after = SQLiteStore.open_read(earlier), SQLiteStore.open_read(kb)
    try:
        return index_delta.difference(before, after, change) if change is not None else None
    finally:
        before.close()
        after.close()


def _difference(earlier: Path, kb: Path, subjects, terms) -> tuple:
    before, after = SQLiteStore.open_read(earlier), SQLiteStore.open_read(kb)
    try:
        return dataset.touched_difference(before, after, subjects, terms)
    finally:
        before.close()
        after.close()


def _scene(folder: Path, objs: list[dict], stamp: float | None) -> str:
    path = folder / f"scene{len(list(folder.glob('scene*')))}.json"
    path.write_text(json.dumps({"pmk": 1, "objects": objs, **({"stamp": stamp} if stamp is not None else {})}))
    return str(path)


def test_a_write_outside_the_log_is_rebuilt_whole(run, kb, scene_file, followed):
    """A write that left no log row (an older pmk's) breaks the chain: the index is built whole."""
    import sqlite3

    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    run.json("query", "sparql", COUNT)
    assert run("retract", "can01").exit_code == 0
    conn = sqlite3.connect(kb)
    with conn:
        conn.execute("DELETE FROM changes")
    conn.close()
    followed.clear()
    run.json("query", "sparql", COUNT)
    assert followed == [None]
    token = SQLiteStore.open_read(kb).generation()
    assert _quads(kb.parent / f"{kb.name}.sparql" / str(token)) == _whole(kb)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 400), st.data())
def test_a_delta_removes_the_same_triples_by_slices_or_by_one_mask(n: int, data) -> None:
    # packed._without cuts a part by slices between few removed triples and by a numpy mask
    # past 64 of them (a delta grown over many writes); both are the plain definition
    from array import array

    from pmk_cli.storage.packed import _without

    flat = array("I", range(3 * n))
    start = data.draw(st.integers(0, n))
    stop = data.draw(st.integers(start, n))
    offset = data.draw(st.integers(0, 5))
    gone = sorted(data.draw(st.sets(st.integers(0, n + 10), max_size=n)))
    removed = array("I", [g for g in gone])
    want = [x for k in range(start, stop) if k + offset not in set(gone) for x in flat[3 * k:3 * k + 3]]
    assert list(_without(flat, removed, offset, stop, start)) == want
