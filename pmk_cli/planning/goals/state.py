"""The boxes of a goal plan as it goes: where each object is, what rests on or in what, what a
placed box would overlap, free spots on the surfaces. The rearrangement search (:mod:`search`)
moves them step by step, and the replay (:mod:`replay`) checks the steps on its own copy.

Every test is on the axis-aligned box that encloses each oriented box, as relations.md decides
every relation, with its tolerance (EPS).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from pmk_cli.planning.goals.places import EPS, Extent, rest_on
from pmk_cli.situation.geometry import Quat, Vec3, aabb
from pmk_cli.situation.relations import Box


def half_of(size: Vec3, q: Quat) -> Vec3:
    """Half the extents of the box's AABB in orientation ``q``."""
    lo, hi = aabb((0.0, 0.0, 0.0), size, q)
    return tuple((h - lo_) / 2 for lo_, h in zip(lo, hi))  # type: ignore[return-value]


def overlap_xy(a: Extent, b: Extent) -> bool:
    return all(min(a.hi[k], b.hi[k]) - max(a.lo[k], b.lo[k]) > EPS for k in (0, 1))


def supported(mine: Extent, support: Extent, how: str) -> bool:
    """Resting on ``support``'s top (over part of its footprint), or inside it (its footprint
    within the container's, overlapping in height)."""
    if how == "inside":
        return mine.footprint_within(support) and min(mine.hi[2], support.hi[2]) - max(mine.lo[2], support.lo[2]) > EPS
    return abs(mine.lo[2] - support.hi[2]) <= EPS and overlap_xy(mine, support)


@dataclass
class State:
    """The boxes now, and which of them are movable, containers, furniture."""

    boxes: dict[str, Box]
    movable: set[str]
    containers: set[str]
    extents: dict[str, Extent] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.extents = {i: Extent.of(b) for i, b in self.boxes.items()}

    def copy(self) -> State:
        out = State.__new__(State)
        out.boxes, out.movable, out.containers, out.extents = dict(self.boxes), self.movable, self.containers, dict(self.extents)
        return out

    @property
    def furniture(self) -> list[str]:
        return sorted(i for i in self.boxes if i not in self.movable)

    def move(self, obj: str, centre: Vec3, q: Quat) -> None:
        self.boxes[obj] = replace(self.boxes[obj], center=centre, orientation=q)
        self.extents[obj] = Extent.of(self.boxes[obj])

    def at(self, obj: str, centre: Vec3, q: Quat) -> Extent:
        """The extent ``obj``'s box would have there."""
        return Extent.of(replace(self.boxes[obj], center=centre, orientation=q))

    def support(self, obj: str) -> tuple[str, str] | None:
        """What ``obj`` rests on or in: (id, "on" | "inside"), a container before a top, the
        highest top first; None for a box that rests on nothing."""
        mine = self.extents[obj]
        best = None
        for other, ext in self.extents.items():
            if other != obj and other in self.containers and mine.footprint_within(ext) and \
                    min(mine.hi[2], ext.hi[2]) - max(mine.lo[2], ext.lo[2]) > EPS and mine.lo[2] >= ext.lo[2] - EPS:
                return other, "inside"
            if abs(mine.lo[2] - ext.hi[2]) <= EPS and overlap_xy(mine, ext):
                if best is None or ext.hi[2] > self.extents[best].hi[2]:
                    best = other
        return (best, "on") if best else None

    def riders(self, obj: str) -> list[str]:
        """What rests on ``obj`` or stands inside it (one level)."""
        mine = self.extents[obj]
        out = []
        for other, ext in self.extents.items():
            if other == obj or other not in self.movable:
                continue
            if abs(ext.lo[2] - mine.hi[2]) <= EPS and overlap_xy(ext, mine) and ext.lo[2] > mine.lo[2]:
                out.append(other)
            elif obj in self.containers and ext.footprint_within(mine) and mine.lo[2] - EPS <= ext.lo[2] < mine.hi[2] - EPS \
                    and min(ext.hi[2], mine.hi[2]) - max(ext.lo[2], mine.lo[2]) > EPS and not self._encloses(other, obj):
                out.append(other)
        return sorted(out)

    def _encloses(self, a: str, b: str) -> bool:
        """``a``'s box holds ``b``'s (so ``a`` is not in ``b``)."""
        return self.extents[b].footprint_within(self.extents[a], margin=0.0) and self.extents[a].lo[2] <= self.extents[b].lo[2]

    def overlapping(self, ext: Extent, but: set[str]) -> list[str]:
        """The boxes ``ext`` would overlap, but those in ``but``."""
        return sorted(i for i, e in self.extents.items() if i not in but and ext.overlaps(e))

    def free_spots(self, surface: str, half: Vec3, near: Vec3, count: int, ok, avoid: list[Extent] = (),  # type: ignore[assignment]
                   within: tuple[float, float, float, float] | None = None) -> list[Vec3]:
        """Up to ``count`` resting centres on ``surface``'s top (centred within a rectangle x0,
        x1, y0, y1 if given: a box in a region overlaps it, relations.md), nearest ``near`` first,
        clear by GAP of every box and of ``avoid``, where ``ok`` holds (an arm reaches it)."""
        from pmk_cli.planning.goals.places import GAP, free_spots

        top = self.extents[surface]
        if within is not None:
            x0, x1, y0, y1 = within
            dx, dy = half[0] + GAP / 2, half[1] + GAP / 2  # free_spots keeps the box that far in
            top = Extent((max(top.lo[0], x0 - dx), max(top.lo[1], y0 - dy), top.lo[2]),
                         (min(top.hi[0], x1 + dx), min(top.hi[1], y1 + dy), top.hi[2]))
        taken = [e for i, e in self.extents.items() if i != surface] + list(avoid)
        return free_spots(top, half, taken, near, count, ok)

    def resting_centre(self, support: str, how: str, x: float, y: float, half: Vec3) -> Vec3:
        e = self.extents[support]
        return rest_on(e.top, x, y, half) if how == "on" else (x, y, e.lo[2] + EPS + half[2])
