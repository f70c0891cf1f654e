"""A box slid along a straight segment, and the boxes it would pass through (a push's path).

The moving box is an axis-aligned box of half extents ``half`` whose centre goes from
``start`` to ``end``: c(t) = start + t (end - start), t in [0, 1], orientation kept. It passes
through another box [lo, hi] when, for some t, the two overlap on every axis by more than the
relations' tolerance (relations.md's overlap: min(A.max, B.max) - max(A.min, B.min) > eps).

Decided exactly, not by sampling. On axis k the overlap exceeds eps exactly when
2 half_k > eps, hi_k - lo_k > eps and lo_k - half_k + eps < c_k < hi_k + half_k - eps (a
min minus a max is above eps when each of its four differences is): an open window for c_k,
so an open interval of t per axis, and the box passes through when the three intervals meet
inside [0, 1]. No step is too coarse for a thin part, none is wasted on a long push, and the
test is vectorised over every other box at once (one pass over the knowledge base's boxes,
which sampling every centimetre would repeat a hundred times a metre). A union of the two end
boxes' AABB would also be exact along an axis, but on a diagonal push it covers corners the
box never reaches, and would refuse pushes that are free.

The segment is read in one order whichever way it is given, so the answer is the same from
start to end and back, to the last bit.
"""

from __future__ import annotations

from collections.abc import Sequence

from pmk_cli.situation.geometry import Vec3
from pmk_cli.situation.relations import DEFAULT_EPS, Box, aabbs


def sweep_hits(half: Sequence[float], start: Sequence[float], end: Sequence[float], lo, hi, eps: float = DEFAULT_EPS):
    """A boolean array over the N boxes ``lo``/``hi`` (N x 3 corner arrays): True where a box
    of half extents ``half`` slid from centre ``start`` to centre ``end`` overlaps that box by
    more than ``eps`` on every axis at some point of the way (the ends included)."""
    import numpy as np

    lo = np.asarray(lo, dtype=float).reshape(-1, 3)
    hi = np.asarray(hi, dtype=float).reshape(-1, 3)
    a, b = (tuple(map(float, start)), tuple(map(float, end)))
    if b < a:  # one reading of the segment: symmetric in start and end by construction
        a, b = b, a
    s, d, h = np.array(a), np.array(b) - np.array(a), np.asarray(half, dtype=float)
    window_lo = lo - h + eps  # the centre's open window on each axis, (N, 3)
    window_hi = hi + h - eps
    possible = np.all((2 * h > eps) & (hi - lo > eps), axis=1)
    moving = d != 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # a tiny step along an axis: its times are huge, or inf
        t1 = np.where(moving, (window_lo - s) / np.where(moving, d, 1.0), -np.inf)
        t2 = np.where(moving, (window_hi - s) / np.where(moving, d, 1.0), np.inf)
    enter, leave = np.minimum(t1, t2), np.maximum(t1, t2)
    still = ~moving & ((s <= window_lo) | (s >= window_hi))  # an axis it does not move along, outside the window
    enter = np.where(still, np.inf, enter)
    leave = np.where(still, -np.inf, leave)
    first, last = enter.max(axis=1), leave.min(axis=1)
    return possible & (first < last) & (first < 1.0) & (last > 0.0)


def in_the_way(box: Box, start: Vec3, end: Vec3, others: Sequence[Box], support: str | None = None,
               eps: float = DEFAULT_EPS) -> list[str]:
    """The ids of the ``others`` that ``box`` (its AABB, as relations use it) would pass
    through, slid from centre ``start`` to centre ``end``, sorted; never ``box`` itself nor
    its ``support`` (the surface it slides on). Empty: the way is free."""
    rest = [o for o in others if o.id != box.id and o.id != support]
    if not rest:
        return []
    import numpy as np

    lo, hi = aabbs([box])
    half = ((hi - lo) / 2)[0]
    olo, ohi = aabbs(rest)
    hits = sweep_hits(half, start, end, olo, ohi, eps)
    return sorted(rest[i].id for i in np.nonzero(hits)[0].tolist())


def swept_free(box: Box, start: Vec3, end: Vec3, others: Sequence[Box], support: str | None = None,
               eps: float = DEFAULT_EPS) -> bool:
    """Whether ``box`` slides from ``start`` to ``end`` through none of ``others`` but its support."""
    return not in_the_way(box, start, end, others, support, eps)
