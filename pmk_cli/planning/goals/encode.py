"""A goal's PDDL problem (:mod:`build` chooses the locations; this states them): every
location an object may be at, merged where their boxes would overlap so that two objects never
share a space; where each object is, what is free, clear, stacked or within, which arm reaches
which location and can grasp or push which object; the goal's `at` facts."""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals.places import Extent
from pmk_cli.planning.goals.reading import Goal
from pmk_cli.planning.pddl import Problem
from pmk_cli.situation.geometry import Vec3
from pmk_cli.world.model import Robot
from pmk_cli.world.objects import target


@dataclass
class Location:
    id: str
    kind: str  # region, start, goal, spot, stacked, inside
    poses: dict[str, Vec3] = field(default_factory=dict)  # object -> its box centre there
    region: str | None = None
    base: tuple[str, str] | None = None  # (base object, the location it stands at) for stacked / inside
    surface: str | None = None  # what it rests on (for messages, replay)
    turned: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)  # object -> its goal orientation there
    halves: dict[str, Vec3] = field(default_factory=dict)  # object -> its box's half extents there, where turned




def encode(world, robot: Robot, goal: Goal, movers: set[str], kept: set[str], locations: dict[str, Location],
             goal_at: dict[str, str], current: dict[str, Location], everything, half, regions, occupied, holds, extent) -> Problem:
    """The PDDL problem: overlapping locations merged into one, so that free means free."""
    merged = _merge(locations, half, regions)
    name = {lid: merged[lid] for lid in locations}
    init: set[tuple[str, ...]] = set()
    objs = sorted(movers | kept)
    where = {o: name[current[o].id] for o in objs}
    for o in objs:
        init.add(("at", o, where[o]))
    full = set(where.values())
    for loc in set(name.values()):
        if loc not in full and not _blocked_by_others(loc, locations, name, everything, half, objs, regions, occupied, extent):
            init.add(("free", loc))
    covered = {loc.base[0] for o in objs for loc in [current[o]] if loc.base}
    for o in objs:
        if o not in covered:
            init.add(("clear", o))
    for arm in robot.arms:
        init.add(("hand-empty", arm.id))
        for lid, loc in locations.items():
            points = list(loc.poses.values()) or ([regions[loc.region].centre] if loc.region and regions[loc.region].centre else [])
            if points and all(arm.reaches(p) for p in points):
                init.add(("reaches", arm.id, name[lid]))
        for o in sorted(movers):
            thing = target(world, o)
            if can_hold(thing, arm).feasible:
                init.add(("graspable", o, arm.id))
            if can_push(thing, arm).feasible:
                init.add(("pushable", o, arm.id))
    for lid, loc in locations.items():
        for o in loc.poses:
            init.add(("tagged", o, name[lid]))
        if loc.region:
            for o in movers:
                if loc.region in {r.id for r in world.tagged_regions(world.resolve(o))} or goal_at.get(o) == lid:
                    init.add(("tagged", o, name[lid]))
        if loc.base and loc.base[1] in name:
            init.add(("stacked" if loc.kind == "stacked" else "within", name[lid], loc.base[0], name[loc.base[1]]))
        elif not loc.base:
            init.add(("surface", name[lid]))
    for a in locations.values():
        for b in locations.values():
            if a.region and b.region and a.id != b.id and a.surface and a.surface == b.surface:
                init.add(("adjacent", name[a.id], name[b.id]))
    goals = [("at", o, name[g]) for o, g in sorted(goal_at.items()) if o not in holds]
    ids = sorted(set(name.values()))
    problem = Problem("goal", robot.id, {"arm": [a.id for a in robot.arms], "movable": objs, "location": ids},
                      sorted(init), goals or [("hand-empty", robot.arms[0].id)] if robot.arms else goals)
    problem.names = {i.lower(): i for i in [*problem.objects["arm"], *objs, *ids]}
    problem.notes = {"merged": name}
    return problem


def _blocked_by_others(loc_name, locations, name, everything, half, objs, regions, occupied, extent) -> bool:
    """A location an object outside the problem stands in (an obstacle) is never free."""
    outside = [i for i in everything if i not in objs]
    for lid, loc in locations.items():
        if name[lid] != loc_name:
            continue
        if loc.region and any(o in outside for o in occupied.get(loc.region, [])):
            return True
        for o, p in loc.poses.items():
            mine = Extent.at(p, loc.halves.get(o, half[o]))
            support = loc.surface
            if any(mine.overlaps(extent[i]) for i in outside if i != support and i != (loc.base or ("", ""))[0]):
                return True
    return False


def _merge(locations: dict[str, Location], half, regions) -> dict[str, str]:
    """location id -> the id of the space it shares with every location it overlaps (union-find
    over the boxes an object would have there; a region by its rectangle on its surface)."""
    parent = {lid: lid for lid in locations}

    def find(x: str) -> str:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def extents(loc: Location, leave_out: str | None) -> list[Extent]:
        out = [Extent.at(p, loc.halves.get(o, half[o])) for o, p in loc.poses.items() if o != leave_out]
        if loc.region and regions[loc.region].z is not None:
            r = regions[loc.region]
            out.append(Extent((r.min_x, r.min_y, r.z), (r.max_x, r.max_y, r.z + 0.05)))
        return out

    ids = sorted(locations, key=lambda i: (locations[i].kind != "region", i))  # a space is named by its region, when it has one
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            # a slot on or in an object does not compete with where that object stands: it is its support
            la, lb = locations[a], locations[b]
            xa = extents(la, lb.base[0] if lb.base else None)
            xb = extents(lb, la.base[0] if la.base else None)
            if any(x.overlaps(y) for x in xa for y in xb):
                ra, rb = find(a), find(b)
                if ra != rb:
                    parent[max(ra, rb, key=lambda r: (locations[r].kind != "region", r))] = min(
                        ra, rb, key=lambda r: (locations[r].kind != "region", r))
    return {lid: find(lid) for lid in locations}
