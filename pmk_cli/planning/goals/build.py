"""`pmk pddl problem --goal FILE`: a goal as a PDDL problem of the ontology's own domain (pick,
place, push, place-on, pick-off, put-in), for a planner of the user's own (docs/goals.md).

The goal objects' goal slots are :mod:`wants`' resting places (the ones pmk's own search plans
to, turned as the goal asks); every object the goal or the way to it involves is at a location
(a placement region, where it stands now, its goal slot, a free spot on a reachable surface);
locations whose boxes would overlap are one location, so two objects never share a space; what
stands on an object moves first (clear), an object goes on another only where that one stands.
Everything else in the knowledge base stays out of the problem, as an obstacle for the free
spots. The problem's facts are stated by :mod:`encode`. The domain has no turns: a goal that
needs an object turned over says so in its locations' orientations, and a regrasp is for the
user's planner to add.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.planning.feasibility import can_hold
from pmk_cli.planning.goals.encode import Location, encode
from pmk_cli.planning.goals.places import EPS, Extent, free_spots, pack_inside
from pmk_cli.planning.goals.reading import Goal
from pmk_cli.planning.pddl import Problem
from pmk_cli.situation.geometry import Vec3
from pmk_cli.situation.relations import Box
from pmk_cli.world.model import World
from pmk_cli.world.objects import occupants, target

SPOTS = 2  # free spots per object that may have to make way


@dataclass
class GoalProblem:
    problem: Problem
    locations: dict[str, Location]
    boxes: dict[str, Box]
    goal: Goal
    reasons: list[str] = field(default_factory=list)  # why no plan can exist, found before planning
    read: list[object] = field(default_factory=list)  # the goal's items as read (a target scene's as made from it)
    matched: dict[str, str] = field(default_factory=dict)  # goal name -> the interchangeable object that takes its place
    extents: dict[str, Extent] = field(default_factory=dict)  # every box's, now


def build(world: World, goal: Goal, robot_name: str | None = None) -> GoalProblem:
    from pmk_cli.planning.goals.state import half_of
    from pmk_cli.planning.goals.wants import holds as want_holds
    from pmk_cli.planning.goals.wants import initial, wanted

    robot = world.robot(robot_name)
    state, sizes, symmetry = initial(world)
    wants = wanted(world, goal, state, sizes, symmetry)  # the goal's items, names checked, a target scene's made
    everything = dict(state.boxes)
    movable, containers = state.movable, state.containers
    furniture = {i: b for i, b in everything.items() if i not in movable}
    extent = dict(state.extents)
    half: dict[str, Vec3] = {i: tuple((h - lo) / 2 for lo, h in zip(e.lo, e.hi)) for i, e in extent.items()}  # type: ignore[misc]
    regions = {r.id: r for r in world.regions()}
    occupied = occupants(world)
    reasons = list(wants.reasons)
    mapping, read = wants.matched, wants.read
    rests = {o: (w.support, w.how, w.centre) for o, w in wants.wants.items() if w.centre is not None and w.support}
    locations: dict[str, Location] = {}
    goal_at: dict[str, str] = {}  # object -> its goal location id
    holds: set[str] = {o for o, w in wants.wants.items() if want_holds(w, state.boxes, state, symmetry.get(o, "box"), regions)}
    turned = {o: w.orientation for o, w in wants.wants.items() if w.orientation is not None and o not in holds}

    # ---- goal slots ----------------------------------------------------------------------
    inside_of: dict[str, list[str]] = {}
    for obj, w in sorted(wants.wants.items()):
        items = w.items
        region = next((i.target for i in items if i.kind == "region"), None)
        position = next((i for i in items if i.kind == "position"), None)
        on = next((i.target for i in items if i.kind == "on"), None)
        into = next((i.target for i in items if i.kind == "inside"), None)
        if obj in holds:
            continue
        if into and not (region or position):  # a position says where inside; a target scene's always does
            inside_of.setdefault(into, []).append(obj)
            continue
        if region:
            goal_at[obj] = region
            locations.setdefault(region, Location(region, "region", region=region, surface=regions[region].surface))
            continue
        if position:
            if obj not in rests:
                continue  # snap() said why
            support, how, centre = rests[obj]
            loc = Location(f"goal-{obj}", "goal", {obj: centre}, surface=support)
            if obj in turned:  # its box there is turned as the goal asks
                loc.turned[obj] = turned[obj]  # type: ignore[assignment]
                loc.halves[obj] = half_of(sizes[obj], turned[obj])  # type: ignore[arg-type]
            if support in movable:
                loc.kind = "stacked" if how == "on" else "inside"
                loc.base = (support, "")
                if support in rests:  # on the base's goal box: as from where the base stands now (shifted with it below)
                    moved = rests[support][2]
                    loc.poses[obj] = tuple(c - (m - n) for c, m, n in zip(centre, moved, everything[support].center))  # type: ignore[assignment]
            locations[loc.id] = loc
            goal_at[obj] = loc.id
            continue
        if on and on in furniture:
            spot = free_spots(extent[on], half[obj], [e for i, e in extent.items() if i not in (on, obj)], everything[obj].center, 1,
                              lambda p: any(a.reaches(p) for a in robot.arms))
            if not spot:
                reasons.append(f"{obj} on {on}: no free spot on {on}'s top that an arm of {robot.id} reaches")
                continue
            locations[f"goal-{obj}"] = Location(f"goal-{obj}", "goal", {obj: spot[0]}, surface=on)
            goal_at[obj] = f"goal-{obj}"
        elif on:
            locations[f"goal-{obj}"] = Location(f"goal-{obj}", "stacked", {}, base=(on, ""), surface=on)
            goal_at[obj] = f"goal-{obj}"
    for box, objs in sorted(inside_of.items()):
        packed = pack_inside(extent[box], [half[o] for o in objs])
        if packed is None:
            sizes = ", ".join(f"{o} {2 * half[o][0]:.2f} x {2 * half[o][1]:.2f} m" for o in objs)
            reasons.append(f"{', '.join(objs)} inside {box}: they do not fit side by side on its floor "
                           f"({extent[box].hi[0] - extent[box].lo[0]:.2f} x {extent[box].hi[1] - extent[box].lo[1]:.2f} m; {sizes}, "
                           f"with 0.01 m around each)")
            continue
        for obj, centre in zip(objs, packed):
            locations[f"goal-{obj}"] = Location(f"goal-{obj}", "inside", {obj: centre}, base=(box, ""), surface=box)
            goal_at[obj] = f"goal-{obj}"
    # a base that stands on (or in) what must go on it (plate1 on plate2, which is on plate1 now)
    # cannot stay: it gets a goal of its own, a free spot on the nearest surface an arm reaches
    for obj, lid in sorted(goal_at.items()):
        base = locations[lid].base[0] if locations[lid].base else None
        if base is None or base in goal_at or base in holds or not _rests_above(base, obj, extent, movable):
            continue
        others = [e for i, e in extent.items() if i != base]
        for surface in sorted(furniture, key=lambda s: _distance(extent[s], everything[base].center)):
            spot = free_spots(extent[surface], half[base], [e for e in others if e is not extent[surface]], everything[base].center, 1,
                              lambda p: any(a.reaches(p) for a in robot.arms))
            if spot:
                locations[f"goal-{base}"] = Location(f"goal-{base}", "goal", {base: spot[0]}, surface=surface)
                goal_at[base] = f"goal-{base}"
                break
        else:
            reasons.append(f"{obj} on {base}: {base} stands on {obj} and there is no free spot an arm of {robot.id} reaches to put it first")

    # ---- who is involved ------------------------------------------------------------------
    keep = set(goal.keep)
    relevant = set(goal_at) | {b for loc in locations.values() if loc.base for b in [loc.base[0]]}
    todo = list(relevant)
    while todo:
        obj = todo.pop()
        on_the_way = {o for r in world.tagged_regions(world.resolve(obj)) for o in occupied.get(r.id, [])}  # hand-overs
        for other in movable - relevant:
            if other in on_the_way or _blocks(other, obj, goal_at, locations, extent, half, occupied) or \
                    _on_top(other, obj, extent):
                relevant.add(other)
                todo.append(other)
    current = _current(world, everything, movable, extent, regions, occupied, relevant, containers)
    for obj in sorted(relevant):
        loc = current[obj]
        locations.setdefault(loc.id, loc)
        loc.poses.setdefault(obj, everything[obj].center)
    # stacked / inside goal slots stand where their base ends (its goal) or is (it stays)
    for loc in list(locations.values()):
        if loc.base and loc.base[1] == "":
            base = loc.base[0]
            under = goal_at.get(base, current[base].id if base in current else "")
            loc.base = (base, under)
            base_centre = locations[under].poses.get(base) if under in locations else everything[base].center
            if loc.kind == "stacked" and not loc.poses:
                obj = next(o for o, g in goal_at.items() if g == loc.id)
                top = base_centre[2] + half[base][2]  # type: ignore[index]
                loc.poses[obj] = (base_centre[0], base_centre[1], top + half[obj][2])  # type: ignore[index]
            elif base_centre is not None:
                dx, dy, dz = (base_centre[k] - everything[base].center[k] for k in range(3))
                loc.poses = {o: (p[0] + dx, p[1] + dy, p[2] + dz) for o, p in loc.poses.items()}
    # tagged regions as the way there (hand-overs), and free spots for what must make way
    for obj in sorted(relevant - keep):
        for region in world.tagged_regions(world.resolve(obj)):
            locations.setdefault(region.id, Location(region.id, "region", region=region.id, surface=region.surface))
    taken = [extent[i] for i in everything] + [Extent.at(p, half[o]) for loc in locations.values() for o, p in loc.poses.items()]
    taken += [Extent((r.min_x, r.min_y, r.z - 0.5), (r.max_x, r.max_y, r.z + 0.5)) for r in regions.values() if r.z is not None]
    for obj in sorted(relevant - keep - holds):
        arms = [a for a in robot.arms if can_hold(target(world, obj), a).feasible]
        if not arms:
            continue
        for surface in sorted(furniture, key=lambda s: _distance(extent[s], everything[obj].center))[:3]:
            others = [e for e in taken if e is not extent[surface]]  # its own top is where the spot rests
            for k, spot in enumerate(free_spots(extent[surface], half[obj], others, everything[obj].center, SPOTS,
                                                lambda p: any(a.reaches(p) for a in arms))):
                loc = Location(f"spot-{obj}-{surface}-{k + 1}", "spot", {obj: spot}, surface=surface)
                locations[loc.id] = loc
                taken.append(Extent.at(spot, half[obj]))
    problem = encode(world, robot, goal, relevant - keep, keep & relevant, locations, goal_at, current, everything, half,
                       regions, occupied, holds, extent)
    return GoalProblem(problem, locations, everything, goal, reasons, read, mapping, extent)


def _overlap_xy(a: Extent, b: Extent) -> bool:
    return all(min(a.hi[k], b.hi[k]) - max(a.lo[k], b.lo[k]) > EPS for k in (0, 1))


def _distance(ext: Extent, p: Vec3) -> float:
    cx, cy = (ext.lo[0] + ext.hi[0]) / 2, (ext.lo[1] + ext.hi[1]) / 2
    return (cx - p[0]) ** 2 + (cy - p[1]) ** 2


def _current(world, everything, movable, extent, regions, occupied, wanted: set[str], containers: set[str]) -> dict[str, Location]:
    """Where each ``wanted`` movable object (and what it rests on) stands now, as a location:
    the region it occupies, else one of its own (start-ID), stacked or inside when it rests on
    or in another movable object."""
    out = {}
    by_region = {o: r for r, objs in occupied.items() for o in objs}
    todo = sorted(wanted)
    while todo:
        obj = todo.pop()
        if obj in out:
            continue
        if obj in by_region and by_region[obj] in regions:
            r = by_region[obj]
            out[obj] = Location(r, "region", region=r, surface=regions[r].surface)
            continue
        near = [i for i, e in extent.items() if i != obj and _overlap_xy(extent[obj], e)]  # one pass over the boxes, then the few
        below = [i for i in near if abs(extent[obj].lo[2] - extent[i].hi[2]) <= EPS]
        loc = Location(f"start-{obj}", "start", surface=below[0] if below else None)
        for other in (i for i in near if i in movable):
            a, b = extent[obj], extent[other]
            within = a.footprint_within(b)
            if within and abs(a.lo[2] - b.hi[2]) <= EPS:
                loc.kind, loc.base = "stacked", (other, "")
            elif within and other in containers and min(a.hi[2], b.hi[2]) - max(a.lo[2], b.lo[2]) > EPS:
                loc.kind, loc.base = "inside", (other, "")
        out[obj] = loc
        if loc.base and loc.base[0] not in out:
            todo.append(loc.base[0])
    for obj, loc in out.items():  # where a base stands is its own current location
        if loc.base:
            loc.base = (loc.base[0], out[loc.base[0]].id)
    return out


def _blocks(other, obj, goal_at, locations, extent, half, occupied) -> bool:
    """Whether ``other`` stands where ``obj`` may go: its goal slot, or a region it may use."""
    loc = locations.get(goal_at.get(obj, ""))
    if loc is not None:
        if loc.region and other in occupied.get(loc.region, []):
            return True
        for o, p in loc.poses.items():
            if Extent.at(p, half[o]).overlaps(extent[other]):
                return True
    return False


def _rests_above(top: str, bottom: str, extent, movable) -> bool:
    """``top`` rests on or in ``bottom``, directly or on what does."""
    seen, todo = set(), [bottom]
    while todo:
        below = todo.pop()
        for other in movable - seen:
            if other != below and _on_top(other, below, extent):
                if other == top:
                    return True
                seen.add(other)
                todo.append(other)
    return False


def _on_top(other: str, obj: str, extent) -> bool:
    a, b = extent[other], extent[obj]
    return a.footprint_within(b) and (abs(a.lo[2] - b.hi[2]) <= EPS or min(a.hi[2], b.hi[2]) - max(a.lo[2], b.lo[2]) > EPS)
