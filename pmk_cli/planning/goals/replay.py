"""A goal plan replayed on the boxes: every step checked, for the situation at that step, by the
functions the commands use (an arm reaches both ends: :meth:`Arm.reaches`; it can hold the
object: grasp width and payload, :func:`can_hold`; or push it: :func:`can_push`), the placed
box free (no other box overlaps it but its support; a pushed box, all along its way:
:func:`sweep.in_the_way`) and supported (resting on a top, or inside a container); then the
final situation, recomputed from the placed boxes with the relations `pmk query spatial`
uses, must satisfy every goal item. A failure is a bug in pmk, never an answer: the plan is
not printed."""

from __future__ import annotations

from dataclasses import dataclass, replace

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals.build import GoalProblem, Location
from pmk_cli.planning.goals.encode import place_in
from pmk_cli.planning.goals.places import EPS, Extent, half_size
from pmk_cli.planning.pddl import operators
from pmk_cli.situation.geometry import Vec3
from pmk_cli.situation.relations import relations
from pmk_cli.situation.sweep import in_the_way
from pmk_cli.world.model import World
from pmk_cli.world.objects import target

PLACES = ("place", "place-on", "put-in")


@dataclass
class Step:
    action: str
    arm: str
    object: str
    frm: str | None
    to: str | None
    position: Vec3 | None
    location: Location | None


def replay(world: World, gp: GoalProblem, raw: list[tuple[str, ...]]) -> tuple[list[Step], list[str]]:
    """The steps with their positions, and what is wrong (empty: the plan is sound)."""
    robot = world.robot(gp.problem.robot)
    names = gp.problem.names
    ops = {op.name: op.params for op in operators(world)}
    regions = {r.id: r for r in world.regions()}
    boxes = dict(gp.boxes)
    extents = dict(gp.extents)  # the boxes' corners, computed once: the slow part beside many objects
    shown = _shown_places(gp)
    where_now = {f[1]: f[2] for f in gp.problem.init if f[0] == "at"}
    wrong: list[str] = []
    steps: list[Step] = []
    for k, step in enumerate(raw, 1):
        bind = {p: names.get(v, v) for p, v in zip(ops[step[0]], step[1:])}
        arm, obj = robot.arm(bind["arm"]), bind["object"]
        here = boxes[obj].center
        thing = target(world, obj)
        if step[0] in ("pick", "pick-off", "push"):
            if not arm.reaches(here):
                wrong.append(f"step {k}: {arm.id} does not reach {obj} at {here}")
        if step[0] in ("pick", "pick-off") and not can_hold(thing, arm).feasible:
            wrong.append(f"step {k}: {arm.id} cannot hold {obj}")
        if step[0] in (*PLACES, "push"):
            space = bind["to"]
            loc, centre = _place(gp, regions, space, obj, boxes)
            if not arm.reaches(centre):
                wrong.append(f"step {k}: {arm.id} does not reach {centre} ({space})")
            if step[0] == "push" and not can_push(thing, arm).feasible:
                wrong.append(f"step {k}: {arm.id} cannot push {obj}")
            if step[0] == "push":  # the whole way, against the boxes as the earlier steps left them
                support = loc.surface if not loc.base else loc.base[0]
                through = in_the_way(boxes[obj], here, centre, list(boxes.values()), support)
                if through:
                    wrong.append(f"step {k}: the push of {obj} to {_point(centre)} would pass through {', '.join(through)}")
            moved = replace(boxes[obj], center=centre)
            mine = Extent.of(moved)
            support = loc.surface if not loc.base else loc.base[0]
            for other, ext in extents.items():
                if other not in (obj, support) and mine.overlaps(ext):
                    wrong.append(f"step {k}: {obj} at {_point(centre)} would overlap {other}")
            if support in boxes and not _supported(mine, extents[support], loc.kind):
                wrong.append(f"step {k}: {obj} at {_point(centre)} is not resting on or in {support}")
            boxes[obj], extents[obj] = moved, mine
            steps.append(Step(step[0], arm.id, obj, shown.get(where_now.get(obj, ""), where_now.get(obj)), shown.get(space, space),
                              centre, loc))
            where_now[obj] = space
        else:
            steps.append(Step(step[0], arm.id, obj, shown.get(where_now.get(obj, ""), where_now.get(obj)), None, None, None))
    wrong += _unmet(gp, boxes, regions)
    return steps, wrong


def _place(gp: GoalProblem, regions, space: str, obj: str, boxes) -> tuple[Location, Vec3]:
    found = place_in(gp.locations, gp.problem.notes["merged"], regions, space, obj, half_size(boxes[obj]))
    if found is None:
        raise KeyError(f"{obj} has no place in {space}")
    return found


def _supported(mine: Extent, support: Extent, kind: str) -> bool:
    within = mine.footprint_within(support, margin=EPS)
    if kind == "inside":
        return within and min(mine.hi[2], support.hi[2]) - max(mine.lo[2], support.lo[2]) > EPS
    return abs(mine.lo[2] - support.hi[2]) <= EPS and (within or _overlap_xy(mine, support))


def _overlap_xy(a: Extent, b: Extent) -> bool:
    return all(min(a.hi[k], b.hi[k]) - max(a.lo[k], b.lo[k]) > EPS for k in (0, 1))


def _unmet(gp: GoalProblem, boxes, regions) -> list[str]:
    involved = {i.object for i in gp.goal.items} | {i.target for i in gp.goal.items if i.kind in ("on", "inside")} | \
        {regions[i.target].surface for i in gp.goal.items if i.kind == "region"}
    facts = {(f.subject, f.relation, f.object) for f in relations([b for i, b in boxes.items() if i in involved])}
    out = []
    for item in gp.goal.items:
        obj = item.object
        if item.kind in ("on", "inside"):
            if (obj, item.kind, item.target) not in facts:
                out.append(f"the goal item {item.describe()} does not hold at the end")
        elif item.kind == "region":
            r = regions[item.target]
            e = Extent.of(boxes[obj])
            if (obj, "on", r.surface) not in facts or not (min(e.hi[0], r.max_x) - max(e.lo[0], r.min_x) > EPS and
                                                            min(e.hi[1], r.max_y) - max(e.lo[1], r.min_y) > EPS):
                out.append(f"the goal item {item.describe()} does not hold at the end")
        # snap() keeps a resting place within the tolerance
        elif item.position and max(abs(a - b) for a, b in zip(boxes[obj].center, item.position)) > item.tolerance + 1e-9:
            out.append(f"the goal item {item.describe()} does not hold at the end ({obj} at {_point(boxes[obj].center)})")
    return out


def _shown_places(gp: GoalProblem) -> dict[str, str]:
    """A space as people say it: its region, else what it rests on or in."""
    merged = gp.problem.notes["merged"]
    out: dict[str, str] = {}
    for lid, loc in sorted(gp.locations.items(), key=lambda kv: (kv[1].kind != "region", kv[0])):
        space = merged[lid]
        if space in out:
            continue
        out[space] = loc.region or (loc.base[0] if loc.base else loc.surface) or space
    return out


def _point(p: Vec3) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in p) + ")"
