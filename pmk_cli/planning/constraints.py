"""Manipulation constraints (section 5.7, manipulationConstraints(Artifact, ?Properties)): what
a physics-based motion planner needs about an object: material, mass in its current state,
interaction parameters, and the manipulation regions (grasp parts with width and approach,
push regions)."""

from __future__ import annotations

from pmk_cli.results import Result, Table
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import World
from pmk_cli.world.objects import target


def query_constraints(path: KB, obj: str) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        thing = target(world, obj)
    grasp = [{"part": g.label, "id": g.id, "width": g.width, "approach": g.approach} for g in thing.grasp]
    push = [{"region": r.label, "id": r.id} for r in thing.push]
    data = {"object": thing.id, "material": thing.material, "mass": thing.mass, "friction": thing.friction,
            "damping": thing.damping, "restitution": thing.restitution, "grasp": grasp, "push": push}
    rows = [["material", thing.material], ["mass", _n(thing.mass, "kg")], ["friction", _n(thing.friction)],
            ["damping", _n(thing.damping)], ["restitution", _n(thing.restitution)]]
    rows += [["grasp part", f"{g['part']}: width {_n(g['width'], 'm') or '?'}, approach {g['approach'] or '?'}"] for g in grasp]
    rows += [["push region", r["region"]] for r in push]
    if not grasp:
        rows.append(["grasp part", "none"])
    if not push:
        rows.append(["push region", "none"])
    return Result(data, [Table(["constraint", "value"], rows, title=f"manipulation constraints of {thing.id}")])


def _n(value: float | None, unit: str = "") -> str | None:
    if value is None:
        return None
    return f"{value:g} {unit}".strip()
