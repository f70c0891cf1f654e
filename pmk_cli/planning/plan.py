"""`pmk plan TASK OBJ --to REGION`: the PDDL problem of the current situation, solved by a real
planner, checked step by step against the domain, and each step enriched from the knowledge
base (grasp part and approach of a pick, the surface of a place, the push region and forces of
a push). When there is no plan, say why in the user's terms: which object blocks, and why it
can be neither picked nor pushed.
"""

from __future__ import annotations

import time

from pmk_cli.errors import InternalError, UsageError
from pmk_cli.planning.feasibility import can_hold, can_push, not_clear
from pmk_cli.planning.goals.reading import Goal
from pmk_cli.planning.pddl import (
    Problem,
    build_problem,
    domain_text,
    operators,
    simulate,
)
from pmk_cli.planning.planners import PLANNERS, CutOff, within
from pmk_cli.planning.pushes import PATH_FREE, PushPath

DEFAULT_TIMEOUT = 60.0  # s: a goal search that runs longer is cut off, and says so
from pmk_cli.results import Result, Table, Vector
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import Robot, World, metres
from pmk_cli.world.objects import target

OPTIMAL_UP_TO = 3  # objects in a goal problem that pyperplan plans optimally (A*); more: greedy with h_FF


def _steps(world: World, problem: Problem, raw: list[tuple[str, ...]], ops) -> list[dict[str, object]]:
    params = {op.name: op.params for op in ops}
    robot = world.robot(problem.robot)
    held_from: dict[str, str] = {}
    out = []
    for step in raw:
        bind = {p: problem.names.get(v, v) for p, v in zip(params[step[0]], step[1:])}
        arm = robot.arm(bind["arm"]) if "arm" in bind else None
        obj = target(world, bind["object"]) if "object" in bind else None
        entry: dict[str, object] = {"action": step[0], "arm": bind.get("arm"), "object": bind.get("object"),
                                    "from": problem.place(bind.get("from")), "to": bind.get("to"),
                                    "pddl": f"({' '.join(step)})"}
        if step[0] == "pick" and obj and arm:
            held_from[obj.id] = str(problem.place(bind.get("from")))
            grasps = can_hold(obj, arm).grasps
            if grasps:
                entry["grasp"] = grasps[0]
        elif step[0] == "place" and obj:
            entry["from"] = held_from.pop(obj.id, None)
            region = world.region(world.resolve(str(bind["to"])))
            entry["surface"] = region.surface if region else None
        elif step[0] == "push" and obj and arm:
            check = can_push(obj, arm)
            entry["push"] = {"regions": [r.label for r in obj.push], "friction": obj.friction, "mass": obj.mass,
                             "force": check.force,
                             "max_force": arm.gripper.max_push_force if arm.gripper else None,
                             "path": "free"}  # the problem offers only pushes whose whole way is free (pushes.push_paths)
        out.append(entry)
    return out


def _blocked(world: World, robot: Robot, blocker: str) -> str | None:
    """Why ``blocker`` cannot be moved by any arm of the robot; None when some arm can. What
    rests on it or in it comes first: a task plan moves one object, never what it carries (the
    problem's (clear ?o)), so that is why, whatever its grasps allow."""
    on_it = not_clear(world, world.resolve(blocker))
    if on_it:
        return f"cannot be moved while {' and '.join(on_it)} (a task plan moves one object alone; `pmk plan --goal` moves what is on top first)"
    thing = target(world, blocker)
    holds = [can_hold(thing, a) for a in robot.arms]
    pushes = [can_push(thing, a) for a in robot.arms]
    if any(c.feasible for c in holds + pushes):
        return None

    def why(checks) -> str:
        seen: list[str] = []
        for c in checks:
            seen.extend(r for r in c.reasons if r not in seen)
        return "; ".join(seen)

    return f"can be neither picked ({why(holds)}) nor pushed ({why(pushes)})"


def _nowhere(world: World, problem: Problem, robot: Robot, blocker: str) -> str | None:
    """Why ``blocker``, which some arm can move, still cannot leave where it stands in one
    step, from the problem's own facts (so the reason agrees with the planner); None when it can.
    A blocker the problem leaves out is not a MovableObject: that is the reason, whatever its
    tagged regions (the problem has facts of its movables only)."""
    if blocker not in problem.objects.get("movable", []):
        classes = world.view.asserted_types(world.resolve(blocker))
        said = f" (a {', '.join(sorted(map(t.local_name, classes)))})" if classes else ""
        return (f"is not a MovableObject{said}: a plan moves movable objects only; give its class the parent "
                "MovableObject (or [Container, MovableObject]) in the lab file (docs/lab-format.md)")
    facts = set(problem.init)
    at = next((f[2] for f in problem.init if f[0] == "at" and f[1] == blocker), None)
    arms = [a.id for a in robot.arms]
    tagged = sorted(f[2] for f in problem.init if f[0] == "tagged" and f[1] == blocker)
    if not tagged:
        return "has nowhere to go: no placement region is tagged for it (a lab gives them with the object's `regions:` or its class's `placement:`; an ontology with pmk:hasPlacementRegion)"
    here = [a for a in arms if ("reaches", a, at) in facts]
    if not here:
        return f"is out of reach of every arm of {robot.id} where it stands ({problem.place(at)})"
    pickers = [a for a in here if ("graspable", blocker, a) in facts]
    pushers = [a for a in here if ("pushable", blocker, a) in facts]
    occupied = problem.notes.get("occupied_by", {})
    why = []
    for region in tagged:
        if region == at:
            why.append(f"{region} (where it is)")
        elif ("free", region) not in facts:
            why.append(f"{region} (occupied by {', '.join(occupied.get(region, [])) or 'something'})")  # type: ignore[union-attr]
        elif any(("reaches", a, region) in facts for a in pickers) or \
                any(("reaches", a, region) in facts and _push_offered(problem, blocker, at, region) for a in pushers):
            return None
        elif pickers:
            why.append(f"{region} (free, but no arm that can pick it up reaches {region})")
        elif (path := _path(problem, blocker, at, region)) is not None and not path.free:  # beside it, but the way is not free
            why.append(f"{region} (free, but {path.why(problem.place(at))}, and it can only be pushed)")
        else:
            why.append(f"{region} (free, but not beside it on its surface, and it can only be pushed)")
    return f"can be {'picked' if pickers else 'pushed'} but has nowhere to go: its placement regions are {', '.join(why)}"


def _path(problem: Problem, obj: str, frm: str | None, to: str) -> PushPath | None:
    return next((p for p in problem.notes.get("pushes", []) if (p.object, p.frm, p.to) == (obj, frm, to)), None)  # type: ignore[union-attr]


def _push_offered(problem: Problem, obj: str, frm: str | None, to: str) -> bool:
    """Whether the problem lets ``obj`` be pushed from ``frm`` to ``to``: the two share a
    surface and, per object, its path is free (or, for a domain without path-free, every
    candidate's path between them is)."""
    facts = set(problem.init)
    if ("adjacent", frm, to) not in facts:
        return False
    return not problem.notes.get("per_object", True) or (PATH_FREE, obj, frm, to) in facts


def _pushed_through(problem: Problem, obj: str) -> list[str]:
    """The pushes of ``obj`` from where it stands that are not offered because something is in
    their way: the one to the asked region first."""
    at = next((f[2] for f in problem.init if f[0] == "at" and f[1] == obj), None)
    goal = problem.goal[0][2]
    blocked = [p for p in problem.notes.get("pushes", []) if p.object == obj and p.frm == at and not p.free]  # type: ignore[union-attr]
    blocked.sort(key=lambda p: (p.to != goal, p.to))
    return [p.why(problem.place(at)) for p in blocked]


def explain(world: World, problem: Problem) -> list[str]:
    """Reasons a user can act on, for a problem the planner found no plan for: first what is
    wrong with the object and the asked region itself (what stands on it, and why that cannot
    be cleared), then what blocks the regions on the way."""
    _, obj, goal = problem.goal[0]
    robot = world.robot(problem.robot)
    reasons = []
    term = world.resolve(obj)
    tagged = [r.id for r in world.tagged_regions(term)]
    if goal not in tagged:
        reasons.append(f"{goal} is not one of {obj}'s placement regions ({', '.join(tagged) or 'none'})")
    if not any(f[0] == "graspable" and f[1] == obj for f in problem.init) and \
            not any(f[0] == "pushable" and f[1] == obj for f in problem.init):
        reasons.append(f"{obj} itself {_blocked(world, robot, obj) or 'cannot be moved'}")
    if ("clear", obj) not in problem.init:  # the problem's (clear ?o) and these reasons are one answer (resting_on)
        reasons += [f"{why}: a task plan moves {obj} alone (`pmk plan --goal` moves it first, docs/goals.md)"
                    for why in not_clear(world, term)]
    at = next((f[2] for f in problem.init if f[0] == "at" and f[1] == obj), None)
    gated = [(o, arm, p) for o, arm, p in problem.notes.get("gated", []) if o == obj]  # type: ignore[union-attr]
    if at and not any(f[0] == "reaches" and f[2] == at for f in problem.init):
        if gated:  # reached at the mean pose, not surely enough (uncertainty.md)
            limit = problem.notes.get("min_prob")
            reasons += [f"{obj} is reached by {arm} with probability {p:.2f}, below --min-prob {limit:g}" for _o, arm, p in gated]
        else:
            shown = problem.place(at)
            where = f"at {shown}" if str(shown).startswith("(") else f"where it is ({shown})"
            reasons.append(f"no arm of {robot.id} reaches {obj} {where}")
    if not any(f[0] == "reaches" and f[2] == goal for f in problem.init):
        reasons.append(f"no arm of {robot.id} reaches {goal}")
    occupied = problem.notes.get("occupied_by", {})
    for other in occupied.get(goal, []):  # type: ignore[union-attr]
        if other != obj:
            why = _blocked(world, robot, other) or _nowhere(world, problem, robot, other)
            if why:
                reasons.append(f"{goal} is occupied by {other}, which {why}")
    if not reasons:  # the asked region could be cleared: a push with something in its way, what blocks the way there (a hand-over's region)
        reasons.extend(_pushed_through(problem, obj))
        for region in tagged:
            for other in occupied.get(region, []) if region != goal else []:  # type: ignore[union-attr]
                if other != obj:
                    why = _blocked(world, robot, other) or _nowhere(world, problem, robot, other)
                    if why:
                        reasons.append(f"{region}, on the way, is occupied by {other}, which {why}")
    if not reasons:
        reasons.append(f"no sequence of {', '.join(op.name for op in operators(world))} gets {obj} to {goal} "
                       "from the current situation")
    return reasons


def plan(path: KB, task: str, obj: str, to: str, robot: str | None = None, planner: str = "pyperplan",
         timeout: float = DEFAULT_TIMEOUT, prob=None) -> Result:
    """A task's plan by a real planner; with ``prob``, only from what holds with probability at
    least ``prob.min_prob`` (uncertainty.md: an arm reaches an object only that surely)."""
    if planner not in PLANNERS:
        raise UsageError(f"unknown planner '{planner}'; choose one of {', '.join(PLANNERS)}")
    with opened(path) as reader:
        world = World.of(reader)
        ops = operators(world)
        if prob is not None and prob.problem():
            raise UsageError(prob.problem())
        problem = build_problem(world, task, obj, to, robot, prob)
        start = time.perf_counter()
        name = "fast-downward" if planner == "fd" else planner
        try:
            raw = within(timeout, PLANNERS[planner], domain_text(ops), problem.text())
        except CutOff as exc:
            data = {"task": problem.task, "object": problem.goal[0][1], "to": problem.goal[0][2], "robot": problem.robot,
                    "planner": name, "seconds": round(time.perf_counter() - start, 4), "plan": [], "cut_off": True,
                    "reasons": [f"{exc}: no plan was found within it, which is not to say that none exists (a longer --timeout)"]}
            return Result(data, [Table(["no plan: why"], [[r] for r in data["reasons"]], title=f"{problem.task}: {obj} to {to}")],
                          answer=False)
        seconds = time.perf_counter() - start
        data: dict[str, object] = {"task": problem.task, "object": problem.goal[0][1], "to": problem.goal[0][2],
                                   "robot": problem.robot, "planner": name, "seconds": round(seconds, 4)}
        if raw is None:
            data.update({"plan": [], "reasons": explain(world, problem)})
            table = Table(["no plan: why"], [[r] for r in data["reasons"]], title=f"{problem.task}: {obj} to {to}")  # type: ignore[union-attr]
            return Result(data, [table], answer=False)
        ids = [tuple([step[0], *(problem.names.get(a, a) for a in step[1:])]) for step in raw]
        wrong = simulate(ops, problem.init, problem.goal, ids)
        if wrong:
            raise InternalError(f"the {name} plan does not check against the domain: {wrong}")
        data["plan"] = _steps(world, problem, raw, ops)
    title = f"{problem.task}: {data['object']} to {data['to']} ({name}, {metres(seconds)} s)"
    if not raw:  # the planner's empty plan: nothing to do is an answer, and it says so
        data["note"] = f"the goal already holds: {data['object']} is on {data['to']}; nothing to do"
        return Result(data, [Table(["plan"], [[data["note"]]], title=title)], answer=True)
    rows = [[k, s["action"], s["arm"], s["object"], s["from"], s["to"], _detail(s)]
            for k, s in enumerate(data["plan"], 1)]  # type: ignore[arg-type]
    table = Table(["#", "action", "arm", "object", "from", "to", "how"], rows, title=title)
    return Result(data, [table], answer=True)


def _detail(step: dict[str, object]) -> str | None:
    if "grasp" in step:
        g = step["grasp"]
        return f"{g['part']} ({g['width']} m), {g['approach']} approach"  # type: ignore[index]
    if "push" in step:
        p = step["push"]
        force = f"{p['force']:.2f} N" if p["force"] is not None else "? N"  # type: ignore[index]
        return f"push on {', '.join(p['regions'])}: {force} of {p['max_force']:g} N"  # type: ignore[index]
    if step.get("surface"):
        return f"on {step['surface']}"
    return None


def _goal(source: str | bytes, tolerance: float | None, match: str | None, angle: float | None = None) -> Goal:
    """The goal of a file ('-': standard input), or of a document given as bytes (pmk serve's)."""
    from pmk_cli.perception.scene import read_bytes
    from pmk_cli.planning.goals.reading import DEFAULT_ANGLE, DEFAULT_TOLERANCE, read_goal

    if isinstance(source, bytes):
        goal = read_goal("<request>", source, tolerance or DEFAULT_TOLERANCE, angle or DEFAULT_ANGLE)
    else:
        goal = read_goal("<stdin>" if source == "-" else source, read_bytes(source), tolerance or DEFAULT_TOLERANCE, angle or DEFAULT_ANGLE)
    if match:
        goal.match = match
    return goal


def goal_problem(path: KB, source: str | bytes, robot: str | None = None, tolerance: float | None = None,
                 match: str | None = None) -> Result:
    """`pmk pddl problem --goal FILE`: the goal's PDDL problem, for the domain `pmk pddl domain`
    prints; the JSON adds where each location is (the box centre each object would have there)."""
    from pmk_cli.planning.goals.build import build

    goal = _goal(source, tolerance, match)
    with opened(path) as reader:
        gp = build(World.of(reader), goal, robot)
    if gp.reasons:  # a problem without those items would not be the goal's
        return Result({"task": "goal", "goal": gp.read, "problem": None, "reasons": gp.reasons},
                      [Table(["no problem: why"], [[r] for r in gp.reasons], title="goal")], answer=False)
    problem, merged = gp.problem, gp.problem.notes["merged"]
    where: dict[str, dict[str, list[float]]] = {}
    turned: dict[str, dict[str, list[float]]] = {}
    for lid, loc in sorted(gp.locations.items()):
        for obj, p in loc.poses.items():
            where.setdefault(merged[lid], {})[obj] = [round(v, 6) for v in p]  # type: ignore[index]
            q = loc.turned.get(obj) or gp.boxes[obj].orientation
            turned.setdefault(merged[lid], {})[obj] = [round(v, 6) for v in q]
    text = problem.text()
    data = {"problem": text, "task": "goal", "goal": gp.read, "robot": problem.robot, "init": [list(f) for f in problem.init],
            "goal_facts": [list(g) for g in problem.goal], "locations": where, "orientations": turned,
            **({"matched": gp.matched} if gp.matched else {})}
    return Result(data, [], text=text)


def plan_goal(path: KB, source: str | bytes, robot: str | None = None, planner: str | None = None, tolerance: float | None = None,
              match: str | None = None, angle: float | None = None, timeout: float = DEFAULT_TIMEOUT) -> Result:
    """`pmk plan --goal FILE`: a goal file or a target scene (docs/goals.md), planned from the
    current situation by the rearrangement search (:mod:`goals.search`); the plan replayed on
    the boxes before it is printed."""
    from pmk_cli.planning.goals.replay import replay
    from pmk_cli.planning.goals.search import Search
    from pmk_cli.planning.goals.wants import initial, wanted

    if planner not in (None, "pmk"):
        raise UsageError(f"--planner {planner} plans tasks (TASK OBJ --to REGION); a goal is planned by pmk's rearrangement search, "
                         "which knows turns, regrasps and objects set aside",
                         hint="leave out --planner; `pmk pddl problem --goal FILE` gives the goal's PDDL problem for a planner of your own")
    goal = _goal(source, tolerance, match, angle)
    with opened(path) as reader:
        world = World.of(reader)
        rob = world.robot(robot)
        start_state, sizes, symmetry = initial(world)
        wants = wanted(world, goal, start_state, sizes, symmetry)
        regions = {r.id: r for r in world.regions()}
        data: dict[str, object] = {"task": "goal", "goal": wants.read, "robot": rob.id, "planner": "pmk"}
        if wants.matched:
            data["matched"] = wants.matched
        if wants.reasons:
            data.update({"seconds": 0.0, "plan": [], "reasons": wants.reasons})
            return Result(data, [Table(["no plan: why"], [[r] for r in wants.reasons], title="goal")], answer=False)
        start = time.perf_counter()
        search = Search(world, rob, start_state.copy(), wants.wants, set(goal.keep), sizes, symmetry, regions, time.monotonic() + timeout)
        outcome = search.run()
        seconds = time.perf_counter() - start
        data["seconds"] = round(seconds, 4)
        if outcome.reasons:
            data.update({"plan": [], "reasons": outcome.reasons, **({"cut_off": True} if outcome.cut_off else {})})
            title = f"goal: no plan{' within --timeout ' + format(timeout, 'g') + ' s' if outcome.cut_off else ''}"
            return Result(data, [Table(["no plan: why"], [[r] for r in outcome.reasons], title=title)], answer=False)
        wrong = replay(world, rob, start_state, wants.wants, outcome.steps, symmetry, regions)
        if wrong:
            raise InternalError(f"the plan for the goal does not replay: {wrong[0]}")
    steps = outcome.steps
    data["plan"] = [_goal_step(s) for s in steps]
    title = f"goal: {len(goal.items)} item{'s' if len(goal.items) != 1 else ''} ({len(steps)} steps, {seconds:.2f} s)"
    matched = [Table(["goal's name", "object that takes its place"], sorted(wants.matched.items()),
                     title="interchangeable objects matched (--match identity: each name its own object)")] if wants.matched else []
    if not steps:
        data["note"] = "the goal already holds; nothing to do"
        return Result(data, [Table(["plan"], [[data["note"]]], title=title), *matched], answer=True)
    rows = [[k, s.action, s.arm, s.object, s.frm, s.to, Vector(s.position) if s.position else None,
             _turned(s.orientation) if s.orientation else None, _how(s)] for k, s in enumerate(steps, 1)]
    table = Table(["#", "action", "arm", "object", "from", "to", "position", "rpy", "how"], rows, title=title)
    return Result(data, [table, *matched], answer=True)


def _goal_step(s) -> dict[str, object]:
    out: dict[str, object] = {"action": s.action, "arm": s.arm, "object": s.object, "from": s.frm, "to": s.to}
    if s.position is not None:
        out["position"] = [round(v, 6) for v in s.position]
        out["orientation"] = [round(v, 6) for v in s.orientation]
    if s.grip is not None:
        out["grasp"] = s.grip.as_json()
    if s.why != "goal":
        out["why"] = s.why
    return out


def _turned(q) -> Vector:
    """An orientation as roll, pitch, yaw (rad), for reading."""
    from pmk_cli.situation.geometry import rpy_of

    return Vector([round(v, 2) + 0.0 for v in rpy_of(q)])


def _how(s) -> str | None:
    if s.grip is not None:
        return f"{s.grip.part} across its {'xyz'[s.grip.axis]}" + (f" ({s.why})" if s.why != "goal" else "")
    return s.why if s.why != "goal" else None
