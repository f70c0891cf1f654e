"""What manipulation needs to know about one object: its state (mass now, friction), its
manipulation regions (grasp parts with width, approach and closing axis, push regions), its
symmetry (the turns that leave it looking as it did) and where it may go.

Read from the materialised graph: the class defaults arrived there by OWL RL, the instance's
own values won over them at assertion time (one value per single-valued property).
"""

from __future__ import annotations

from dataclasses import dataclass

from pmk_cli.situation.query import stored_facts, stored_occupancy
from pmk_cli.storage import terms as t
from pmk_cli.world.model import World

OCCUPIES = t.pmk("occupies")
ON, INSIDE, BELOW, CONTAINS = t.pmk("on"), t.pmk("inside"), t.pmk("below"), t.pmk("contains")
MOVABLE, CONTAINER = t.pmk("MovableObject"), t.pmk("Container")
SYMMETRIES = ("box", "cylinder")  # pmk:symmetry's values (pmk.ttl); the first is every object's unless its class says
AXES = ("x", "y", "z")  # pmk:closingAxis's values: the axes of the object's own box


def symmetry_of(term: str | None) -> str | None:
    """A pmk:symmetry literal as one of SYMMETRIES (an OWL file may write "Cylinder"); None for
    a value pmk does not know, which :func:`target` takes as the default, box: the lesser of the
    two, so a cylinder taken for a box is only turned less freely than it could be."""
    if term is None:
        return None
    word = str(t.value(term)).strip().lower()
    return word if word in SYMMETRIES else None


def axis_of(term: str | None) -> str | None:
    """A pmk:closingAxis literal as one of AXES, else None (unknown: the part says no axis)."""
    if term is None:
        return None
    word = str(t.value(term)).strip().lower()
    return word if word in AXES else None


@dataclass(frozen=True)
class GraspPart:
    id: str
    label: str
    width: float | None
    approach: str | None  # "side", "top", ... (the approach individual's label)
    axis: str | None = None  # "x", "y" or "z": the axis of the object's own box the fingers close along; None: not said


@dataclass(frozen=True)
class PushRegion:
    id: str
    label: str


@dataclass(frozen=True)
class Target:
    id: str
    term: str
    classes: tuple[str, ...]
    mass: float | None
    friction: float | None
    damping: float | None
    restitution: float | None
    material: str | None
    grasp: tuple[GraspPart, ...]
    push: tuple[PushRegion, ...]
    symmetry: str = SYMMETRIES[0]  # "box" (half-turns about its axes) or "cylinder" (any turn about z too): its class's pmk:symmetry
    carried: float | None = 0.0  # kg resting on it or in it (what slides along when it is pushed); None: some of it has no known mass


def target(world: World, name: str) -> Target:
    return world.memo(("target", name), lambda: _target(world, name))


def _target(world: World, name: str) -> Target:
    v = world.view
    term = world.object_term(name)
    parts = []
    for p in v.values(term, t.pmk("hasGraspPart")):
        approach = v.value(p, t.pmk("approach"))
        parts.append(GraspPart(t.local_name(p), v.label(p), v.number(p, t.pmk("width")),
                               v.label(approach) if approach else None, axis_of(v.value(p, t.pmk("closingAxis")))))
    push = [PushRegion(t.local_name(r), v.label(r)) for r in v.values(term, t.pmk("hasPushRegion"))]
    material = v.value(term, t.pmk("hasMaterial"))
    carried: float | None = 0.0
    seen, todo = {t.local_name(term)}, [term]
    while todo:  # what rests on it or in it, and on or in that in turn; each once (two boxes may each hold the other)
        for other, _how in resting_on(world, todo.pop()):
            if other not in seen:
                seen.add(other)
                todo.append(world.object_term(other))
                mass = v.number(todo[-1], t.pmk("mass"))
                carried = None if carried is None or mass is None else carried + mass
    return Target(t.local_name(term), term, tuple(sorted(t.local_name(c) for c in v.types(term) if t.is_iri(c))),
                  v.number(term, t.pmk("mass")), v.number(term, t.pmk("friction")), v.number(term, t.pmk("damping")),
                  v.number(term, t.pmk("restitution")), v.label(material) if material else None,
                  tuple(sorted(parts, key=lambda g: g.id)), tuple(sorted(push, key=lambda r: r.id)),
                  symmetry_of(v.value(term, t.pmk("symmetry"))) or SYMMETRIES[0], carried)


def occupants(world: World) -> dict[str, list[str]]:
    """region id -> the ids of the objects occupying it (relations.md's occupancy, stored)."""
    return world.memo("occupants", lambda: _occupants(world))


def _occupants(world: World) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    pairs = stored_occupancy(world.store)
    if pairs is None:
        pairs = [(s, o) for s, _p, o in stored_facts(world.store, {OCCUPIES})]
    for s, o in pairs:
        out.setdefault(t.local_name(o), []).append(t.local_name(s))
    return {r: sorted(objs) for r, objs in out.items()}


def resting_on(world: World, term: str) -> tuple[tuple[str, str], ...]:
    """What rests on an object: (id, "on" | "inside") of each movable object that stands on it,
    or is inside it when it is a container, sorted. The one answer to "is it clear?": what the
    PDDL problems call (clear ?o) and what `pmk feasible --action pick` asks, so that a pick
    pmk calls feasible is one a plan may take.

    Read from the stored situation, the object's own runs: its `below` and `contains` facts
    name what may rest on it (above it, or in its box), and each of those says itself whether
    it is on or inside it, so a huge scene costs a few short runs."""
    return world.memo(("resting on", term), lambda: _resting_on(world, term))


def _resting_on(world: World, term: str) -> tuple[tuple[str, str], ...]:
    v = world.view
    container = CONTAINER in v.types(term)
    near = {o for _s, _p, o in stored_facts(world.store, {BELOW, CONTAINS} if container else {BELOW}, subject=term)}
    out = []
    for other in sorted(near):
        if other == term or MOVABLE not in v.types(other):  # the PDDL's movables: what a plan could take off first
            continue
        relations = {p for _s, p, o in stored_facts(world.store, {ON, INSIDE}, subject=other) if o == term}
        if ON in relations:
            out.append((t.local_name(other), "on"))
        elif container and INSIDE in relations:
            out.append((t.local_name(other), "inside"))
    return tuple(sorted(out))
