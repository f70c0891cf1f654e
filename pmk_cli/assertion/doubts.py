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

from collections.abc import Mapping

from pmk_cli.errors import Problem
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend

FURNITURE, CONTAINER = t.pmk("Furniture"), t.pmk("Container")
# m: an object farther than this, or than WIDER times the furniture's own extent, from all of it
# is doubtful. A unit mistake is a factor of 1,000 (a 0.45 m position written 450): hundreds of
# metres; a floor of objects some metres beyond a lab's tables is no mistake.
FAR, WIDER = 50.0, 10.0
SHARED = 0.5  # of the smaller box's volume: two solid boxes sharing more of it are doubtful


def doubts(store: Backend, objects: Mapping[str, tuple[str, str]]) -> list[Problem]:
    """The likely mistakes of ``objects`` (IRI -> (file, id): what this write changed)."""
    import numpy as np

    kept = store.boxes()
    if not kept or not objects:
        return []
    terms, blob = kept
    flat = np.frombuffer(blob, dtype="<f8").reshape(-1, 6)
    lo, hi = flat[:, :3], flat[:, 3:]
    at = {x: k for k, x in enumerate(terms)}
    rows = np.array([at[x] for x in objects if x in at], dtype=np.int64)
    if not len(rows):
        return []
    furniture = np.zeros(len(terms), dtype=bool)
    furniture[[at[s] for _g, s in store.subjects(t.TYPE, FURNITURE) if s in at]] = True
    solid = np.ones(len(terms), dtype=bool)
    solid[[at[s] for _g, s in store.subjects(t.TYPE, CONTAINER) if s in at]] = False
    out = _far_or_large(terms, lo, hi, furniture, rows, objects) if furniture.any() else []
    return out + _interpenetrating(terms, lo, hi, solid, rows, objects)


_BLOCK = 256  # rows per block against every piece of furniture: bounded memory
FEW = 64  # rows tested against every box; more are swept


def _far_or_large(terms, lo, hi, furniture, rows, objects) -> list[Problem]:
    import numpy as np

    f_lo, f_hi = lo[furniture], hi[furniture]
    f_names = [terms[k] for k in np.nonzero(furniture)[0].tolist()]
    span = float(np.linalg.norm(f_hi.max(0) - f_lo.min(0)))
    near = max(FAR, WIDER * span)
    extents = f_hi - f_lo
    largest = int(np.argmax(extents.max(1)))
    widest = float(extents[largest].max())
    rows = rows[~furniture[rows]]
    # Only an object farther than near - span from the furniture's bounding box can be farther
    # than near from all of it (any two points of that box lie within span): in a scene as it
    # should be, none, and the furniture is not searched. (near >= 10 span: the bound is positive.)
    u_lo, u_hi = f_lo.min(0), f_hi.max(0)
    outside = np.sqrt((np.maximum(0.0, np.maximum(lo[rows] - u_hi, u_lo - hi[rows])) ** 2).sum(axis=1))
    size_all = (hi[rows] - lo[rows]).max(axis=1)
    rows = rows[(outside > near - span) | (size_all > widest)]
    out = []
    for start in range(0, len(rows), _BLOCK):
        r = rows[start:start + _BLOCK]
        apart = np.maximum(0.0, np.maximum(lo[r, None, :] - f_hi[None], f_lo[None] - hi[r, None, :]))
        gaps = np.sqrt((apart ** 2).sum(axis=2))  # (rows, furniture)
        closest = gaps.argmin(axis=1)
        gap = gaps[np.arange(len(r)), closest]
        size = (hi[r] - lo[r]).max(axis=1)
        for k in np.nonzero((gap > near) | (size > widest))[0].tolist():
            file, ident = objects[terms[int(r[k])]]
            where = f"object '{ident}'"
            if gap[k] > near:
                out.append(Problem(file, where, "pose.position", f"{_m(gap[k])} m from the nearest furniture "
                                   f"({t.local_name(f_names[int(closest[k])])}), in a lab whose furniture spans {_m(span)} m: "
                                   "positions are in metres (is the scene in millimetres?)"))
            if size[k] > widest:
                out.append(Problem(file, where, "size", f"{_m(size[k])} m across, larger than any furniture (the largest, "
                                   f"{t.local_name(f_names[largest])}, is {_m(widest)} m): sizes are in metres (is the scene in millimetres?)"))
    return out


def _interpenetrating(terms, lo, hi, solid, rows, objects) -> list[Problem]:
    """Pairs of solid boxes (neither a Container) that share more than SHARED of the smaller's
    volume; identical boxes are one individual's (an equality's borrowed box) and are left be.
    A few rows are tested against every box; many (a whole scene) by the sweep on x that the
    relations use (relations._sweep), which finds only the pairs whose x ranges meet."""
    import numpy as np

    from pmk_cli.situation.relations import _sweep

    asked = np.zeros(len(terms), dtype=bool)
    asked[rows] = True
    if len(rows) <= FEW:  # a few moved among many: each against every box
        every = np.arange(len(terms))
        chunks = ((np.repeat(r, len(terms)), np.tile(every, len(r))) for r in (rows[a:a + 16] for a in range(0, len(rows), 16)))
    else:
        chunks = _sweep(lo, hi, 0, 0.0)
    L, H = np.ascontiguousarray(lo.T), np.ascontiguousarray(hi.T)  # an axis of every box: one row
    out, told = [], set()
    for i, j in chunks:
        keep = (asked[i] | asked[j]) & solid[i] & solid[j] & (i != j)
        common = np.ones(int(keep.sum()))
        i, j = i[keep], j[keep]
        for k in (1, 2, 0):  # y first: the sweep's pairs meet on x already
            side = np.minimum(H[k][i], H[k][j]) - np.maximum(L[k][i], L[k][j])
            meet = side > 0
            i, j, common = i[meet], j[meet], common[meet] * side[meet]
        smaller = np.minimum(np.prod(hi[i] - lo[i], axis=1), np.prod(hi[j] - lo[j], axis=1))
        same = np.all(lo[i] == lo[j], axis=1) & np.all(hi[i] == hi[j], axis=1)
        hit = (common > SHARED * smaller) & (smaller > 0) & ~same
        for a, b, share in zip(i[hit].tolist(), j[hit].tolist(), (common[hit] / smaller[hit]).tolist()):
            x, y = (terms[a], terms[b]) if terms[a] in objects else (terms[b], terms[a])
            if frozenset((x, y)) in told:
                continue
            told.add(frozenset((x, y)))
            file, ident = objects[x]
            out.append(Problem(file, f"object '{ident}'", "pose.position",
                               f"its box and {t.local_name(y)}'s share {share:.0%} of the smaller's volume: solid boxes cannot "
                               f"(if {t.local_name(y)} holds things, give its class the parent Container)"))
    return out


def _m(v: float) -> str:
    return f"{v:,.3g}" if v < 1000 else f"{v:,.0f}"
