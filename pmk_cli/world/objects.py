"""What manipulation needs to know about one object: its state (mass now, friction), its
manipulation regions (grasp parts with width and approach, push regions) and where it may go.

Read from the materialised graph: the class defaults arrived there by OWL RL, the instance's
own values won over them at assertion time (one value per single-valued property).
"""

from __future__ import annotations

from dataclasses import dataclass

from pmk_cli.situation.query import stored_facts, stored_occupancy
from pmk_cli.storage import terms as t
from pmk_cli.world.model import World

OCCUPIES = t.pmk("occupies")


@dataclass(frozen=True)
class GraspPart:
    id: str
    label: str
    width: float | None
    approach: str | None  # "side", "top", ... (the approach individual's label)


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


def target(world: World, name: str) -> Target:
    return world.memo(("target", name), lambda: _target(world, name))


def _target(world: World, name: str) -> Target:
    v = world.view
    term = world.object_term(name)
    parts = []
    for p in v.values(term, t.pmk("hasGraspPart")):
        approach = v.value(p, t.pmk("approach"))
        parts.append(GraspPart(t.local_name(p), v.label(p), v.number(p, t.pmk("width")),
                               v.label(approach) if approach else None))
    push = [PushRegion(t.local_name(r), v.label(r)) for r in v.values(term, t.pmk("hasPushRegion"))]
    material = v.value(term, t.pmk("hasMaterial"))
    return Target(t.local_name(term), term, tuple(sorted(t.local_name(c) for c in v.types(term) if t.is_iri(c))),
                  v.number(term, t.pmk("mass")), v.number(term, t.pmk("friction")), v.number(term, t.pmk("damping")),
                  v.number(term, t.pmk("restitution")), v.label(material) if material else None,
                  tuple(sorted(parts, key=lambda g: g.id)), tuple(sorted(push, key=lambda r: r.id)))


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
