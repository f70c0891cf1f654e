"""A goal's PDDL problem (:mod:`build` chooses the locations; this states them): every
location an object may be at, merged where their boxes would overlap so that two objects never
share a space; where each object is, what is free, clear, stacked or within, which arm reaches
which location and can grasp or push which object; the goal's `at` facts."""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals.places import Extent
from pmk_cli.planning.goals.reading import Goal
from pmk_cli.planning.pddl import Problem, operators
from pmk_cli.planning.pushes import PATH_FREE, PushPath, path_of, resting_centre, uses_paths
from pmk_cli.situation.geometry import Vec3
from pmk_cli.situation.relations import Box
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
    # clear: nothing rests on or in it, by the one function `pmk feasible` and the task problem
    # ask (the stored situation), not by the locations' bases (one base per object)
    from pmk_cli.planning.pddl import covered

    for o in objs:
        if not covered(world, world.resolve(o)):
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
    pairs = {(name[a.id], name[b.id]): (a, b) for a in locations.values() for b in locations.values()
             if a.region and b.region and a.id != b.id and a.surface and a.surface == b.surface and name[a.id] != name[b.id]}
    paths = _push_paths(init, pairs, locations, name, where, everything, half, regions)
    per_object = uses_paths(operators(world))
    blocked_pairs = {(p.frm, p.to) for p in paths if not p.free}
    for pair in pairs:
        if per_object or pair not in blocked_pairs:
            init.add(("adjacent", *pair))
    if per_object:
        init |= {(PATH_FREE, p.object, p.frm, p.to) for p in paths if p.free}
    goals = [("at", o, name[g]) for o, g in sorted(goal_at.items()) if o not in holds]
    ids = sorted(set(name.values()))
    problem = Problem("goal", robot.id, {"arm": [a.id for a in robot.arms], "movable": objs, "location": ids},
                      sorted(init), goals or [("hand-empty", robot.arms[0].id)] if robot.arms else goals)
    problem.names = {i.lower(): i for i in [*problem.objects["arm"], *objs, *ids]}
    problem.notes = {"merged": name, "pushes": paths, "per_object": per_object}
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
            # a slot on or in an object does not compete with where that object stands (a tray's
            # inside with the region the tray stands on): it is its support
            la, lb = locations[a], locations[b]
            if (la.base and la.base[1] == b) or (lb.base and lb.base[1] == a):
                continue
            xa = extents(la, lb.base[0] if lb.base else None)
            xb = extents(lb, la.base[0] if la.base else None)
            if any(x.overlaps(y) for x in xa for y in xb):
                ra, rb = find(a), find(b)
                if ra != rb:
                    parent[max(ra, rb, key=lambda r: (locations[r].kind != "region", r))] = min(
                        ra, rb, key=lambda r: (locations[r].kind != "region", r))
    return {lid: find(lid) for lid in locations}


def place_in(locations: dict[str, Location], merged: dict[str, str], regions, space: str, obj: str, half: Vec3) \
        -> tuple[Location, Vec3] | None:
    """Where a place or push into the PDDL location ``space`` leaves ``obj``: its pose in a
    location of that space that has one for it, else centred on the space's region, resting on
    its surface. None when the space has neither (the replay's and the push paths' one rule)."""
    candidates = [loc for lid, loc in locations.items() if merged[lid] == space]
    for loc in candidates:
        if obj in loc.poses:
            return loc, loc.poses[obj]
    for loc in candidates:
        if loc.region and regions[loc.region].centre:
            centre = resting_centre(regions[loc.region], half)
            if centre is not None:
                return loc, centre
    return None


def _push_paths(init, pairs, locations, name, where, everything, half, regions) -> list[PushPath]:
    """Every push a mover could make between two region spaces on one surface (pushable by an
    arm, tagged for the space it goes to, standing in the one it leaves or tagged for it), each
    with what is in its way: its box slid from where it stands (or where a place leaves it) to
    where the push leaves it, against the boxes of the current situation less its surface's
    and what must have left (whatever stands in the space it goes to, and in the one it leaves
    when it is only put there later), and against the box every other mover would have at each
    other location it may be put at first (every object of the problem is always at one of its
    locations, so a push is never offered through what the plan may put on its way)."""
    pushers = sorted({f[1] for f in init if f[0] == "pushable"})
    tagged = {(f[1], f[2]) for f in init if f[0] == "tagged"}
    movers = sorted({f[1] for f in init if f[0] == "at"} & {o for o, _ in tagged})
    boxes = list(everything.values())
    spaces = sorted(set(name.values()))
    out = []
    for o in pushers:
        for (frm, to), (a, _b) in sorted(pairs.items()):
            if (o, to) not in tagged or (where[o] != frm and (o, frm) not in tagged):
                continue
            placed = place_in(locations, name, regions, frm, o, half[o])
            end = place_in(locations, name, regions, to, o, half[o])
            if end is None or (placed is None and where[o] != frm):
                out.append(PushPath(o, frm, to, unknown=f"{a.surface} has no pose and size: its height is unknown"))
                continue
            starts = ([everything[o].center] if where[o] == frm else []) + ([placed[1]] if placed else [])
            leave = {x for x, w in where.items() if w == to or (where[o] != frm and w == frm)}
            later = [(x, space, Box(x, spot[1], everything[x].size, everything[x].orientation))
                     for x in movers if x != o for space in spaces
                     if space not in (frm, to) and (x, space) in tagged
                     for spot in [place_in(locations, name, regions, space, x, half[x])] if spot is not None]
            out.append(path_of(everything[o], starts, end[1], frm, to, a.surface, boxes, leave, later))
    return out
