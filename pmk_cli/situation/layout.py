"""What the situation is computed from: the boxes of every physical object (a WSubject with a
pose and a size: furniture of the ontology and perceived objects alike), the placement
regions' rectangles, and the poses of named frames. Bulk reads: one per property, not per
object.
"""

from __future__ import annotations

from collections import defaultdict

from pmk_cli.situation.relations import Box, Rect
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, winners
from pmk_cli.storage.reader import (
    HAS_POSE,
    HAS_SIZE,
    POSE_KEYS,
    SIZE_KEYS,
    WSUBJECT,
    Reader,
)

PLACEMENT_REGION = t.pmk("PlacementRegion")
SAME = f"<{t.OWL}sameAs>"
ON_SURFACE = t.pmk("onSurface")
RECT_KEYS = ("minX", "maxX", "minY", "maxY")


def _numbers(store: Backend, nodes: set[str], keys: tuple[str, ...], rows: list | None = None) -> dict[str, dict[str, float]]:
    """node -> key -> number, for the pmk:<key> properties of ``nodes``: from ``rows`` (g, s, p,
    o) when given, else one query per property set over the whole graph."""
    props = {t.pmk(k): k for k in keys}
    if rows is None:
        rows = store.predicate_rows(list(props))
    out: dict[str, dict[str, float]] = defaultdict(dict)
    for (s, p), o in winners((g, (s, p), o) for g, s, p, o in rows if s in nodes and p in props).items():
        out[s][props[p]] = t.number(o)
    return out


def boxes(store: Backend, iris: dict[str, str] | None = None, subjects: set[str] | None = None) -> list[Box]:
    """Every physical object with a pose and a size (or those of ``subjects``), sorted by id;
    ``iris`` collects each box id's IRI term. With ``subjects`` (a re-assert's few moved
    objects) only their rows are read, not every pose of the knowledge base."""
    if subjects is None:
        def prop_rows(p: str) -> dict[str, str]:
            return winners((g, s, o) for g, s, _p, o in store.predicate_rows([p]))

        poses, sizes = prop_rows(HAS_POSE), prop_rows(HAS_SIZE)
        physical = {s for _, s in store.subjects(t.TYPE, WSUBJECT)}
        node_rows = None
    else:
        own = store.rows_for_subjects(sorted(subjects))
        poses = winners((g, s, o) for g, s, p, o in own if p == HAS_POSE)
        sizes = winners((g, s, o) for g, s, p, o in own if p == HAS_SIZE)
        direct: dict[str, set[str]] = defaultdict(set)
        for _g, s, p, o in own:
            if p == t.TYPE:
                direct[s].add(o)
        physical = {s for s, cs in direct.items() if WSUBJECT in cs or WSUBJECT in store.supers(cs)}
        node_rows = store.rows_for_subjects(sorted(set(poses.values()) | set(sizes.values())))
    candidates = sorted(s for s in poses if s in sizes and s in physical and (subjects is None or s in subjects))
    pose_nums = _numbers(store, {poses[s] for s in candidates}, POSE_KEYS, node_rows)
    size_nums = _numbers(store, {sizes[s] for s in candidates}, SIZE_KEYS, node_rows)
    out = []
    for s in candidates:
        p, z = pose_nums.get(poses[s], {}), size_nums.get(sizes[s], {})
        if not all(k in p for k in ("x", "y", "z")) or not all(k in z for k in SIZE_KEYS):
            continue
        q = (p.get("qx", 0.0), p.get("qy", 0.0), p.get("qz", 0.0), p.get("qw", 1.0))
        if iris is not None:
            iris[t.local_name(s)] = s
        out.append(Box(t.local_name(s), (p["x"], p["y"], p["z"]), (z["dx"], z["dy"], z["dz"]), q))
    return out


def equal_individuals(store: Backend) -> set[str]:
    """Every node that is the same as another, stated or entailed: the nodes whose box may be
    an equal's (docs/reasoning.md, "The box of an equality class"). Few, and one indexed read."""
    return {s for _g, s in store.subjects_with(SAME)}


def rects(store: Backend, iris: dict[str, str] | None = None) -> list[Rect]:
    regions = sorted(s for _, s in store.subjects(t.TYPE, PLACEMENT_REGION))
    nums = _numbers(store, set(regions), RECT_KEYS)
    surfaces = winners((g, s, o) for g, s, _p, o in store.predicate_rows([ON_SURFACE]))
    out = []
    for r in regions:
        n = nums.get(r, {})
        if r in surfaces and all(k in n for k in RECT_KEYS):
            if iris is not None:
                iris[t.local_name(r)] = r
            out.append(Rect(t.local_name(r), t.local_name(surfaces[r]), n["minX"], n["maxX"], n["minY"], n["maxY"]))
    return out


def frame_pose(view: Reader, name: str):
    """The world pose of a frame named by its id or ROS frame_id; None for world, False if unknown."""
    if name == "world":
        return None
    rows = view.store.subjects(t.pmk("frameId"), t.string(name))
    term = rows[0][1] if rows else None
    if term is None:
        matches = view.store.lookup(name)
        term = matches[0] if len(matches) == 1 else None
    pose = view.pose(term) if term else None
    return pose if pose else False
