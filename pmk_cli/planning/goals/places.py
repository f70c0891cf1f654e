"""Where objects can be put, as boxes: resting places on a surface's or an object's top or
inside a container, free spots on reachable surfaces (to clear the way, or as a buffer for a
swap), and which of them overlap. The goal planner's geometry (:mod:`build`); every test is
on the axis-aligned boxes relations.md uses, with its tolerance."""

from __future__ import annotations

from dataclasses import dataclass

from pmk_cli.situation.geometry import Vec3, aabb
from pmk_cli.situation.relations import DEFAULT_EPS, Box

EPS = DEFAULT_EPS
GAP = 0.02  # between a free spot and anything else, m


@dataclass(frozen=True)
class Extent:
    lo: Vec3
    hi: Vec3

    @staticmethod
    def of(box: Box) -> Extent:
        lo, hi = aabb(box.center, box.size, box.orientation)
        return Extent(lo, hi)

    @staticmethod
    def at(center: Vec3, half: Vec3) -> Extent:
        return Extent(tuple(c - h for c, h in zip(center, half)), tuple(c + h for c, h in zip(center, half)))  # type: ignore[arg-type]

    def overlaps(self, other: Extent, gap: float = 0.0) -> bool:
        """Their insides meet (a touching face does not), by more than the tolerance less ``gap``."""
        return all(min(self.hi[k], other.hi[k]) - max(self.lo[k], other.lo[k]) > EPS - gap for k in range(3))

    def footprint_within(self, other: Extent, margin: float = EPS) -> bool:
        return all(self.lo[k] >= other.lo[k] - margin and self.hi[k] <= other.hi[k] + margin for k in (0, 1))

    @property
    def top(self) -> float:
        return self.hi[2]


def half_size(box: Box) -> Vec3:
    """Half the extents of the box's AABB (what resting on a surface needs)."""
    e = Extent.of(box)
    return tuple((h - lo) / 2 for lo, h in zip(e.lo, e.hi))  # type: ignore[return-value]


def rest_on(top: float, x: float, y: float, half: Vec3) -> Vec3:
    """The centre of a box of half-extents ``half`` resting at (x, y) on a top at height ``top``."""
    return (x, y, top + half[2])


def resting_support(target: Vec3, half: Vec3, supports: dict[str, Extent], tolerance: float,
                    containers: set[str] = frozenset()) -> tuple[str, str, Vec3] | None:  # type: ignore[assignment]
    """What a box at ``target`` (within ``tolerance``) rests on or in: (id, "on"|"inside", the
    resting centre). A goal position from perception or simulation floats or sinks by
    millimetres; the resting place within the tolerance is the place meant."""
    best = None
    for sid, ext in supports.items():
        if not (ext.lo[0] - EPS <= target[0] <= ext.hi[0] + EPS and ext.lo[1] - EPS <= target[1] <= ext.hi[1] + EPS):
            continue
        on = rest_on(ext.top, target[0], target[1], half)
        if abs(on[2] - target[2]) <= tolerance:
            score = abs(on[2] - target[2])
            if best is None or score < best[0]:
                best = (score, sid, "on", on)
        if sid in containers:
            floor = (target[0], target[1], ext.lo[2] + EPS + half[2])
            if ext.lo[2] - EPS <= target[2] - half[2] and target[2] - half[2] <= ext.hi[2] and abs(floor[2] - target[2]) <= tolerance:
                score = abs(floor[2] - target[2])
                if best is None or score < best[0]:
                    best = (score, sid, "inside", floor)
    return None if best is None else (best[1], best[2], best[3])


def free_spots(surface: Extent, half: Vec3, taken: list[Extent], near: Vec3, count: int, ok=lambda p: True) -> list[Vec3]:
    """Up to ``count`` resting centres on the surface's top, nearest ``near`` first, where a
    box of half-extents ``half`` overlaps nothing ``taken`` (with a gap) and ``ok`` holds (an
    arm reaches it)."""
    step = 2 * max(half[0], half[1]) + GAP
    x0, x1 = surface.lo[0] + half[0] + GAP / 2, surface.hi[0] - half[0] - GAP / 2
    y0, y1 = surface.lo[1] + half[1] + GAP / 2, surface.hi[1] - half[1] - GAP / 2
    if x0 > x1 or y0 > y1:
        return []
    candidates = []
    nx, ny = int((x1 - x0) / step) + 1, int((y1 - y0) / step) + 1
    for i in range(nx):
        for j in range(ny):
            x, y = x0 + i * step, y0 + j * step
            centre = rest_on(surface.top, x, y, half)
            candidates.append(((x - near[0]) ** 2 + (y - near[1]) ** 2, centre))
    candidates.sort()
    out: list[Vec3] = []
    for _d, centre in candidates:
        ext = Extent.at(centre, half)
        if any(ext.overlaps(t, gap=GAP) for t in taken) or not ok(centre):
            continue
        out.append(centre)
        taken = [*taken, ext]
        if len(out) == count:
            break
    return out


def pack_inside(container: Extent, halves: list[Vec3]) -> list[Vec3] | None:
    """Resting centres for boxes on a container's floor, side by side in rows (None when they
    do not fit): for goals that put several objects into one container."""
    x, y, row = container.lo[0] + GAP / 2, container.lo[1] + GAP / 2, 0.0
    out = []
    for half in halves:
        if x + 2 * half[0] > container.hi[0] - GAP / 2 + 1e-9:
            x, y, row = container.lo[0] + GAP / 2, y + row + GAP / 2, 0.0
        if x + 2 * half[0] > container.hi[0] + 1e-9 or y + 2 * half[1] > container.hi[1] - GAP / 2 + 1e-9:
            return None
        out.append((x + half[0], y + half[1], container.lo[2] + EPS + half[2]))
        x += 2 * half[0] + GAP / 2
        row = max(row, 2 * half[1])
    return out
