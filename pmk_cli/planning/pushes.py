"""Pushes checked along their whole way (issue 35): every push an object of a PDDL problem
could make between two locations on one surface, with the boxes in its way. A push is offered
(`path-free ?object ?from ?to`, a precondition of pmk.ttl's push) only when the object's box,
slid in a straight line from where it stands to where the push leaves it, passes through no
other box but its surface (:func:`pmk_cli.situation.sweep.in_the_way`): the boxes of the
current situation, less what must have left for the push to happen, and the boxes the
problem's other objects would have where the plan may put them first. Per object, because
objects differ in size and in where they stand, and ``adjacent`` is per pair of locations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pmk_cli.planning.feasibility import can_push
from pmk_cli.situation.geometry import aabb
from pmk_cli.situation.layout import boxes
from pmk_cli.situation.relations import Box
from pmk_cli.situation.sweep import in_the_way
from pmk_cli.world.model import Region, Robot, World
from pmk_cli.world.objects import target

PATH_FREE = "path-free"  # (path-free ?object ?from ?to): that object's push between them passes through nothing


@dataclass(frozen=True)
class PushPath:
    """A push an object could make between two locations on one surface, and what is in its way."""

    object: str
    frm: str  # a location of the problem
    to: str
    blockers: tuple[str, ...] = ()  # the boxes its box would pass through, sorted
    unknown: str | None = None  # why the path could not be checked (no size, no surface height)

    @property
    def free(self) -> bool:
        return not self.blockers and self.unknown is None

    def why(self, shown: str | None = None) -> str:
        """Why this push is not offered, for people: "the push of X from A to B would pass through P"."""
        what = f"the push of {self.object} from {shown or self.frm} to {self.to}"
        if self.unknown:
            return f"{what} cannot be checked: {self.unknown}"
        return f"{what} would pass through {', '.join(self.blockers)}"


def resting_centre(region: Region, half: tuple[float, float, float]) -> tuple[float, float, float] | None:
    """Where a place or a push leaves an object of AABB half extents ``half`` in ``region``:
    centred on the rectangle, resting on its surface's top (a goal plan's places and its replay
    too: :func:`pmk_cli.planning.goals.encode.place_in`). None when the surface's height is unknown."""
    c = region.centre
    return None if c is None else (c[0], c[1], c[2] + half[2])


def path_of(obj: Box, starts: list[tuple[float, float, float]], end: tuple[float, float, float], frm: str, to: str,
            support: str, everything: list[Box], leave_out: set[str], later: Sequence[tuple[str, str, Box]] = ()) -> PushPath:
    """The push of ``obj`` to centre ``end`` (location ``to``) from each of ``starts`` (where
    it may stand in ``frm``): its box slid along each segment, against every box of the
    current situation but its own, its ``support``'s and ``leave_out``'s (what must have left
    for the push to happen: what stands where it goes), and against ``later``: (object,
    location, box) where the plan may put another object first (so a push never goes through
    what an earlier step put on its way)."""
    others = [b for b in everything if b.id not in leave_out]
    hit: list[str] = []
    for start in starts:
        hit += in_the_way(obj, start, end, others, support)
    if later:
        index = {f"#{k}": (o, where) for k, (o, where, _b) in enumerate(later)}  # not an id: ids start with a letter or _
        probes = [Box(f"#{k}", b.center, b.size, b.orientation) for k, (_o, _w, b) in enumerate(later)]
        for start in starts:
            for k in in_the_way(obj, start, end, probes):
                o, where = index[k]
                if o not in hit:
                    hit.append(f"{o} (if put in {where} first)")
    return PushPath(obj.id, frm, to, tuple(sorted(dict.fromkeys(hit))))


def uses_paths(ops) -> bool:
    """Whether the domain's pushes ask for a free path per object (pmk.ttl's push does since
    issue 35). A knowledge base reasoned with an older pmk.ttl has a push without it: its
    problems then state `adjacent` only between regions every candidate's push passes freely."""
    return any(lit.name == PATH_FREE for op in ops for lit in op.pre)


def half_extents(box: Box) -> tuple[float, float, float]:
    lo, hi = aabb(box.center, box.size, box.orientation)
    return tuple((b - a) / 2 for a, b in zip(lo, hi))  # type: ignore[return-value]


def push_paths(world: World, robot: Robot, movers: list[str], at: dict[str, str], regions: list[Region],
               occupied_by: dict[str, list[str]]) -> list[PushPath]:
    """Every push an object of the problem could make between two placement regions on one
    surface (pushable by an arm, tagged for the region it goes to, and standing in the one it
    leaves, or tagged for it too), each with what is in its way. The object's box goes to
    where the push leaves it (centred on the region, on its surface) from where it may stand
    in the region it leaves: where a place leaves it, and its box now when it stands there
    now. In its way: the boxes of the current situation, less what must have left (the
    occupants of the region it goes to, and of the one it leaves when it is only put there
    later), and the box each other object of the problem would have in a region it may be put
    in before the push (every object of this problem is where it stands now or in the middle
    of a region)."""
    pushers = [m for m in movers if any(can_push(target(world, m), a).feasible for a in robot.arms)]
    if not pushers:
        return []
    everything = boxes(world.store)
    by_id = {b.id: b for b in everything}
    tagged = {m: {g.id for g in world.tagged_regions(world.object_term(m))} for m in movers}
    out = []
    for m in pushers:
        box = by_id.get(m)
        for g in regions:
            if not g.surface or (at.get(m) != g.id and g.id not in tagged[m]):
                continue
            for h in regions:
                if h.id == g.id or h.surface != g.surface or h.id not in tagged[m]:
                    continue
                if box is None:
                    out.append(PushPath(m, g.id, h.id, unknown=f"{m} has no size in the knowledge base"))
                    continue
                half = half_extents(box)
                placed, end = resting_centre(g, half), resting_centre(h, half)
                if placed is None or end is None:
                    out.append(PushPath(m, g.id, h.id, unknown=f"{g.surface} has no pose and size: its height is unknown"))
                    continue
                starts = [box.center, placed] if at.get(m) == g.id else [placed]
                leave = set(occupied_by.get(h.id, [])) | (set() if at.get(m) == g.id else set(occupied_by.get(g.id, [])))
                later = [(x, c.id, Box(x, centre, by_id[x].size, by_id[x].orientation))
                         for x in movers if x != m and x in by_id for c in regions
                         if c.id in tagged[x] and c.id not in (g.id, h.id)
                         for centre in [resting_centre(c, half_extents(by_id[x]))] if centre is not None]
                out.append(path_of(box, starts, end, g.id, h.id, g.surface, everything, leave, later))
    return out
