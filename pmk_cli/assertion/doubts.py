"""Likely mistakes the scene format accepts, found where the knowledge base makes them plain:
a scene in millimetres (positions hundreds of metres from every piece of furniture, sizes
larger than any of it), two solid boxes in one place. Each names the object and the field;
`pmk assert` prints them as warnings, and `--refuse-doubtful` refuses the write for them
(docs/scene-format.md, "Likely mistakes"). Angles in degrees are the parser's to see
(perception.scene: rpy past 2 pi), since the quaternion no longer shows them.

Read after the write's situation is computed, from its stored boxes (the AABBs every relation
was decided on), so the figures agree with `pmk query spatial` and `pmk why`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from pmk_cli.errors import Problem
from pmk_cli.situation.query import stored_boxes
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend

FURNITURE, CONTAINER = t.pmk("Furniture"), t.pmk("Container")
NEAR = 2.0  # m: an object farther than this (or than the furniture's own extent) from all of it is doubtful
SHARED = 0.5  # of the smaller box's volume: two solid boxes sharing more of it are doubtful


def doubts(store: Backend, objects: Mapping[str, tuple[str, str]]) -> list[Problem]:
    """The likely mistakes of ``objects`` (IRI -> (file, id): what this write asserted)."""
    boxes = stored_boxes(store)
    mine = [x for x in objects if x in boxes]
    if not mine:
        return []
    furniture = {s for _g, s in store.subjects(t.TYPE, FURNITURE) if s in boxes}
    out: list[Problem] = []
    if furniture:
        out += _far_or_large(boxes, furniture, mine, objects)
    containers = {s for _g, s in store.subjects(t.TYPE, CONTAINER)}
    out += _interpenetrating(boxes, mine, containers, objects)
    return out


def _far_or_large(boxes, furniture: set[str], mine: list[str], objects) -> list[Problem]:
    lo = [min(boxes[f][0][k] for f in furniture) for k in range(3)]
    hi = [max(boxes[f][1][k] for f in furniture) for k in range(3)]
    near = max(NEAR, math.dist(lo, hi))
    largest = max(furniture, key=lambda f: max(_extent(boxes[f])))
    widest = max(_extent(boxes[largest]))
    out = []
    for x in mine:
        if x in furniture:
            continue
        file, ident = objects[x]
        where = f"object '{ident}'"
        gap, closest = min((_gap(boxes[x], boxes[f]), f) for f in furniture)
        if gap > near:
            out.append(Problem(file, where, "pose.position", f"{_m(gap)} m from the nearest furniture ({t.local_name(closest)}), "
                               f"and all of it lies within {_m(math.dist(lo, hi))} m: positions are in metres (is the scene in millimetres?)"))
        size = max(_extent(boxes[x]))
        if size > widest:
            out.append(Problem(file, where, "size", f"{_m(size)} m across, larger than any furniture (the largest, {t.local_name(largest)}, "
                               f"is {_m(widest)} m): sizes are in metres (is the scene in millimetres?)"))
    return out


def _interpenetrating(boxes, mine: list[str], containers: set[str], objects) -> list[Problem]:
    """Pairs of solid boxes (neither a Container) that share more than SHARED of the smaller's
    volume; identical boxes are one individual's (an equality's borrowed box) and are left be."""
    import numpy as np

    from pmk_cli.situation.relations import _sweep

    terms = list(boxes)
    lo = np.array([boxes[x][0] for x in terms], dtype=float).reshape(-1, 3)
    hi = np.array([boxes[x][1] for x in terms], dtype=float).reshape(-1, 3)
    at = {x: k for k, x in enumerate(terms)}
    asked = np.zeros(len(terms), dtype=bool)
    asked[[at[x] for x in mine]] = True
    solid = np.array([x not in containers for x in terms], dtype=bool)
    out, told = [], set()
    for i, j in _sweep(lo, hi, 0, 0.0):
        keep = (asked[i] | asked[j]) & solid[i] & solid[j]
        i, j = i[keep], j[keep]
        common = np.prod(np.clip(np.minimum(hi[i], hi[j]) - np.maximum(lo[i], lo[j]), 0, None), axis=1)
        smaller = np.minimum(np.prod(hi[i] - lo[i], axis=1), np.prod(hi[j] - lo[j], axis=1))
        same = np.all(lo[i] == lo[j], axis=1) & np.all(hi[i] == hi[j], axis=1)
        hit = (common > SHARED * smaller) & (smaller > 0) & ~same
        for a, b, share in zip(i[hit].tolist(), j[hit].tolist(), (common[hit] / smaller[hit]).tolist()):
            x, y = (terms[a], terms[b]) if terms[a] in objects else (terms[b], terms[a])
            if (x, y) in told or (y, x) in told:
                continue
            told.add((x, y))
            file, ident = objects[x]
            out.append(Problem(file, f"object '{ident}'", "pose.position",
                               f"its box and {t.local_name(y)}'s share {share:.0%} of the smaller's volume: solid boxes cannot "
                               f"(if {t.local_name(y)} holds things, give its class the parent Container)"))
    return out


def _extent(box) -> list[float]:
    return [box[1][k] - box[0][k] for k in range(3)]


def _gap(a, b) -> float:
    return math.sqrt(sum(max(0.0, a[0][k] - b[1][k], b[0][k] - a[1][k]) ** 2 for k in range(3)))


def _m(v: float) -> str:
    return f"{v:,.3g}" if v < 1000 else f"{v:,.0f}"
