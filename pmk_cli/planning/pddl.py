"""PDDL for planners: a typed STRIPS domain from the ontology's operators, and a problem from
the knowledge base's current situation (sections 2.3, 5.9: PMK as a black box for planners).

The domain is not written here: every sub-task individual with a pmk:pddlName (pmk.ttl's
pickOperator, placeOperator, pushOperator) becomes an action whose parameters are the
variables its pmk:precondition and pmk:effect literals use, typed by name (VAR_TYPES). The
problem's facts are pmk's own answers, from the functions the commands use: reach (of
regions, and of each object where it stands: an object no placement region holds has a
location of its own, start-<id>), can_hold / can_push (feasibility), occupancy, tagged regions,
regions sharing a surface (adjacent: where a push can slide an object), and, per object, the
pushes whose whole way is free (path-free: the object's box slid from where it stands to
where the push leaves it passes through no other box but its surface, :mod:`pushes`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.pushes import PATH_FREE, push_paths, uses_paths
from pmk_cli.planning.reach import arm_reaches_object, arm_reaches_region, point, reach_chance
from pmk_cli.results import Result
from pmk_cli.situation.query import stored_facts
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, close_names, opened
from pmk_cli.world.model import Robot, World
from pmk_cli.world.objects import occupants, resting_on, target

DOMAIN = "pmk-manipulation"
VAR_TYPES = {"arm": "arm", "object": "movable", "from": "location", "to": "location", "sensor": "sensor",
             "base": "movable", "under": "location"}  # base: what an object is on or in; under: where the base stands
# The ontology's conditions say ?object; PDDL's root type is `object`, and strict parsers refuse
# a variable of that name, so the PDDL text calls it ?obj.
PDDL_VAR = {"object": "obj"}
TYPES = "arm sensor location movable - object"
START = "start-"  # the location where a movable object stands now, when no placement region holds it
SUBTASK, TASK, MOVABLE = t.pmk("SubTask"), t.pmk("Task"), t.pmk("MovableObject")
INSIDE, ON = t.pmk("inside"), t.pmk("on")
TARGET_CLASS = t.pmk("targetClass")
_LITERAL = re.compile(r"^\(\s*(not\s*\(\s*)?([A-Za-z][\w-]*)((?:\s+\?[A-Za-z][\w-]*)*)\s*\)?\s*\)$")


@dataclass(frozen=True)
class Literal:
    name: str
    args: tuple[str, ...]  # variables without the '?'
    negated: bool = False

    def pddl(self) -> str:
        atom = f"({self.name}{''.join(' ?' + PDDL_VAR.get(a, a) for a in self.args)})"
        return f"(not {atom})" if self.negated else atom


@dataclass(frozen=True)
class Operator:
    name: str
    subtask: str  # the ontology individual it comes from
    params: tuple[str, ...]
    pre: tuple[Literal, ...]
    eff: tuple[Literal, ...]

    def pddl(self) -> str:
        params = " ".join(f"?{PDDL_VAR.get(p, p)} - {VAR_TYPES[p]}" for p in self.params)
        pre = " ".join(lit.pddl() for lit in self.pre)
        eff = " ".join(lit.pddl() for lit in self.eff)
        return f"  (:action {self.name}\n    :parameters ({params})\n    :precondition (and {pre})\n    :effect (and {eff}))"


def parse_literal(text: str, where: str) -> Literal:
    m = _LITERAL.match(text.strip())
    if not m:
        raise UsageError(f"{where}: '{text}' is not a PDDL literal like (at ?object ?to) or (not (free ?to))",
                         hint="fix the pmk:precondition / pmk:effect value in the ontology")
    args = tuple(a[1:] for a in m.group(3).split())
    unknown = [a for a in args if a not in VAR_TYPES]
    if unknown:
        raise UsageError(f"{where}: unknown parameter ?{unknown[0]} in '{text}'",
                         hint=f"operators' parameters are {', '.join('?' + v for v in VAR_TYPES)}")
    return Literal(m.group(2).lower(), args, bool(m.group(1)))


def operators(world: World) -> list[Operator]:
    v = world.view
    out = []
    for s in sorted({x for _, x in world.store.subjects(t.TYPE, SUBTASK)}):
        name = v.value(s, t.pmk("pddlName"))
        if not name:
            continue
        where = f"operator {t.local_name(s)}"
        pre = tuple(parse_literal(str(t.value(x)), where) for x in v.values(s, t.pmk("precondition")))
        eff = tuple(parse_literal(str(t.value(x)), where) for x in v.values(s, t.pmk("effect")))
        used = {a for lit in pre + eff for a in lit.args}
        params = tuple(p for p in VAR_TYPES if p in used)
        out.append(Operator(str(t.value(name)).lower(), t.local_name(s), params, pre, eff))
    if not out:
        raise NotFoundError("the ontology defines no PDDL operator (a sub-task individual with pmk:pddlName)")
    return out


def domain_text(ops: list[Operator]) -> str:
    predicates: dict[str, tuple[str, ...]] = {}
    for op in ops:
        for lit in op.pre + op.eff:
            predicates.setdefault(lit.name, lit.args)
    preds = "\n".join(f"    ({n}{''.join(f' ?{PDDL_VAR.get(a, a)} - {VAR_TYPES[a]}' for a in args)})"
                      for n, args in sorted(predicates.items()))
    actions = "\n".join(op.pddl() for op in ops)
    return (f"(define (domain {DOMAIN})\n  (:requirements :strips :typing)\n  (:types {TYPES})\n"
            f"  (:predicates\n{preds})\n{actions})\n")


@dataclass
class Problem:
    """A planning problem over pmk ids; PDDL names are their lower-case forms (PDDL is
    case-insensitive), mapped back by ``names``."""

    task: str
    robot: str
    objects: dict[str, list[str]]  # PDDL type -> ids
    init: list[tuple[str, ...]]  # (predicate, id, ...)
    goal: list[tuple[str, ...]]
    names: dict[str, str] = field(default_factory=dict)  # pddl name -> id
    notes: dict[str, object] = field(default_factory=dict)  # what the explanation of a failure needs
    places: dict[str, str] = field(default_factory=dict)  # a start location -> where that is, for people

    def place(self, location: str | None) -> str | None:
        """A location as people say it: a region's id, else what the object stood in or on,
        else its position."""
        return self.places.get(location, location) if location else location

    def pddl_name(self, id_: str) -> str:
        return id_.lower()

    def text(self) -> str:
        objs = "\n".join(f"    {' '.join(sorted(self.pddl_name(i) for i in ids))} - {typ}" for typ, ids in self.objects.items() if ids)
        init = "\n".join(f"    ({f[0]} {' '.join(self.pddl_name(a) for a in f[1:])})" for f in sorted(self.init))
        goal = " ".join(f"({g[0]} {' '.join(self.pddl_name(a) for a in g[1:])})" for g in self.goal)
        about = self.goal[0][1:3] if self.task != "goal" else (self.robot,)  # a goal problem's items are many
        name = re.sub(r"[^a-z0-9_-]", "-", "-".join([self.task, *about]).lower())
        return (f"(define (problem {name})\n  (:domain {DOMAIN})\n  (:objects\n{objs})\n  (:init\n{init})\n"
                f"  (:goal (and {goal})))\n")


def task_term(world: World, task: str) -> str:
    """A task individual (serveWine) or a task class (Serve), by id, label or IRI, any case."""
    tasks = sorted({x for _, x in world.store.subjects(t.TYPE, TASK)})
    classes = sorted({c for x in tasks for c in world.view.asserted_types(x)})
    wanted = task.lower()
    for term in tasks + classes:
        if wanted in (t.local_name(term).lower(), world.view.label(term).lower(), t.lexical(term).lower()):
            return term
    names = [t.local_name(x) for x in tasks + classes]
    close = close_names(task, names)
    raise NotFoundError(f"unknown task '{task}'",
                        hint=(f"did you mean {' or '.join(close)}? " if close else "") +
                             f"tasks: {', '.join(t.local_name(x) for x in tasks) or 'none'}, or their class: "
                             f"{', '.join(t.local_name(c) for c in classes) or 'none'} (`pmk list tasks`)")


def _standing(world: World, term: str, occupied_by: dict[str, list[str]]) -> tuple[str, str] | None:
    """(PDDL location, where that is for people) of a movable object now: the placement region
    it occupies, else a location of its own (start-<id>), shown as what it is inside or on,
    else as its position. None without a pose. Reach of a start location is the object's reach
    where it stands: the same question `pmk reach` and `pmk feasible` answer."""
    name = t.local_name(term)
    regions = sorted(r for r, objs in occupied_by.items() if name in objs)
    if regions:
        return regions[0], regions[0]
    centre = world.centre(term)
    if centre is None:
        return None
    facts = stored_facts(world.store, {INSIDE, ON}, subject=term)
    for rel in (INSIDE, ON):
        holders = sorted(t.local_name(o) for s, p, o in facts if s == term and p == rel)
        if holders:
            return START + name, holders[0]
    return START + name, point(centre)


def _applicable(world: World, task: str, obj_term: str) -> None:
    """A task individual names the class of object it is for (pmk:targetClass): refuse any
    other object, and say which tasks are for it. A task class (Serve) is for any object."""
    targets = world.view.values(task, TARGET_CLASS)
    if not targets:
        return
    types = world.view.types(obj_term)
    if any(c in types for c in targets):
        return
    tasks = sorted({x for _, x in world.store.subjects(t.TYPE, TASK)})
    fitting = [t.local_name(x) for x in tasks if any(c in types for c in world.view.values(x, TARGET_CLASS))]
    classes = ", ".join(sorted(t.local_name(c) for c in world.view.asserted_types(obj_term))) or "?"
    raise UsageError(f"{t.local_name(task)} is a task for {' or '.join(t.local_name(c) for c in targets)} objects "
                     f"(its pmk:targetClass); {t.local_name(obj_term)} is a {classes}",
                     hint=(f"tasks for {t.local_name(obj_term)}: {', '.join(fitting)}" if fitting else
                           "no task individual is for it; plan with its task class (e.g. `pmk plan serve ...`)"))


def relevant_movables(world: World, goal_term: str, occupied_by: dict[str, list[str]]) -> list[str]:
    """The movable objects a plan to move ``goal_term`` may touch: it, and whatever occupies a
    placement region it or they may go to, again and again. The rest of the knowledge base (a
    thousand cups on other tables) neither blocks nor helps, and stays out of the problem."""
    view = world.view
    by_name = {t.local_name(m): m for _, m in world.store.subjects(t.TYPE, MOVABLE)}
    todo, seen = [goal_term], {goal_term}
    while todo:
        term = todo.pop()
        for region in view.values(term, t.pmk("hasPlacementRegion")):
            for other in occupied_by.get(t.local_name(region), []):
                found = by_name.get(other)
                if found and found not in seen:
                    seen.add(found)
                    todo.append(found)
    return sorted(seen)


def covered(world: World, term: str) -> bool:
    """Whether a movable object is on it, or inside it when it is a container (then it is not
    clear: what is on top moves first). :func:`resting_on`, the answer `pmk feasible` gives too."""
    return bool(resting_on(world, term))


def build_problem(world: World, task: str, obj: str, to: str, robot: str | None = None, prob=None) -> Problem:
    """The PDDL problem of a task; with ``prob`` (a situation.query.Chance), an object counts as
    reached by an arm only with probability at least ``prob.min_prob`` (uncertainty.md), and
    the problem's notes keep each reach that fell below it, with its figure."""
    task_node = task_term(world, task)
    task_id = t.local_name(task_node)
    r: Robot = world.robot(robot)
    goal_term, region_term = world.object_term(obj), world.resolve(to, "region")
    goal_obj, goal_region = t.local_name(goal_term), t.local_name(region_term)
    _applicable(world, task_node, goal_term)
    regions = world.regions()
    if goal_region not in {g.id for g in regions}:
        raise UsageError(f"'{to}' is not a placement region", hint=f"regions: {', '.join(g.id for g in regions)}")
    occupied_by = occupants(world)
    movable_terms = relevant_movables(world, goal_term, occupied_by)
    init: list[tuple[str, ...]] = []
    movables, places, unplaced = [], {}, []
    gated: list[tuple[str, str, float]] = []  # (object, arm, chance) of reaches below --min-prob
    for m in movable_terms:
        where = _standing(world, m, occupied_by)
        if where is None:
            if m == goal_term:
                raise NotFoundError(f"{goal_obj} has no pose: it is not in the current situation",
                                    hint=f"assert a scene that puts {goal_obj} somewhere")
            unplaced.append(t.local_name(m))
            continue
        loc, shown = where
        movables.append(m)
        init.append(("at", t.local_name(m), loc))
        if not covered(world, m):
            init.append(("clear", t.local_name(m)))
        if loc.startswith(START):
            places[loc] = shown
            init.append(("surface", loc))
    for arm in r.arms:
        init.append(("hand-empty", arm.id))
        for g in regions:
            if arm_reaches_region(arm, g) is None:
                init.append(("reaches", arm.id, g.id))
        for m in movables:
            thing = target(world, t.local_name(m))
            if START + thing.id in places and arm_reaches_object(world, arm, m) is None:
                chance = 1.0 if prob is None else reach_chance(world, arm, m, prob)
                if chance >= (prob.min_prob if prob is not None else 0.0):
                    init.append(("reaches", arm.id, START + thing.id))
                else:
                    gated.append((thing.id, arm.id, chance))
            if can_hold(thing, arm).feasible:
                init.append(("graspable", thing.id, arm.id))
            if can_push(thing, arm).feasible:
                init.append(("pushable", thing.id, arm.id))
    movable_ids = [t.local_name(m) for m in movables]
    at = {f[1]: f[2] for f in init if f[0] == "at"}
    paths = push_paths(world, r, movable_ids, at, regions, occupied_by)
    per_object = uses_paths(operators(world))
    blocked_pairs = {(p.frm, p.to) for p in paths if not p.free}
    for g in regions:
        init.append(("surface", g.id))  # every location of this problem lies on a surface (place, not place-on)
        if not occupied_by.get(g.id):
            init.append(("free", g.id))
        for h in regions:
            if g.id != h.id and g.surface and g.surface == h.surface and (per_object or (g.id, h.id) not in blocked_pairs):
                init.append(("adjacent", g.id, h.id))
    if per_object:
        init.extend((PATH_FREE, p.object, p.frm, p.to) for p in paths if p.free)
    for m in movables:
        for g in world.tagged_regions(m):
            init.append(("tagged", t.local_name(m), g.id))
    objects = {"arm": [a.id for a in r.arms], "movable": movable_ids,
               "location": sorted({g.id for g in regions} | set(places))}
    problem = Problem(task_id, r.id, objects, sorted(set(init)), [("at", goal_obj, goal_region)],
                      notes={"unplaced": unplaced, "occupied_by": occupied_by, "pushes": paths, "per_object": per_object,
                             "gated": gated, "min_prob": prob.min_prob if prob is not None else None},
                      places=places)
    ids = [i for ids in objects.values() for i in ids]
    clash = sorted({i for i in ids if [j.lower() for j in ids].count(i.lower()) > 1})
    if clash:
        raise UsageError(f"ids that differ only in case cannot be told apart in PDDL: {', '.join(clash)}")
    problem.names = {i.lower(): i for i in ids}
    return problem


def simulate(ops: list[Operator], init: list[tuple[str, ...]], goal: list[tuple[str, ...]],
             plan: list[tuple[str, ...]]) -> str | None:
    """Apply each step's effects after checking its preconditions (STRIPS semantics: delete
    then add). None when the plan is valid and reaches the goal, else what is wrong."""
    by_name = {op.name: op for op in ops}
    state = set(init)
    for k, step in enumerate(plan, 1):
        op = by_name.get(step[0])
        if op is None or len(step) - 1 != len(op.params):
            return f"step {k}: {step} is not an action of the domain"
        bind = dict(zip(op.params, step[1:]))
        ground = lambda lit: (lit.name, *(bind[a] for a in lit.args))  # noqa: E731
        missing = [ground(lit) for lit in op.pre if not lit.negated and ground(lit) not in state]
        if missing:
            return f"step {k} ({' '.join(step)}): precondition {missing[0]} does not hold"
        state -= {ground(lit) for lit in op.eff if lit.negated}
        state |= {ground(lit) for lit in op.eff if not lit.negated}
    unmet = [g for g in goal if g not in state]
    return f"goal {unmet[0]} not reached" if unmet else None


def pddl_domain(path: KB) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        text = domain_text(operators(world))
    return Result({"domain": text}, [], text=text)


def pddl_problem(path: KB, task: str, obj: str, to: str, robot: str | None = None, prob=None) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        problem = build_problem(world, task, obj, to, robot, prob)
    text = problem.text()
    return Result({"problem": text, "task": problem.task, "robot": problem.robot, "init": [list(f) for f in problem.init],
                   "goal": [list(g) for g in problem.goal]}, [], text=text)
