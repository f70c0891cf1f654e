"""Spatial relations over bounding boxes, exactly as relations.md defines them.

Boxes are oriented (centre, size along the object's axes, quaternion); every relation is
decided on the axis-aligned bounding box of each oriented box in the reference frame. The
pairwise tests are vectorised with numpy, one block of subjects against all objects at a time
so that memory stays O(block x N).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pmk_cli.core.geometry import Quat, Vec3

RELATIONS = ("above", "behind", "below", "contains", "in_front_of", "inside", "left", "on", "right")
DEFAULT_EPS = 0.01
_BLOCK = 256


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


def relations(boxes: Sequence[Box], eps: float = DEFAULT_EPS, frame: tuple[Vec3, Quat] | None = None,
              max_distance: float | None = None) -> list[Fact]:
    """Every relation of relations.md between distinct boxes, sorted by code point."""
    import numpy as np

    n = len(boxes)
    if n < 2:
        return []
    lo, hi = aabbs(boxes, frame)
    ids = [b.id for b in boxes]
    facts: list[Fact] = []
    for start in range(0, n, _BLOCK):
        stop = min(start + _BLOCK, n)
        a_lo, a_hi = lo[start:stop, None, :], hi[start:stop, None, :]
        b_lo, b_hi = lo[None, :, :], hi[None, :, :]
        within = (a_lo >= b_lo - eps) & (a_hi <= b_hi + eps)      # A within B, per axis
        within_t = (b_lo >= a_lo - eps) & (b_hi <= a_hi + eps)    # B within A
        overlap = (np.minimum(a_hi, b_hi) - np.maximum(a_lo, b_lo)) > eps
        ox, oy, oz = overlap[..., 0], overlap[..., 1], overlap[..., 2]
        on = within[..., 0] & within[..., 1] & (np.abs(a_lo[..., 2] - b_hi[..., 2]) <= eps)
        on_t = within_t[..., 0] & within_t[..., 1] & (np.abs(b_lo[..., 2] - a_hi[..., 2]) <= eps)
        table = {
            "on": on,
            "inside": within[..., 0] & within[..., 1] & oz,
            "contains": within_t[..., 0] & within_t[..., 1] & oz,
            "right": ox & oz & (a_hi[..., 1] <= b_lo[..., 1] + eps),
            "left": ox & oz & (a_lo[..., 1] >= b_hi[..., 1] - eps),
            "above": on | (ox & oy & (a_lo[..., 2] >= b_hi[..., 2] - eps)),
            "below": on_t | (ox & oy & (b_lo[..., 2] >= a_hi[..., 2] - eps)),
            "behind": oy & oz & (a_lo[..., 0] >= b_hi[..., 0] - eps),
            "in_front_of": oy & oz & (a_hi[..., 0] <= b_lo[..., 0] + eps),
        }
        mask_self = np.zeros((stop - start, n), dtype=bool)
        mask_self[np.arange(stop - start), np.arange(start, stop)] = True
        keep = ~mask_self
        if max_distance is not None:
            gap = np.maximum(0.0, np.maximum(a_lo - b_hi, b_lo - a_hi))
            keep &= np.sqrt((gap ** 2).sum(-1)) <= max_distance
        for name, holds in table.items():
            for i, j in zip(*np.nonzero(holds & keep)):
                facts.append(Fact(ids[start + i], name, ids[j]))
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


def occupancy(rects: Sequence[Rect], boxes: Sequence[Box], facts: Sequence[Fact],
              eps: float = DEFAULT_EPS) -> list[tuple[str, str]]:
    """(object, region) pairs: the object is ``on`` the region's surface and its XY footprint
    overlaps the rectangle by more than eps on both x and y."""
    if not rects or not boxes:
        return []
    lo, hi = aabbs(boxes)
    index = {b.id: i for i, b in enumerate(boxes)}
    on = {(f.subject, f.object) for f in facts if f.relation == "on"}
    out = []
    for rect in rects:
        for obj, i in index.items():
            if (obj, rect.surface) not in on:
                continue
            ox = min(hi[i][0], rect.max_x) - max(lo[i][0], rect.min_x)
            oy = min(hi[i][1], rect.max_y) - max(lo[i][1], rect.min_y)
            if ox > eps and oy > eps:
                out.append((obj, rect.id))
    return sorted(out)
