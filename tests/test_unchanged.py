"""A re-assert writes only what changed (assertion/scenes.py, _changed_only): an unchanged scene
leaves the knowledge base as it was, and a scene of some moved, re-classed, re-weighed, resized
objects among unchanged ones gives exactly the knowledge base a fresh one asserting only the
final scene has (the closure is order-free: what the writes skipped was already right)."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import Run
from pmk_cli.storage import backends, dataset

CLASSES = ["Cup", "Can", "Box", "Wineglass"]
SLOTS = [(0.30, -0.40), (0.30, 0.00), (0.55, -0.20), (0.55, 0.20), (0.42, 0.35), (0.62, -0.45)]


def _assert(run: Run, folder: Path, objects: list[dict], name: str = "scene.json"):
    scene = folder / name
    scene.write_text(json.dumps({"pmk": 1, "objects": objects}))
    result = run.json("assert", str(scene))
    return result


def _dataset(kb: Path) -> set:
    store = backends.open_read(kb)
    try:
        return dataset.dataset_quads(store)
    finally:
        store.close()


def _tables(kb: Path) -> dict[str, list]:
    """Every table of the file but the write's own token and its log entry."""
    conn = sqlite3.connect(kb)
    try:
        return {q: sorted(conn.execute(q).fetchall()) for q in (
            "SELECT g, s, p, o, src FROM quads", "SELECT g, chunk, first, terms, triples FROM situation",
            "SELECT key, value FROM meta WHERE key != 'generation'", "SELECT name, iri, src FROM names",
            "SELECT s, p, o, start, \"end\" FROM episodes")}
    finally:
        conn.close()


def _object(k: int, cls: str, slot: int, mass: float | None = None, size: list[float] | None = None) -> dict:
    x, y = SLOTS[slot]
    out: dict = {"id": f"u{k}", "class": cls, "pose": {"position": [x, y, 0.1]}}
    if mass is not None:
        out["mass"] = mass
    if size is not None:
        out["size"] = size
    return out


def test_an_unchanged_scene_leaves_the_kb_as_it_was_and_still_names_its_objects(run, kb, tmp_path):
    objects = [_object(k, CLASSES[k % 4], k) for k in range(4)]
    first = _assert(run, tmp_path, objects)
    before = _tables(kb)
    again = _assert(run, tmp_path, objects)
    assert _tables(kb) == before
    assert again["asserted"] == first["asserted"] == ["u0", "u1", "u2", "u3"]
    assert again["facts"] == first["facts"] > 0


def test_an_unchanged_scene_with_a_new_stamp_still_advances_the_episodes(run, kb, tmp_path):
    """A stamp is part of what is asserted (pmk:stamp): the objects are rewritten, and the
    episodes move on to the new time."""
    objects = [_object(k, "Cup", k) for k in range(2)]
    for stamp in (1.0, 2.0):
        (tmp_path / "s.json").write_text(json.dumps({"pmk": 1, "stamp": stamp, "objects": objects}))
        assert run("assert", str(tmp_path / "s.json")).exit_code == 0
    episodes = run.json("query", "temporal")
    assert episodes and all(e["start"] == 1.0 for e in episodes)


change = st.sampled_from(["same", "move", "class", "mass", "size"])


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(classes=st.lists(st.sampled_from(CLASSES), min_size=3, max_size=5), changes=st.lists(change, min_size=5, max_size=5),
       extra=st.booleans())
def test_a_partly_changed_scene_gives_what_a_fresh_kb_of_it_has(template_kb, tmp_path_factory, classes, changes, extra):
    folder = tmp_path_factory.mktemp("partly")
    kb, fresh = folder / "kb.kb", folder / "fresh.kb"
    shutil.copy(template_kb, kb)
    shutil.copy(template_kb, fresh)
    first = [_object(k, cls, k) for k, cls in enumerate(classes)]
    final = []
    for k, (obj, how) in enumerate(zip(first, changes)):
        obj = json.loads(json.dumps(obj))
        if how == "move":
            obj["pose"]["position"] = [*SLOTS[(k + 2) % len(SLOTS)], 0.1]
        elif how == "class":
            obj["class"] = CLASSES[(CLASSES.index(obj["class"]) + 1) % len(CLASSES)]
        elif how == "mass":
            obj["mass"] = 0.25
        elif how == "size":
            obj["size"] = [0.05, 0.05, 0.12]
        final.append(obj)
    if extra:  # and one object the first scene did not have
        final.append(_object(len(first), "Box", len(SLOTS) - 1))
    _assert(Run(kb), folder, first, "first.json")
    rewritten = _assert(Run(kb), folder, final, "final.json")
    direct = _assert(Run(fresh), folder, final, "final.json")
    assert rewritten["asserted"] == direct["asserted"]
    assert rewritten["facts"] == direct["facts"]
    assert _dataset(kb) == _dataset(fresh)
