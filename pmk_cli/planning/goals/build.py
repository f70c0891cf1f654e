"""`pmk plan --goal FILE`: from the knowledge base's situation to a goal (docs/goals.md).

The goal becomes a PDDL problem of the ontology's own domain (pick, place, push, place-on,
pick-off, put-in): every object the goal or the way to it involves, at a location (a placement
region, where it stands now, its goal slot, a free spot pmk chose on a reachable surface);
locations whose boxes would overlap are one location, so two objects never share a space; what
stands on an object moves first (clear), an object goes on another only where that one
stands. Everything else in the knowledge base stays out of the problem, as an obstacle for
the free spots. The planner's plan is replayed twice: against the domain (:func:`pddl.simulate`)
and on the boxes, each step checked by the functions the commands use (reach, grasp,
payload, push force) and for freedom and support, and the final situation recomputed from the
placed boxes must satisfy every goal item (:mod:`replay`). The problem's facts are stated by
:mod:`encode`; why there is no plan, by :mod:`why`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.errors import InputError, NotFoundError, PmkError, UsageError
from pmk_cli.errors import Problem as Trouble
from pmk_cli.planning.feasibility import can_hold
from pmk_cli.planning.goals.encode import Location, encode
from pmk_cli.planning.goals.matching import Stranger, match, renamed, stand_ins
from pmk_cli.planning.goals.places import EPS, Extent, free_spots, pack_inside, resting_support
from pmk_cli.planning.goals.reading import Goal, Item
from pmk_cli.planning.pddl import MOVABLE, Problem
from pmk_cli.situation.geometry import Vec3
from pmk_cli.situation.layout import boxes, frame_pose
from pmk_cli.situation.relations import Box, relations
from pmk_cli.storage import terms as t
from pmk_cli.world.model import World
from pmk_cli.world.objects import occupants, target

CONTAINER = t.pmk("Container")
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


def _names(world: World, goal: Goal, items: list[Item]) -> None:
    """Every name the goal uses is known, and each is what the item needs; every problem at
    once, with its line, exit 2 otherwise."""
    problems: list[Trouble] = []

    def check(item: Item | None, where: str, line: int | None, ask) -> None:
        try:
            ask()
        except PmkError as exc:
            problems.append(Trouble(goal.file, f"line {line}" if line else "", where, exc.message + (f" ({exc.hint})" if exc.hint else "")))

    def region(item: Item) -> None:
        if world.region(world.resolve(item.target, "region")) is None:  # type: ignore[arg-type]
            raise UsageError(f"'{item.target}' is not a placement region", hint="`pmk list regions` lists them")

    for item in items:
        check(item, item.where, item.line, lambda: world.object_term(item.object))
        if item.kind == "region":
            check(item, item.where, item.line, lambda: region(item))
        elif item.kind in ("on", "inside"):
            check(item, item.where, item.line, lambda: world.resolve(item.target, "object"))  # type: ignore[arg-type]
    for k, ident in enumerate(goal.keep):
        check(None, f"keep[{k}]", (goal.keep_lines + [None] * len(goal.keep))[k], lambda: world.object_term(ident))
    if problems:
        raise InputError(problems, hint="names are the knowledge base's: `pmk list objects`, `pmk list regions`")


def snap(items: list[Item], extent: dict[str, Extent], half: dict[str, Vec3], containers: set[str]) \
        -> tuple[dict[str, tuple[str, str, Vec3]], list[str]]:
    """Each position item's resting place (support, "on"|"inside", centre), lowest first, so
    that a position on another goal position rests on that one's box there; and why an item
    has none. An object with a position goal supports nothing where it stands now."""
    positions = sorted((i for i in items if i.kind == "position" and i.object in half),
                       key=lambda i: i.position[2] - half[i.object][2])  # type: ignore[index]
    supports = {k: e for k, e in extent.items() if k not in {i.object for i in positions}}
    out, reasons = {}, []
    for item in positions:
        rest = resting_support(item.position, half[item.object], supports, item.tolerance, containers)  # type: ignore[arg-type]
        if rest is None:
            x, y, z = item.position  # type: ignore[misc]
            near = resting_support(item.position, half[item.object], supports, 10.0, containers)  # type: ignore[arg-type]
            where = f"; the nearest resting place is on {near[0]} at z = {near[2][2]:.3f}, beyond the tolerance of {item.tolerance:g} m" \
                if near else "; nothing is under it"
            reasons.append(f"{item.describe()}: nothing to rest on there ({item.object}'s box would float at ({x:.2f}, {y:.2f}, {z:.2f}){where})")
            continue
        out[item.object] = rest
        supports[item.object] = Extent.at(rest[2], half[item.object])
    return out, reasons


def scene_items(world: World, goal: Goal, furniture: dict[str, Box], everything: dict[str, Box], extent, half, containers) \
        -> tuple[list[Item], dict[str, str], list[object]]:
    """A target scene's goal: each object's box centre (in the world frame), and the scene's
    on and inside relations among its objects and the furniture (docs/goals.md); with the
    interchangeable objects matched to the positions first, so that the relations follow, and
    the relations read on the boxes at their resting places (where the plan puts them), not
    on the millimetres a simulator left them floating."""
    sc = goal.scene
    assert sc is not None
    pose = frame_pose(world.view, sc.frame)
    if pose is False:
        raise UsageError(f"unknown frame '{sc.frame}' in the target scene", hint="use 'world' or a sensor's id")
    from pmk_cli.situation.geometry import compose

    items, target_boxes, names, strangers, problems = [], [], [], [], []
    for o, item in zip(sc.objects, goal.items):
        centre, q = compose(pose, (o.position, o.orientation)) if pose else (o.position, o.orientation)
        try:
            term = world.object_term(o.id)
        except NotFoundError as exc:
            if goal.match == "class" and o.cls:  # a simulator's name: one of the KB's objects of its class stands in
                strangers.append(Stranger(o.id, o.cls, centre, q, o.size, item.where))
                continue
            problems.append(Trouble(goal.file, item.where, "id", f"{exc.message}; a name the KB does not know needs `class:` "
                                                                   "to be matched to one of its objects (with --match class)"))
            continue
        items.append(Item("position", o.id, position=centre, tolerance=item.tolerance, where=item.where))
        target_boxes.append(Box(o.id, centre, o.size or world.view.size(term), q))  # type: ignore[arg-type]
        names.append(o.id)
    stand, troubles = stand_ins(world, strangers, set(names), everything, goal.keep)
    for s in (s for s in strangers if s.name in stand):
        items.append(Item("position", stand[s.name], position=s.centre, tolerance=goal.items[0].tolerance, where=s.where))
        target_boxes.append(Box(stand[s.name], s.centre, s.size or everything[stand[s.name]].size, s.orientation))
        names.append(s.name)
    problems += [Trouble(goal.file, where, "class", message) for where, message in troubles]
    if problems:
        raise InputError(problems, hint="the target scene's objects are the knowledge base's (`pmk list objects`), or of its classes")
    mapping = match(world, items, everything, goal.keep, scene=True) if goal.match == "class" else {}
    read = [{**i.text(), "object": n} for i, n in zip(items, names)]  # type: ignore[dict-item]
    items = renamed(items, mapping)
    mapping = {n: i.object for n, i in zip(names, items) if n != i.object}  # the scene's name -> the object at its place
    rest, _ = snap(items, extent, half, containers)  # the reasons come again from build()
    target_boxes = [Box(i.object, rest[i.object][2] if i.object in rest else b.center, b.size, b.orientation)
                    for i, b in zip(items, target_boxes)]  # one per position item, in its order
    listed = {b.id for b in target_boxes}
    for fact in relations(target_boxes + [b for b in furniture.values() if b.id not in listed]):
        if fact.relation in ("on", "inside") and fact.subject in listed:
            items.append(Item(fact.relation, fact.subject, fact.object, where="the target scene"))
    named = {o: n for n, o in mapping.items()}  # the relations as the scene names its objects
    read += [[named.get(i.object, i.object), i.kind, named.get(i.target, i.target)] for i in items if i.kind in ("on", "inside")]
    return items, mapping, read


def build(world: World, goal: Goal, robot_name: str | None = None) -> GoalProblem:
    robot = world.robot(robot_name)
    _names(world, goal, [] if goal.scene is not None else goal.items)  # a target scene's own: scene_items()
    everything = {b.id: b for b in boxes(world.store)}
    members = {cls: {s for _, s in world.store.subjects(t.TYPE, cls)} for cls in (MOVABLE, CONTAINER)}  # one query each, not one per box
    movable = {i for i in everything if world.resolve(i) in members[MOVABLE]}
    furniture = {i: b for i, b in everything.items() if i not in movable}
    extent = {i: Extent.of(b) for i, b in everything.items()}
    half: dict[str, Vec3] = {i: tuple((h - lo) / 2 for lo, h in zip(e.lo, e.hi)) for i, e in extent.items()}  # type: ignore[misc]
    containers = {i for i in everything if world.resolve(i) in members[CONTAINER]}
    mapping: dict[str, str] = {}
    read = [i.text() for i in goal.items]
    if goal.scene is not None:
        goal.items, mapping, read = scene_items(world, goal, furniture, everything, extent, half, containers)
    elif goal.match == "class":
        mapping = match(world, goal.items, everything, goal.keep, scene=False)
        goal.items = renamed(goal.items, mapping)
    missing = sorted({i.object for i in goal.items} - set(everything))
    if missing:
        raise NotFoundError(f"{', '.join(missing)} has no pose and size in the knowledge base: the goal cannot place it",
                            hint="assert a scene that puts it somewhere first")
    regions = {r.id: r for r in world.regions()}
    occupied = occupants(world)
    rests, reasons = snap(goal.items, extent, half, containers)
    locations: dict[str, Location] = {}
    goal_at: dict[str, str] = {}  # object -> its goal location id
    holds: set[str] = set()

    # ---- goal slots ----------------------------------------------------------------------
    want: dict[str, list[Item]] = {}
    for item in goal.items:
        want.setdefault(item.object, []).append(item)
    inside_of: dict[str, list[str]] = {}
    for obj, items in sorted(want.items()):
        region = next((i.target for i in items if i.kind == "region"), None)
        position = next((i for i in items if i.kind == "position"), None)
        on = next((i.target for i in items if i.kind == "on"), None)
        into = next((i.target for i in items if i.kind == "inside"), None)
        if _holds(obj, items, everything, regions, occupied):
            holds.add(obj)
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


def _holds(obj: str, items: list[Item], everything: dict[str, Box], regions, occupied) -> bool:
    """Every item about ``obj`` holds already (then it is left where it is)."""
    for item in items:
        if item.kind == "region":
            if obj not in occupied.get(item.target, []):
                return False
        elif item.kind == "position":
            if max(abs(a - b) for a, b in zip(everything[obj].center, item.position)) > item.tolerance:  # type: ignore[arg-type]
                return False
        else:
            facts = {(f.subject, f.relation, f.object) for f in relations([everything[obj], everything[item.target]])}
            if (obj, item.kind, item.target) not in facts:
                return False
    return True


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
