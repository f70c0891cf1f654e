"""Arm reachability (section 5.8): robot-reachability-grasping(Artifact, ?reachableArm) and
robot-reachability-placement(Arm, ?PlacementTargetRgn).

An arm reaches an object when the object's box centre lies in one of the arm's reachability
areas (pmk:reaches), edges included (ioc-lab.md), or in its reach map (pmk:reachMap: the
voxels its kinematics reach, pmk_cli.kinematics.reachmap); it reaches a placement region when
the region's centre, at the height of its surface's top, does. Both are decided by
:meth:`Arm.reaches`, the one place.
"""

from __future__ import annotations

from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import Arm, Region, World, metres


def point(p) -> str:
    return "(" + ", ".join(metres(v) for v in p) + ")"


def arm_reaches_object(world: World, arm: Arm, term: str) -> str | None:
    """None when the arm reaches the object, else why not (with the figures). Kept while the
    knowledge base is open: reach and every feasibility check ask it of the same arm and object."""
    return world.memo(("arm reaches object", arm.term, term), lambda: _arm_reaches_object(world, arm, term))


def _arm_reaches_object(world: World, arm: Arm, term: str) -> str | None:
    centre = world.centre(term)
    name = t.local_name(term)
    if centre is None:
        return f"{name} has no pose in the knowledge base: assert it in a scene"
    if arm.reaches(centre):
        return None
    if arm.reach_map is not None and not arm.areas:
        m = arm.reach_map
        return (f"{arm.id} does not reach {name}: its centre {point(centre)} is outside its reach map ({m.source}, "
                f"{m.resolution * 100:g} cm voxels), {m.distance(centre):.2f} m from the arm's base")
    inside = sorted({a.id for r in world.robots(None) for other in r.arms for a in other.areas if a.contains(centre)})
    where = f"in area {', '.join(inside)}" if inside else "in no reachability area"
    return (f"{arm.id} does not reach {name}: its centre {point(centre)} is {where}; "
            f"the arm works in {', '.join(a.id for a in arm.areas) or 'no area'}")


def arm_reaches_region(arm: Arm, region: Region) -> str | None:
    centre = region.centre
    if centre is None:
        return f"{region.id}'s surface {region.surface or '?'} has no pose and size: its height is unknown"
    if arm.reaches(centre):
        return None
    beyond = f", outside its reach map, {arm.reach_map.distance(centre):.2f} m from its base" if arm.reach_map else ""
    return f"{arm.id} does not reach {region.id} (centre {point(centre)}{beyond})"


def reach_object(path: KB, obj: str, robot: str | None = None, prob=None) -> Result:
    """The arms that reach an object; with ``prob`` (a situation.query.Chance), each arm's chance
    of reaching it given its pose's uncertainty, and the arms reaching it with at least
    ``prob.min_prob`` (uncertainty.md)."""
    with opened(path) as reader:
        world = World.of(reader)
        term = world.object_term(obj)
        centre = world.centre(term)
        if centre is None:
            raise NotFoundError(f"{obj} has no pose in the knowledge base",
                                hint=f"assert a scene that gives {obj} a pose, e.g. `pmk assert scene.yaml`")
        rows = []
        robots = world.robots(robot)  # kept while the KB is open (a server asks again and again)
        if not robots:
            world.robot(None)  # no robot: the error that says how to describe one (as `feasible` says it)
        for r in robots:
            for arm in r.arms:  # the same decision as the PDDL problem's and feasibility's
                rows.append((arm.id, r.id, arm_reaches_object(world, arm, term) is None, arm.reaches(centre)))
        chances = _chances(world, term, prob) if prob is not None else None
    if chances is None:
        arms = sorted(a for a, _r, ok, _areas in rows if ok)
    else:
        arms = sorted(a for a, _r, _ok, _areas in rows if chances[a] >= prob.min_prob)
    data = {"object": t.local_name(term), "arms": arms, "position": list(centre)}
    columns, cells = ["arm", "robot", "reaches", "areas"], [[a, r, "yes" if ok else "no", list(areas)] for a, r, ok, areas in sorted(rows)]
    if chances is not None:
        data["probability"] = {a: chances[a] for a, *_rest in sorted(rows)}
        columns.append("probability")
        cells = [[*row, chances[row[0]]] for row in cells]
    table = Table(columns, cells, title=f"arms reaching {t.local_name(term)} at {point(centre)}")
    return Result(data, [table])


def _chances(world: World, term: str, prob) -> dict[str, float]:
    """Each arm's chance of reaching the object."""
    why = prob.problem()
    if why:
        raise UsageError(why)
    return {arm.id: reach_chance(world, arm, term, prob) for r in world.robots(None) for arm in r.arms}


def reach_chance(world: World, arm: Arm, term: str, prob) -> float:
    """The chance that ``arm`` reaches the object given its pose's uncertainty: the share of
    its drawn centres the arm reaches (1 or 0 for a certain pose: the answer at the mean).
    `reach --prob`, the PDDL problem's reaches facts at --min-prob and the plan's reasons ask
    it here, of draws made once per object while the knowledge base is open."""
    from pmk_cli.situation.likely import centres, covariances

    known = world.memo("covariances", lambda: covariances(world.view.store))  # read once, not once per object
    drawn = world.memo(("drawn centres", term, prob.samples, prob.seed),
                       lambda: centres(known.get(term), world.centre(term), prob.samples, prob.seed))
    if drawn is None:
        return 1.0 if arm_reaches_object(world, arm, term) is None else 0.0
    return round(sum(1 for c in drawn if arm.reaches(c)) / len(drawn), 4)


def reach_placement(path: KB, arm_name: str) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        arm = world.arm(arm_name)
        regions = world.regions()
        rows = [(r.id, r.surface, arm_reaches_region(arm, r) is None) for r in regions]
    reached = sorted(r for r, _s, ok in rows if ok)
    data = {"arm": arm.id, "regions": reached}
    table = Table(["region", "surface", "reached"], [[r, s, "yes" if ok else "no"] for r, s, ok in rows],
                  title=f"placement regions {arm.id} reaches")
    return Result(data, [table])
