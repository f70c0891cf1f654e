"""A goal plan replayed on the boxes, step by step, by the functions the commands use: the arm
reaches the object and the place (:meth:`Arm.reaches`), can hold it (:func:`can_hold`: grasp
width and payload) or push it (:func:`can_push`); nothing rests on or in what is picked; the
grasp turns the object only as a parallel gripper can (:func:`orient.keeps`); every placed box
is free (no other box overlaps it but its support, and what overlaps it in the goal itself)
and supported (resting on a top, or inside a container); a push's path is free; no arm holds
anything at the end; and every goal item holds on the final boxes. A failure is a bug in pmk,
never an answer: the plan is not printed. (The tests check plans again with a checker of their
own that shares none of this code.)"""

from __future__ import annotations

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals import orient
from pmk_cli.planning.goals.search import Step
from pmk_cli.planning.goals.state import State, supported
from pmk_cli.planning.goals.wants import Want, holds
from pmk_cli.situation.sweep import in_the_way
from pmk_cli.world.model import Robot, World
from pmk_cli.world.objects import target

PICKS = ("pick", "pick-off")
PLACES = ("place", "place-on", "put-in")


def replay(world: World, robot: Robot, start: State, wants: dict[str, Want], steps: list[Step], symmetry: dict[str, str],
           regions: dict) -> list[str]:
    """What is wrong with the plan (empty: it is sound and reaches the goal)."""
    state = start.copy()
    held: dict[str, tuple[str, orient.Grip, object]] = {}  # arm -> (object, grip, orientation at the pick)
    wrong: list[str] = []
    for k, s in enumerate(steps, 1):
        arm = robot.arm(s.arm)
        thing = target(world, s.object)
        box = state.boxes[s.object]
        if s.action in PICKS:
            if arm.id in held:
                wrong.append(f"step {k}: {arm.id} already holds {held[arm.id][0]}")
            if not arm.reaches(box.center):
                wrong.append(f"step {k}: {arm.id} does not reach {s.object} at {box.center}")
            if not can_hold(thing, arm).feasible:
                wrong.append(f"step {k}: {arm.id} cannot hold {s.object}")
            if state.riders(s.object):
                wrong.append(f"step {k}: {', '.join(state.riders(s.object))} rests on or in {s.object}")
            if s.grip is None or (arm.gripper and arm.gripper.max_aperture is not None and (s.grip.width or 0) > arm.gripper.max_aperture):
                wrong.append(f"step {k}: no grasp of {s.object} within {arm.id}'s gripper")
            elif not orient.usable(s.grip, box.orientation):
                wrong.append(f"step {k}: {s.object}'s {orient.AXES[s.grip.axis]} points up: the fingers cannot close along it")
            else:
                held[arm.id] = (s.object, s.grip, box.orientation)
            continue
        assert s.position is not None and s.orientation is not None
        mine = state.at(s.object, s.position, s.orientation)
        if s.action in PLACES:
            obj, grip, before = held.pop(arm.id, (None, None, None))
            if obj != s.object:
                wrong.append(f"step {k}: {arm.id} does not hold {s.object}")
            elif not orient.keeps(before, s.orientation, grip.axis):  # type: ignore[union-attr, arg-type]
                wrong.append(f"step {k}: a grasp closing along {s.object}'s {orient.AXES[grip.axis]} cannot turn it so")  # type: ignore[union-attr]
        elif s.action == "push":
            if not can_push(thing, arm).feasible:
                wrong.append(f"step {k}: {arm.id} cannot push {s.object}")
            if not arm.reaches(box.center):
                wrong.append(f"step {k}: {arm.id} does not reach {s.object} at {box.center}")
            under = state.support(s.object)
            blocked = in_the_way(box, box.center, s.position, list(state.boxes.values()), under[0] if under else None)
            if blocked:
                wrong.append(f"step {k}: the push of {s.object} passes through {', '.join(blocked)}")
        if not arm.reaches(s.position):
            wrong.append(f"step {k}: {arm.id} does not reach {s.position}")
        state.move(s.object, s.position, s.orientation)
        under = state.support(s.object)
        if under is None or not supported(mine, state.extents[under[0]], under[1]):
            wrong.append(f"step {k}: {s.object} at {_point(s.position)} rests on nothing")
        for other in state.overlapping(mine, {s.object, under[0] if under else ""}):
            wrong.append(f"step {k}: {s.object} at {_point(s.position)} would overlap {other}")
    if held:
        wrong.append(f"at the end {', '.join(f'{a} holds {o}' for a, (o, _g, _q) in held.items())}")
    for obj, w in wants.items():
        if not holds(w, state.boxes, state, symmetry.get(obj, "box"), regions):
            wrong.append(f"the goal item {w.describe()} does not hold at the end ({obj} at {_point(state.boxes[obj].center)})")
    return wrong


def _point(p) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in p) + ")"

