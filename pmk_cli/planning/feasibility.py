"""Action feasibility (section 5.6, the Pickup predicate; ioc-lab.md's feasibility rules).

One check per action, registered in CHECKS; each decides one arm and says why not, with the
figures that decided it:

- pick: a grasp part no wider than the gripper's aperture, the object's mass (in its current
  state) within the arm's payload, nothing standing on it or inside it (what the PDDL problem
  calls (clear ?object): :func:`pmk_cli.world.objects.resting_on`), and the arm reaches it;
- push: a push region, friction x mass x g within the gripper's push force, and reach. What
  stands on it or is inside it does not make a push infeasible: it slides along (the box with
  the glass in it). The plan's push asks (clear ?object) all the same, since a plan does not
  move what rides along: a plan takes it off first, or does not push;
- place: the arm could hold the object (a grasp part that fits, the mass within its payload;
  it may have been handed over, so reaching the object is not asked) and one of the object's
  tagged placement regions is free (nothing else occupies it) and reached by the arm.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from pmk_cli.errors import UsageError
from pmk_cli.planning.reach import arm_reaches_object, arm_reaches_region, reach_chance
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import GRAVITY, Arm, World, fmt, metres
from pmk_cli.world.objects import Target, occupants, resting_on, target


@dataclass
class ArmCheck:
    arm: str
    feasible: bool
    reasons: list[str] = field(default_factory=list)
    grasps: list[dict[str, object]] = field(default_factory=list)  # pick, place: the parts that fit
    regions: list[str] = field(default_factory=list)  # place: free tagged regions the arm reaches
    force: float | None = None  # push: newtons needed to slide the object
    figures: list[str] = field(default_factory=list)  # what decided a yes, with its numbers ("1.62 N of the 5 N push force")

    def as_json(self) -> dict[str, object]:
        out: dict[str, object] = {"arm": self.arm, "feasible": self.feasible, "reasons": self.reasons}
        if self.grasps:
            out["grasps"] = self.grasps
        if self.regions:
            out["regions"] = self.regions
        if self.force is not None:
            out["force"] = self.force
        return out


def _grasp(obj: Target, arm: Arm, check: ArmCheck) -> None:
    if not obj.grasp:
        check.reasons.append(f"{obj.id} has no graspable part")
        return
    gripper = arm.gripper
    if gripper is None or gripper.max_aperture is None:
        check.reasons.append("no gripper with a known aperture")
        return
    low = gripper.min_aperture or 0.0
    for part in obj.grasp:
        if part.width is None:
            check.reasons.append(f"graspable part {part.label} has no width")
        elif part.width > gripper.max_aperture:
            check.reasons.append(f"graspable part {part.label} {fmt(part.width, 'm')} wider than the "
                                 f"{fmt(gripper.max_aperture, 'm')} aperture")
        elif part.width < low:
            check.reasons.append(f"graspable part {part.label} {fmt(part.width, 'm')} narrower than the "
                                 f"{fmt(low, 'm')} smallest opening")
        else:
            check.grasps.append({"part": part.label, "id": part.id, "width": part.width, "approach": part.approach})
            check.figures.append(f"{part.label} {fmt(part.width, 'm')} within the {fmt(gripper.max_aperture, 'm')} aperture")
    if check.grasps:  # one part that fits is enough: the others are not reasons
        check.reasons = [r for r in check.reasons if not r.startswith("graspable part")]


def _payload(obj: Target, arm: Arm, check: ArmCheck) -> None:
    if obj.mass is None:
        check.reasons.append(f"{obj.id} has no known mass")
    elif arm.payload is None:
        check.reasons.append("no known payload")
    elif obj.mass > arm.payload:
        check.reasons.append(f"mass {fmt(obj.mass, 'kg')} over the {fmt(arm.payload, 'kg')} payload")
    else:
        check.figures.append(f"{fmt(obj.mass, 'kg')} of the {fmt(arm.payload, 'kg')} payload")


def not_clear(world: World, term: str) -> list[str]:
    """What rests on an object or in it, as the reasons say it ("box03 stands on box02", "mug1
    is inside crate"); empty when it is clear."""
    name = t.local_name(term)
    return [f"{other} stands on {name}" if how == "on" else f"{other} is inside {name}" for other, how in resting_on(world, term)]


def _clear(world: World, obj: Target, check: ArmCheck) -> None:
    """Nothing rests on it or in it: a gripper closing on it would lift that too, or knock it over."""
    check.reasons.extend(not_clear(world, obj.term))


def _reach(world: World, obj: Target, arm: Arm, check: ArmCheck) -> None:
    why = arm_reaches_object(world, arm, obj.term)
    if why:
        check.reasons.append(why)


def can_hold(obj: Target, arm: Arm) -> ArmCheck:
    """Whether the arm could hold the object wherever it is: a part that fits, the mass within
    the payload. What the PDDL problem calls (graspable ?object ?arm)."""
    check = ArmCheck(arm.id, False)
    _grasp(obj, arm, check)
    _payload(obj, arm, check)
    check.feasible = not check.reasons
    return check


def can_push(obj: Target, arm: Arm) -> ArmCheck:
    """Whether the arm could slide the object: a push region, the force within the gripper's
    push force. What the PDDL problem calls (pushable ?object ?arm)."""
    check = ArmCheck(arm.id, False)
    gripper = arm.gripper
    if not obj.push:
        check.reasons.append(f"{obj.id} has no push region")
    if obj.friction is None or obj.mass is None or obj.carried is None:
        what = "friction" if obj.friction is None else "mass" if obj.mass is None else "mass of what rests on or in it"
        check.reasons.append(f"{obj.id} has no known {what}: the force to slide it is unknown")
    elif gripper is None or gripper.max_push_force is None:
        check.reasons.append("no gripper with a known push force")
    else:
        # what rests on it or in it slides along: its mass counts. Computed, not measured:
        # rounded far below any push force's precision (1.61865, not 1.6186500000000001)
        mass = obj.mass + obj.carried
        check.force = round(obj.friction * mass * GRAVITY, 9)
        load = f" + {fmt(obj.carried, 'kg')} on or in it" if obj.carried else ""
        check.figures.append(f"{check.force:.2f} N of the {fmt(gripper.max_push_force, 'N')} push force" + (f" ({fmt(obj.mass, 'kg')}{load})" if load else ""))
        if check.force > gripper.max_push_force:
            weighed = f"({fmt(obj.mass, 'kg')}{load})" if load else fmt(obj.mass, "kg")
            check.reasons.append(f"sliding it takes {check.force:.2f} N (friction {metres(obj.friction)} x {weighed} x {GRAVITY}), "
                                 f"over the {fmt(gripper.max_push_force, 'N')} push force")
    check.feasible = not check.reasons
    return check


def check_pick(world: World, obj: Target, arm: Arm) -> ArmCheck:
    check = can_hold(obj, arm)
    _clear(world, obj, check)
    _reach(world, obj, arm, check)
    check.feasible = not check.reasons
    return check


def check_push(world: World, obj: Target, arm: Arm) -> ArmCheck:
    check = can_push(obj, arm)
    _reach(world, obj, arm, check)
    check.feasible = not check.reasons
    return check


def check_place(world: World, obj: Target, arm: Arm) -> ArmCheck:
    check = can_hold(obj, arm)
    regions = world.tagged_regions(obj.term)
    if not regions:
        check.reasons.append(f"{obj.id} has no tagged placement region")
    occupied = occupants(world)
    why_not = []
    for region in regions:
        others = [o for o in occupied.get(region.id, []) if o != obj.id]
        unreached = arm_reaches_region(arm, region)
        if others:
            why_not.append(f"{region.id} occupied by {', '.join(others)}")
        elif unreached:
            why_not.append(f"{region.id} not reached")
        else:
            check.regions.append(region.id)
    if check.regions:
        check.figures.append(f"{arm.id} reaches free {', '.join(check.regions)}")
    if regions and not check.regions:
        check.reasons.append(f"no free tagged placement region it reaches ({'; '.join(why_not)})")
    check.feasible = not check.reasons
    return check


Check = Callable[[World, Target, Arm], ArmCheck]
CHECKS: dict[str, Check] = {"pick": check_pick, "push": check_push, "place": check_place}


def checked(world: World, action: str, obj: Target, arm: Arm) -> ArmCheck:
    """CHECKS[action] of one arm, kept while the knowledge base is open: a server is asked the
    same object again and again, and the check (its reasons and figures as text) is most of an
    answer's work. Shared, so read only."""
    return world.memo(("feasibility", action, obj.term, arm.term), lambda: CHECKS[action](world, obj, arm))


def _merge(checks: list[ArmCheck]) -> list[str]:
    """The reasons of the arms for which it is not feasible: a reason every arm has, once (the
    object's, or a limit all the arms share); the others prefixed with their arm."""
    failing = [c for c in checks if not c.feasible]
    if not failing:
        return []
    shared = [r for r in failing[0].reasons if len(failing) == len(checks) and all(r in c.reasons for c in failing)]
    out = list(shared)
    for c in failing:
        out.extend(r if r.startswith(c.arm) else f"{c.arm}: {r}" for r in c.reasons if r not in shared)
    return out


def _figures(checks: list[ArmCheck]) -> list[str]:
    """What decided it for the arms that can, once each (arms with the same gripper agree)."""
    seen: list[str] = []
    for c in checks:
        if c.feasible:
            seen.extend(f for f in c.figures if f not in seen)
    return seen


def chance_of(world: World, action: str, obj: Target, arm: Arm, prob) -> float:
    """The chance that the action is feasible given the object's pose uncertainty: what does
    not depend on where it is (its grasp, mass, what rests on it) decided at the mean, then the
    arm's chance of reaching it (a pick's, a push's; a place holds what it carries: 1 or 0)."""
    check = checked(world, action, obj, arm)
    reach_why = arm_reaches_object(world, arm, obj.term)
    if [r for r in check.reasons if r != reach_why]:
        return 0.0
    if action in ("pick", "push"):
        return reach_chance(world, arm, obj.term, prob)
    return 1.0 if check.feasible else 0.0


def feasible(path: KB, obj: str, action: str | None = None, robot: str | None = None,
             arm: str | None = None, prob=None) -> Result:
    """Each action's feasibility per arm, with every reason; with ``prob``, each arm's chance
    (uncertainty.md) and the action feasible for the arms at ``prob.min_prob`` or above."""
    if action is not None and action not in CHECKS:
        raise UsageError(f"unknown action '{action}'; choose one of {', '.join(CHECKS)}")
    with opened(path) as reader:
        world = World.of(reader)
        r = world.robot(robot)
        arms = [r.arm(arm)] if arm else list(r.arms)
        if not arms:
            raise UsageError(f"robot {r.id} has no arms in the knowledge base", hint="give it pmk:hasArm in an ontology file")
        thing = target(world, obj)
        actions = []
        for name in [action] if action else list(CHECKS):
            checks = [checked(world, name, thing, a) for a in arms]
            entry = {"action": name, "feasible": any(c.feasible for c in checks),
                     "arms": sorted(c.arm for c in checks if c.feasible), "reasons": _merge(checks),
                     "figures": _figures(checks), "checks": [c.as_json() for c in checks]}
            if prob is not None:
                chances = {a.id: chance_of(world, name, thing, a, prob) for a in arms}
                entry["probability"] = dict(sorted(chances.items()))
                entry["arms"] = sorted(a for a, p in chances.items() if p >= prob.min_prob)
                entry["feasible"] = bool(entry["arms"])
                entry["reasons"] = entry["reasons"] + [f"{a}: feasible with probability {p:.3g}, below --min-prob {prob.min_prob:g}"
                                                       for a, p in sorted(chances.items()) if 0 < p < prob.min_prob]
            actions.append(entry)
    data = {"object": thing.id, "robot": r.id, "actions": actions}
    rows = [[a["action"], "yes" if a["feasible"] else "no", a["arms"], "; ".join(a["reasons"]) or None,
             "; ".join(a["figures"]) or None] for a in actions]
    columns = ["action", "feasible", "arms", "reasons", "figures"]
    if prob is not None:
        columns.append("probability")
        rows = [[*row, "; ".join(f"{k} {v:g}" for k, v in a["probability"].items())] for row, a in zip(rows, actions)]
    table = Table(columns, rows, title=f"feasibility for {thing.id} ({r.id})")
    return Result(data, [table], answer=actions[0]["feasible"] if action else None)
