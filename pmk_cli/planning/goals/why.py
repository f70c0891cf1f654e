"""Why a goal has no plan: what the checks before planning found, else per goal item the
figure that blocks it (a grasp width against the gripper's aperture, an arm that reaches
neither end, a place taken by a kept or immovable object), from the problem's own facts."""

from __future__ import annotations

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals.build import GoalProblem
from pmk_cli.planning.pddl import operators
from pmk_cli.world.model import World
from pmk_cli.world.objects import target


def describe_operators(world: World) -> list[str]:
    return [op.name for op in operators(world)]


def reason_none(world: World, gp: GoalProblem) -> list[str]:
    """Why no plan: what the checks before planning found, else per goal item what is missing."""
    if gp.reasons:
        return gp.reasons
    problem, robot = gp.problem, world.robot(gp.problem.robot)
    facts = set(problem.init)
    out = []
    for item in gp.goal.items:
        obj = item.object
        if item.object in gp.goal.keep:
            continue
        thing = target(world, obj)
        holds = [can_hold(thing, a) for a in robot.arms]
        if not any(h.feasible for h in holds):
            widths = [g.width for g in thing.grasp if g.width is not None]
            apertures = [a.gripper.max_aperture for a in robot.arms if a.gripper and a.gripper.max_aperture is not None]
            if widths and apertures and min(widths) > max(apertures):
                out.append(f"{item.describe()}: {obj} ({min(widths):.2f} m wide) fits no gripper of {robot.id} "
                           f"(max {max(apertures):.2f} m)")
            else:
                why = "; ".join(dict.fromkeys(r for h in holds for r in h.reasons))
                out.append(f"{item.describe()}: {obj} can be held by no arm of {robot.id} ({why})")
            # it may still be pushed: then what is in the way of its pushes from where it is is a reason too
            now = next((f[2] for f in facts if f[0] == "at" and f[1] == obj), None)
            out.extend(f"{item.describe()}: {p.why()}" for p in problem.notes.get("pushes", [])  # type: ignore[union-attr]
                       if p.object == obj and p.frm == now and not p.free)
            continue
        at = next((f[2] for f in facts if f[0] == "at" and f[1] == obj), None)
        goal_loc = next((g[2] for g in problem.goal if g[1] == obj), None)
        if at and not any(f[0] == "reaches" and f[2] == at and ("graspable", obj, f[1]) in facts for f in facts):
            out.append(f"{item.describe()}: no arm of {robot.id} that can hold {obj} reaches it where it is")
        elif goal_loc and not any(f[0] == "reaches" and f[2] == goal_loc and ("graspable", obj, f[1]) in facts for f in facts):
            out.append(f"{item.describe()}: no arm of {robot.id} that can hold {obj} reaches {goal_loc}")
        elif goal_loc and ("free", goal_loc) not in facts:
            there = sorted(f[1] for f in facts if f[0] == "at" and f[2] == goal_loc and f[1] != obj)
            for other in there:
                if other in gp.goal.keep:
                    out.append(f"{item.describe()}: the place is taken by {other}, which the goal keeps where it is (keep:)")
                elif not any(("graspable", other, a.id) in facts or ("pushable", other, a.id) in facts for a in robot.arms):
                    why = "; ".join(dict.fromkeys(r for a in robot.arms for c in (can_hold(target(world, other), a),
                                                                                     can_push(target(world, other), a)) for r in c.reasons))
                    out.append(f"{item.describe()}: the place is taken by {other}, which can be neither picked nor pushed ({why})")
            if not there:
                out.append(f"{item.describe()}: the place is taken by an object outside the goal's reach (an obstacle that stays)")
    if not out:  # a push that something is in the way of may be why: say so first
        out.extend(p.why() for p in problem.notes.get("pushes", []) if not p.free)  # type: ignore[union-attr]
        out.append(f"no sequence of {', '.join(describe_operators(world))} reaches every goal item from the current situation")
    return out
