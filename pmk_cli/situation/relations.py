"""Spatial relations over bounding boxes, exactly as relations.md defines them.

Boxes are oriented (centre, size along the object's axes, quaternion); every relation is
decided on the axis-aligned bounding box of each oriented box in the reference frame. The
pairwise tests are vectorised with numpy, one block of subjects against all objects at a time
so that memory stays O(block x N).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from pmk_cli.situation.geometry import Quat, Vec3

RELATIONS = ("above", "behind", "below", "contains", "in_front_of", "inside", "left", "on", "right")
DEFAULT_EPS = 0.01
FLOOR = 1e-6  # m: the least floor between a container's bottom and its content's (below it, float noise)
_BLOCK = 64  # subjects per block: 64 x N x 3 doubles stay in cache (measured: 256 is 15% slower)


@dataclass(frozen=True)
class Box:
    id: str
    center: Vec3
    size: Vec3
    orientation: Quat


@dataclass(frozen=True)
class Fact:
    subject: str
    relation: str
    object: str


def aabbs(boxes: Sequence[Box], frame: tuple[Vec3, Quat] | None = None):
    """(lo, hi) arrays of shape (N, 3): each box's AABB, in ``frame`` (a world pose) if given."""
    import numpy as np

    c = np.array([b.center for b in boxes], dtype=float).reshape(-1, 3)
    s = np.array([b.size for b in boxes], dtype=float).reshape(-1, 3)
    q = np.array([b.orientation for b in boxes], dtype=float).reshape(-1, 4)
    if frame is not None:
        (fp, fq) = frame
        inv = np.array([-fq[0], -fq[1], -fq[2], fq[3]])
        c = (_matrices(np.tile(inv, (len(c), 1))) @ (c - np.asarray(fp))[..., None])[..., 0]
        q = _quat_mul(np.tile(inv, (len(q), 1)), q)
    half = (np.abs(_matrices(q)) @ (s / 2)[..., None])[..., 0]
    return c - half, c + half


def _matrices(q):
    import numpy as np

    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def _quat_mul(a, b):
    import numpy as np

    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], -1)


Pairs = dict[str, tuple["np.ndarray", "np.ndarray"]]


def relation_pairs(boxes: Sequence[Box], eps: float = DEFAULT_EPS, frame: tuple[Vec3, Quat] | None = None,
                   max_distance: float | None = None, dense: bool | None = None) -> Pairs:
    """relation -> (i, j) index arrays into ``boxes``: relation(boxes[i], boxes[j]) holds.
    Index arrays rather than objects because a big scene has hundreds of thousands of facts.

    Every relation needs the two boxes' ranges to meet (within eps) on two axes: x and y (on,
    inside, above), x and z (left, right), y and z (behind, in front of). So the pairs are
    found by sort-and-sweep on x (and on y for behind), O(N log N + pairs), and only those
    are tested. Small scenes are tested densely, block by block (``dense`` forces either)."""
    if len(boxes) < 2:
        return pairs_of(None, None, eps, max_distance, dense)
    lo, hi = aabbs(boxes, frame)
    return pairs_of(lo, hi, eps, max_distance, dense)


def pairs_of(lo, hi, eps: float = DEFAULT_EPS, max_distance: float | None = None, dense: bool | None = None) -> Pairs:
    """:func:`relation_pairs` over AABB arrays (N x 3)."""
    import numpy as np

    n = 0 if lo is None else len(lo)
    found: dict[str, tuple[list, list]] = {name: ([], []) for name in _COMPUTED}
    if n >= 2:
        L, H = _axis_first(lo, hi)
        if dense if dense is not None else n <= _DENSE_UP_TO:
            blocks = ((L[:, a:a + _BLOCK, None], H[:, a:a + _BLOCK, None], L[:, None, :], H[:, None, :], a, None)
                      for a in range(0, n, _BLOCK))
            for a_lo, a_hi, b_lo, b_hi, start, _ in blocks:
                near = None if max_distance is None else _near(a_lo, a_hi, b_lo, b_hi, max_distance)
                for name, holds in _block(a_lo, a_hi, b_lo, b_hi, eps):
                    i, j = np.nonzero(holds if near is None else holds & near)
                    i += start
                    distinct = i != j  # cheaper than masking the diagonal of every matrix
                    found[name][0].append(i[distinct])
                    found[name][1].append(j[distinct])
        elif max_distance is not None:
            # a distance limit: only boxes in neighbouring grid cells can be that close, so the
            # work is linear in the boxes for a scene of even density, whatever its size
            for a, b in _grid(lo, hi, max_distance):
                near = _near(_at(L, a), _at(H, a), _at(L, b), _at(H, b), max_distance)
                a, b = a[near], b[near]
                a_lo, a_hi, b_lo, b_hi = _at(L, a), _at(H, a), _at(L, b), _at(H, b)
                for (i, j), args in (((a, b), (a_lo, a_hi, b_lo, b_hi)), ((b, a), (b_lo, b_hi, a_lo, a_hi))):
                    for name, holds in _block(*args, eps):
                        found[name][0].append(i[holds])
                        found[name][1].append(j[holds])
        else:
            # x meets: on, inside, above need y to meet too, left z; y meets: behind needs z
            for axis, others, names in ((0, (1, 2), ("on", "inside", "left", "above")), (1, (2,), ("behind",))):
                for a, b in _sweep(lo, hi, axis, eps):
                    meet = np.zeros(len(a), dtype=bool)
                    for k in others:  # one column at a time: cheap, and drops most candidates
                        meet |= (L[k][a] <= H[k][b] + eps) & (L[k][b] <= H[k][a] + eps)
                    a, b = a[meet], b[meet]
                    a_lo, a_hi, b_lo, b_hi = _at(L, a), _at(H, a), _at(L, b), _at(H, b)
                    near = None if max_distance is None else _near(a_lo, a_hi, b_lo, b_hi, max_distance)
                    for (i, j), args in (((a, b), (a_lo, a_hi, b_lo, b_hi)), ((b, a), (b_lo, b_hi, a_lo, a_hi))):
                        for name, holds in _block(*args, eps, names):
                            keep = holds if near is None else holds & near
                            found[name][0].append(i[keep])
                            found[name][1].append(j[keep])
    empty = np.zeros(0, dtype=np.int64)
    pairs = {name: (np.concatenate(i) if i else empty, np.concatenate(j) if j else empty)
             for name, (i, j) in found.items()}
    if n >= 3:  # every inside pair is here: each on pair's subject's containers
        pairs["on"] = _resting(lo, hi, pairs["on"], pairs["inside"], eps)
    for name, converse in _CONVERSES.items():
        pairs[name] = pairs[converse][::-1]
    return pairs


def _resting(lo, hi, on, inside, eps: float):
    """The ``on`` pairs (i, j) less those where i rests in a container over j: some third box c
    that holds i (inside(i, c), not inside(c, i), i's bottom above c's bottom: a floor between
    them) and is on j. A bearing in a tray on the table is in the tray, not on the table, though
    a thin floor puts its bottom within eps of the table's top. ``inside`` must hold every
    inside pair of each on pair's subject. on(c, j) is Table 1's, so the rule reads the boxes
    only, one level deep: a stored fact depends on no other stored fact."""
    import numpy as np

    on_i, on_j = on
    in_i, in_c = inside
    if not len(on_i) or not len(in_i):
        return on
    order = np.argsort(on_i, kind="stable")
    subjects = on_i[order]
    start = np.searchsorted(subjects, in_i, side="left")
    counts = np.searchsorted(subjects, in_i, side="right") - start
    if not counts.sum():
        return on
    # (on pair, container) candidates: every on pair of i, with every container c of i
    k = order[np.repeat(start, counts) + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))]
    c = np.repeat(in_c, counts)
    j = on_j[k]
    k, c, j = k[c != j], c[c != j], j[c != j]
    L, H = _axis_first(lo, hi)
    i = on_i[k]
    held = holds_over(_at(L, i), _at(H, i), _at(L, c), _at(H, c), _at(L, j), _at(H, j), eps)
    keep = np.ones(len(on_i), dtype=bool)
    keep[k[held]] = False
    return on_i[keep], on_j[keep]


def holds_over(a_lo, a_hi, c_lo, c_hi, b_lo, b_hi, eps: float):
    """Whether box c holds box a over box b (:func:`_resting`'s test), elementwise on axis-first
    coordinates (arrays of candidates, of draws, or one box's three numbers): a inside c, c not
    inside a (two boxes in each other's place, an equality's borrowed box or a duplicate, are
    not a container and its content), a's bottom above c's (a floor between them), c on b."""
    import numpy as np

    def test(name, x_lo, x_hi, y_lo, y_hi):  # numpy booleans even for plain numbers: ~ is "not"
        return np.asarray(next(h for _n, h in _block(x_lo, x_hi, y_lo, y_hi, eps, (name,))))

    return (test("inside", a_lo, a_hi, c_lo, c_hi) & ~test("inside", c_lo, c_hi, a_lo, a_hi)
            & (a_lo[2] - c_lo[2] > FLOOR) & test("on", c_lo, c_hi, b_lo, b_hi))


def _inside_of(lo, hi, subjects, eps: float):
    """(i, c) of every inside pair whose subject i is one of ``subjects`` (indexes), against
    every box: what :func:`_resting` needs of subjects whose pairs were not all computed."""
    import numpy as np

    L, H = _axis_first(lo, hi)
    out_i, out_c = [], []
    for start in range(0, len(subjects), _BLOCK):
        r = subjects[start:start + _BLOCK]
        holds = next(h for _name, h in _block(L[:, r, None], H[:, r, None], L[:, None, :], H[:, None, :], eps, ("inside",)))
        a, c = np.nonzero(holds)
        a = r[a]
        out_i.append(a[a != c])
        out_c.append(c[a != c])
    empty = np.zeros(0, dtype=np.int64)
    return (np.concatenate(out_i) if out_i else empty), (np.concatenate(out_c) if out_c else empty)


def contents(lo, hi, containers_lo, containers_hi, among, eps: float):
    """The indexes of ``among`` whose `on` facts one of the boxes ``containers_lo``/
    ``containers_hi`` can decide (:func:`_resting`): inside it, the bottom above its bottom by at
    most 2 eps (both must touch the top of what the container stands on)."""
    import numpy as np

    among = np.asarray(among, dtype=np.int64)
    if not len(among) or not len(containers_lo):
        return np.zeros(0, dtype=np.int64)
    L, H = _axis_first(lo, hi)
    CL, CH = _axis_first(np.asarray(containers_lo), np.asarray(containers_hi))
    hit = np.zeros(len(among), dtype=bool)
    for start in range(0, len(among), _BLOCK):
        r = among[start:start + _BLOCK]
        holds = next(h for _name, h in _block(L[:, r, None], H[:, r, None], CL[:, None, :], CH[:, None, :], eps, ("inside",)))
        rise = L[2][r, None] - CL[2][None, :]
        hit[start:start + len(r)] = (holds & (rise > FLOOR) & (rise <= 2 * eps)).any(axis=1)
    return among[hit]


def pairs_against(lo, hi, rows, eps: float = DEFAULT_EPS, max_distance: float | None = None) -> Pairs:
    """The relations between the boxes ``rows`` (indexes, the ones that moved) and every box,
    both ways, each ordered pair once: O(len(rows) x N), for re-asserting a few objects."""
    import numpy as np

    rows = np.asarray(rows, dtype=np.int64)
    n = len(lo)
    found: dict[str, tuple[list, list]] = {name: ([], []) for name in _COMPUTED}
    moving = np.zeros(n, dtype=bool)
    moving[rows] = True
    L, H = _axis_first(lo, hi)
    for start in range(0, len(rows), _BLOCK):
        r = rows[start:start + _BLOCK]
        # r against everything, and everything that did not move against r
        for sub, args in (((r, None), (L[:, r, None], H[:, r, None], L[:, None, :], H[:, None, :])),
                          ((None, r), (L[:, :, None], H[:, :, None], L[:, None, r], H[:, None, r]))):
            near = None if max_distance is None else _near(*args, max_distance)
            for name, holds in _block(*args, eps):
                i, j = np.nonzero(holds if near is None else holds & near)
                if sub[0] is not None:
                    i = r[i]
                else:
                    j = r[j]
                    keep = ~moving[i]
                    i, j = i[keep], j[keep]
                distinct = i != j
                found[name][0].append(i[distinct])
                found[name][1].append(j[distinct])
    empty = np.zeros(0, dtype=np.int64)
    pairs = {name: (np.concatenate(i) if i else empty, np.concatenate(j) if j else empty) for name, (i, j) in found.items()}
    if n >= 3 and len(pairs["on"][0]):
        # the containers of the on pairs' subjects: the moved ones' are all here, the others'
        # (something on a moved box) are found against every box
        others = np.setdiff1d(pairs["on"][0], rows)
        extra = _inside_of(lo, hi, others, eps)
        mine = moving[pairs["inside"][0]]
        inside = (np.concatenate([pairs["inside"][0][mine], extra[0]]), np.concatenate([pairs["inside"][1][mine], extra[1]]))
        pairs["on"] = _resting(lo, hi, pairs["on"], inside, eps)
    for name, converse in _CONVERSES.items():
        pairs[name] = pairs[converse][::-1]
    return pairs


_DENSE_UP_TO = 512  # measured: below this the dense blocks are as fast as the sweep's bookkeeping
# Candidate pairs per step of the sweep: bounded memory, and arrays that stay in the CPU's
# caches. Measured on the 10,000-object warehouse: 1<<21: 0.20 s, 1<<18: 0.13 s, 1<<16: 0.09 s,
# 1<<14: 0.08 s but 1,000 objects twice as slow (per-step overhead).
_CHUNK = 1 << 16


def _grid(lo, hi, max_distance: float):
    """Chunks of (i, j), each unordered pair once, of the boxes whose low corners lie in the
    same or neighbouring cells of an x-y grid; cells are as wide as the widest box plus the
    distance, so every pair at most ``max_distance`` apart is among them."""
    import numpy as np

    n = len(lo)
    size = np.maximum(hi[:, :2] - lo[:, :2], 0).max(axis=0) + max_distance + 1e-9
    cell = np.floor((lo[:, :2] - lo[:, :2].min(axis=0)) / size).astype(np.int64)
    width = int(cell[:, 1].max()) + 3
    key = (cell[:, 0] + 1) * width + (cell[:, 1] + 1)
    order = np.argsort(key, kind="stable")
    keys = key[order]
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    # each unordered pair once: the same cell (later boxes only), and four of the eight neighbours
    for dx, dy in ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1)):
        target = key + dx * width + dy
        start = np.searchsorted(keys, target, side="left")
        stop = np.searchsorted(keys, target, side="right")
        if dx == 0 and dy == 0:
            start = np.maximum(start, rank + 1)
        counts = np.maximum(stop - start, 0)
        for first in range(0, n, 1 << 16):  # bounded memory
            c = counts[first:first + (1 << 16)]
            if not c.sum():
                continue
            a = np.repeat(np.arange(first, first + len(c)), c)
            offsets = np.arange(len(a)) - np.repeat(np.cumsum(c) - c, c)
            b = order[np.repeat(start[first:first + len(c)], c) + offsets]
            yield a, b


def _sweep(lo, hi, axis: int, eps: float):
    """Chunks of (i, j), each unordered pair once, i != j, of the boxes whose ranges on ``axis``
    meet within eps: sorted by their low end, box k meets every later box whose low end is at
    most its high end + eps."""
    import numpy as np

    n = len(lo)
    order = np.argsort(lo[:, axis], kind="stable")
    low, high = lo[order, axis], hi[order, axis]
    ends = np.searchsorted(low, high + eps, side="right")
    counts = np.maximum(ends - np.arange(1, n + 1), 0)
    total = np.cumsum(counts)
    start = 0
    while start < n:
        # as many boxes as keep the chunk's pairs under _CHUNK (at least one box)
        stop = max(int(np.searchsorted(total, (total[start - 1] if start else 0) + _CHUNK, side="right")), start + 1)
        c = counts[start:stop]
        k = np.repeat(np.arange(start, stop), c)
        first = np.repeat(np.cumsum(c) - c, c)
        m = k + 1 + (np.arange(len(k)) - first)
        if len(k):
            yield order[k], order[m]
        start = stop


# below, contains, right and in_front_of are the converses of relations computed anyway, so they
# are read off those pairs with subject and object swapped: half the work, and converse pairs
# agree by construction. (relations.md defines below and contains so; right(A,B) and left(B,A)
# test the same inequality, A.max_y <= B.min_y + eps against B.min_y >= A.max_y - eps, which
# can differ only when the margin equals eps to the last bit: the spec's permitted tie.)
_CONVERSES = {"below": "above", "contains": "inside", "right": "left", "in_front_of": "behind"}
_COMPUTED = tuple(r for r in RELATIONS if r not in _CONVERSES)


def _axis_first(lo, hi):
    """(3, N) contiguous copies: one axis of many boxes is one contiguous row, which the
    comparisons below read several times (measured: 25% faster than (N, 3) columns)."""
    import numpy as np

    return np.ascontiguousarray(lo.T), np.ascontiguousarray(hi.T)


def _at(X, rows) -> list:
    """The axis-first coordinates of the boxes ``rows``, one array per axis (a gather per row
    is 4x faster than X[:, rows])."""
    return [X[k][rows] for k in range(3)]


def _block(a_lo, a_hi, b_lo, b_hi, eps: float, names: Sequence[str] = _COMPUTED):
    """(relation, boolean array) for subjects a against objects b, given axis first (3, ...):
    a block of subjects against every object (broadcast), or candidate pairs (equal-length
    rows). Only ``names`` are computed, each axis test at most once: the sweep asks for a few
    relations per pass."""
    import numpy as np

    memo: dict = {}

    def within(k: int):  # A within B on axis k
        if ("w", k) not in memo:
            memo["w", k] = (a_lo[k] >= b_lo[k] - eps) & (a_hi[k] <= b_hi[k] + eps)
        return memo["w", k]

    def overlap(k: int):
        if ("o", k) not in memo:
            memo["o", k] = (np.minimum(a_hi[k], b_hi[k]) - np.maximum(a_lo[k], b_lo[k])) > eps
        return memo["o", k]

    def beyond(k: int):  # A's low end at or past B's high end on axis k
        return a_lo[k] >= b_hi[k] - eps

    on = None
    if "on" in names or "above" in names:
        on = within(0) & within(1) & (np.abs(a_lo[2] - b_hi[2]) <= eps)
    if "on" in names:
        yield "on", on
    if "inside" in names:
        yield "inside", within(0) & within(1) & overlap(2)
    if "left" in names:
        yield "left", overlap(0) & overlap(2) & beyond(1)
    if "above" in names:
        yield "above", on | (overlap(0) & overlap(1) & beyond(2))
    if "behind" in names:
        yield "behind", overlap(1) & overlap(2) & beyond(0)


def _near(a_lo, a_hi, b_lo, b_hi, max_distance: float):
    import numpy as np

    square = sum(np.maximum(0.0, np.maximum(a_lo[k] - b_hi[k], b_lo[k] - a_hi[k])) ** 2 for k in range(3))
    return np.sqrt(square) <= max_distance


def relations(boxes: Sequence[Box], eps: float = DEFAULT_EPS, frame: tuple[Vec3, Quat] | None = None,
              max_distance: float | None = None) -> list[Fact]:
    """Every relation of relations.md between distinct boxes, sorted by code point."""
    ids = [b.id for b in boxes]
    facts = [Fact(ids[i], name, ids[j])
             for name, (ii, jj) in relation_pairs(boxes, eps, frame, max_distance).items()
             for i, j in zip(ii.tolist(), jj.tolist())]
    facts.sort(key=lambda f: (f.subject, f.relation, f.object))
    return facts


@dataclass(frozen=True)
class Rect:
    """A placement region: a rectangle on the top of ``surface``."""

    id: str
    surface: str
    min_x: float
    max_x: float
    min_y: float
    max_y: float


def occupancy(rects: Sequence[Rect], ids: Sequence[str], lo, hi, on: Iterable[tuple[int, int]],
              eps: float = DEFAULT_EPS) -> list[tuple[str, str]]:
    """(object, region) pairs: the object is ``on`` (index pairs into ``ids``) the region's
    surface and its XY footprint (its AABB ``lo``/``hi``) overlaps the rectangle by more than
    eps on both x and y."""
    if not rects or not len(ids):
        return []
    index = {b: i for i, b in enumerate(ids)}
    supports: dict[int, list[int]] = {}
    for i, j in on:
        supports.setdefault(j, []).append(i)
    out = []
    for rect in rects:
        surface = index.get(rect.surface)
        for i in supports.get(surface, []) if surface is not None else []:
            ox = min(hi[i][0], rect.max_x) - max(lo[i][0], rect.min_x)
            oy = min(hi[i][1], rect.max_y) - max(lo[i][1], rect.min_y)
            if ox > eps and oy > eps:
                out.append((ids[i], rect.id))
    return sorted(out)
