"""Reasoning for perception (section 5.4, RunFixedNode): the sensors a robot has or can use,
the algorithm each one's data goes through, what it senses and its limits; which of them can
observe a given object; and, with one excluded (it failed), the alternatives.

A robot has the sensors mounted on it or on its arms (pmk:mountedOn / pmk:carries) and can use
the fixed ones of the environment it is in (pmk:locatedIn). A sensor can observe an object
when the object is the sensor's observed region or above it (on it, or inside something on
it: the stored situation), and, for a sensor with a known pose, within its range of the
sensor's origin.
"""

from __future__ import annotations

import math

from pmk_cli.errors import NotFoundError
from pmk_cli.results import Result, Table, Vector
from pmk_cli.situation.query import stored_facts
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import World, metres

SENSOR = t.pmk("Sensor")
ABOVE = t.pmk("above")


def _sensors_of(world: World, robot_term: str, arm_terms: list[str]) -> list[str]:
    v = world.view
    mounts = {robot_term, *arm_terms}
    env = v.value(robot_term, t.pmk("locatedIn"))
    out = []
    for s in sorted({s for _, s in world.store.subjects(t.TYPE, SENSOR)}):
        on = v.value(s, t.pmk("mountedOn"))
        if on in mounts or (on is None and v.pose(s) and (env is None or v.value(s, t.pmk("locatedIn")) == env)):
            out.append(s)
    return out


def describe(world: World, s: str) -> dict[str, object]:
    v = world.view
    on = v.value(s, t.pmk("mountedOn"))
    process = v.value(s, t.pmk("usesProcess"))
    foi = v.value(s, t.pmk("hasFeatureOfInterest"))
    observes = sorted(v.label(p) for p in v.values(foi, t.pmk("hasObservableProperty"))) if foi else []
    low, high = v.number(s, t.pmk("minRange")), v.number(s, t.pmk("maxRange"))
    regions = v.values(s, t.pmk("observedRegion"))  # a sensor may observe several surfaces: every one counts
    return {"sensor": t.local_name(s), "mounted_on": t.local_name(on) if on else None, "fixed": on is None,
            "process": t.local_name(process) if process else None,
            "implementation": t.value(v.value(process, t.pmk("implementation"))) if process and v.value(process, t.pmk("implementation")) else None,
            "feature_of_interest": v.label(foi) if foi else None, "observes": observes,
            "range": [low, high] if low is not None or high is not None else None,
            "region": ", ".join(t.local_name(r) for r in regions) if regions else None,
            "regions": [t.local_name(r) for r in regions]}


def _why_not(world: World, s: str, desc: dict[str, object], obj: str, above: set[tuple[str, str]]) -> str | None:
    """None when sensor s can observe obj, else why not."""
    regions = world.view.values(s, t.pmk("observedRegion"))
    name = t.local_name(obj)
    if regions and obj not in regions and not any((obj, region) in above for region in regions):
        shown = " or ".join(t.local_name(r) for r in regions)
        what = "the region" if len(regions) == 1 else "the regions"
        return f"{name} is not on or above {shown}, {what} {desc['sensor']} observes"
    pose, centre = world.view.pose(s), world.centre(obj)
    low, high = desc["range"] or (None, None)
    if pose and centre and desc["fixed"]:
        d = math.dist(pose[0], centre)
        if (low is not None and d < low) or (high is not None and d > high):
            return f"{name} is {metres(d)} m from {desc['sensor']}, outside its range {metres(low or 0)}..{metres(high or math.inf)} m"
    return None


def query_perception(path: KB, robot: str | None = None, obj: str | None = None,
                     without: list[str] | None = None) -> Result:
    with opened(path) as reader:
        world = World.of(reader)
        r = world.robot(robot)
        sensors = _sensors_of(world, r.term, [a.term for a in r.arms])
        excluded = []
        for name in without or []:
            term = world.resolve(name, "sensor")
            if SENSOR not in world.view.types(term):
                raise NotFoundError(f"'{name}' is not a sensor", hint="sensors: " + ", ".join(t.local_name(s) for s in sensors))
            if term in sensors:
                sensors.remove(term)
                excluded.append({"sensor": t.local_name(term), "reason": "excluded (--without)"})
        described = [(s, describe(world, s)) for s in sensors]
        target = world.resolve(obj) if obj else None
        if target:
            above = {(s, o) for s, _p, o in stored_facts(world.store, {ABOVE}, subject=target)}
            kept = []
            for s, d in described:
                why = _why_not(world, s, d, target, above)
                if why:
                    excluded.append({"sensor": d["sensor"], "reason": why})
                else:
                    kept.append((s, d))
            described = kept
    data: dict[str, object] = {"robot": r.id, "sensors": [d for _, d in described]}
    if target:
        data["object"] = t.local_name(target)
    data["excluded"] = excluded
    rows = [[d["sensor"], d["mounted_on"], "yes" if d["fixed"] else "no", d["process"],
             d["feature_of_interest"], d["observes"],
             Vector(d["range"], ("min", "max")) if d["range"] and None not in d["range"] else None, d["region"]]
            for _, d in described]
    tables = [Table(["sensor", "mounted on", "fixed", "process", "feature of interest", "observes", "range (m)", "region"],
                    rows or [["none"] + [None] * 7], title=f"sensors of {r.id}" + (f" that can observe {data['object']}" if target else ""))]
    if excluded:
        tables.append(Table(["sensor", "not used because"], [[e["sensor"], e["reason"]] for e in excluded]))
    warnings = [] if described else ["no sensor" + (f" can observe {data['object']}" if target else f" of {r.id}")
                                     + (" without " + ", ".join(without) if without else "")]
    return Result(data, tables, warnings=warnings)
