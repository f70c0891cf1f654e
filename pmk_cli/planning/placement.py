"""Placement regions (placementRegion(Artifact, ?Region) and OccupiedPlacementRegion): an
object's tagged regions, what occupies each (relations.md's occupancy, computed with the
situation), and which arms reach it."""

from __future__ import annotations

from pmk_cli.planning.reach import arm_reaches_region
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import World
from pmk_cli.world.objects import occupants


def query_placement(path: KB, obj: str, robot: str | None = None, prob=None) -> Result:
    """An object's tagged regions; with ``prob``, each region's chance of being free given the
    poses' uncertainty (uncertainty.md), and free meaning at ``prob.min_prob`` or above."""
    with opened(path) as reader:
        world = World.of(reader)
        term = world.object_term(obj)
        name = t.local_name(term)
        occupied = occupants(world)
        arms = [a for r in world.robots(robot) for a in r.arms]
        chances = None
        if prob is not None:
            from pmk_cli.errors import UsageError
            from pmk_cli.situation.likely import free_chances
            from pmk_cli.situation.relations import DEFAULT_EPS

            if prob.problem():
                raise UsageError(prob.problem())
            eps = float((reader.store.meta("situation", {}) or {}).get("eps", DEFAULT_EPS))
            chances = free_chances(reader.store, name, eps, prob.samples, prob.seed)
        regions = []
        for region in world.tagged_regions(term):
            by = occupied.get(region.id, [])
            regions.append({"region": region.id, "surface": region.surface, "occupied_by": by,
                            "free": not [o for o in by if o != name],
                            "arms": sorted(a.id for a in arms if arm_reaches_region(a, region) is None)})
            if chances is not None:
                regions[-1]["probability_free"] = chances.get(region.id, 1.0)
                regions[-1]["free"] = regions[-1]["probability_free"] >= prob.min_prob
    regions.sort(key=lambda r: r["region"])
    data = {"object": name, "regions": regions}
    rows = [[r["region"], r["surface"], r["occupied_by"], "yes" if r["free"] else "no", r["arms"]] for r in regions]
    columns = ["region", "surface", "occupied by", "free for it", "arms"]
    if prob is not None:
        columns.append("probability free")
        rows = [[*row, r["probability_free"]] for row, r in zip(rows, regions)]
    table = Table(columns, rows, title=f"placement regions of {name}")
    warnings = [] if regions else [f"{name} has no tagged placement region (a lab gives them with the object's `regions:` or its class's `placement:`; an ontology with pmk:hasPlacementRegion)"]
    return Result(data, [table], warnings=warnings)
