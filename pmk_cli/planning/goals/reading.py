"""Goals (docs/goals.md): what the world should look like when the robot is done, read from a
goal file (`pmk-goal: 1`) or a scene file used as a target scene. Everything that can be
checked without the knowledge base is checked here, every problem at once, with the line and
the key path as for lab files; names and contradictions that need the knowledge base are
checked by :mod:`pmk_cli.planning.goals.build`."""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli import bounds
from pmk_cli.errors import InputError
from pmk_cli.lab.document import Document, keys, kind, load, name, number, vector
from pmk_cli.perception import scene as scenes

RELATIONS = ("on", "inside")
MATCHES = ("identity", "class")  # each name its own object; or interchangeable objects matched
DEFAULT_TOLERANCE = 0.03
DEFAULT_ANGLE = 0.2  # rad: an orientation goal's tolerance (goal-format.md)
TOLERANCE = bounds.Bound("a goal's tolerance", "m", 0.001, 1.0)
ANGLE_TOLERANCE = bounds.Bound("a goal's angle tolerance", "rad", 0.001, 3.1416)
HINT = "fix the listed items; the goal format is docs/goals.md in pmk's repository"


@dataclass(frozen=True)
class Item:
    """One thing that must hold at the end."""

    kind: str  # "on" | "inside" | "region" | "position"
    object: str
    target: str | None = None  # what it is on or inside, or the region
    position: tuple[float, float, float] | None = None  # world frame (a scene goal's, after its frame)
    tolerance: float = DEFAULT_TOLERANCE
    orientation: tuple[float, float, float, float] | None = None  # world frame; None: the object keeps its own
    angle_tolerance: float = DEFAULT_ANGLE
    where: str = ""  # goal[2], for messages
    line: int | None = None  # of the item in the goal file

    def text(self) -> object:
        """As the user wrote it (the JSON's "goal")."""
        if self.kind in RELATIONS:
            return [self.object, self.kind, self.target]
        if self.kind == "region":
            return {"object": self.object, "region": self.target}
        out = {"object": self.object, "position": list(self.position or ()), "tolerance": self.tolerance}
        if self.orientation is not None:
            out |= {"orientation": list(self.orientation), "angle_tolerance": self.angle_tolerance}
        return out

    def describe(self) -> str:
        if self.kind in RELATIONS:
            return f"{self.object} {self.kind} {self.target}"
        if self.kind == "region":
            return f"{self.object} in {self.target}"
        x, y, z = self.position or (0, 0, 0)
        turned = f", turned as asked within {self.angle_tolerance:g} rad" if self.orientation is not None else ""
        return f"{self.object} at ({x:.2f}, {y:.2f}, {z:.2f}) within {self.tolerance:g} m{turned}"


@dataclass
class Goal:
    file: str
    items: list[Item] = field(default_factory=list)
    keep: list[str] = field(default_factory=list)
    scene: scenes.Scene | None = None  # a target scene: its items are made from it with the KB (goalplan)
    match: str = "identity"  # "class": interchangeable objects trade goal positions (matching.py)
    keep_lines: list[int | None] = field(default_factory=list)

    def objects(self) -> list[str]:
        return list(dict.fromkeys(i.object for i in self.items))


def read_goal(file: str, data: bytes, tolerance: float = DEFAULT_TOLERANCE, angle: float = DEFAULT_ANGLE) -> Goal:
    """A goal file, or a scene file as the target scene; InputError listing every problem. A
    target scene's orientations are goals too (within ``angle``, up to the boxes' symmetries)."""
    head = data[:4096]
    if b"pmk-goal" not in head:  # a scene: scene-format.md's checks, then its objects are the goal
        sc = scenes.parse_scene(file, data)
        return Goal(file, scene=sc, match="class", items=[Item("position", o.id, position=o.position, tolerance=tolerance,
                                                               orientation=o.orientation, angle_tolerance=angle, where=f"objects[{o.index}]")
                                                          for o in sc.objects])
    doc = load(file, data)
    if doc.problems:
        raise InputError(doc.problems, hint=HINT)
    goal = _read(doc)
    if doc.problems:
        raise InputError(doc.problems, hint=HINT)
    return goal


def _read(doc: Document) -> Goal:
    data = doc.data
    goal = Goal(doc.file)
    if not isinstance(data, dict):
        doc.bad((), f"a goal file is a mapping with 'pmk-goal: 1' and 'goal', got {kind(data)}")
        return goal
    keys(doc, (), data, ("pmk-goal", "goal", "keep", "match"))
    if "match" in data:
        if data["match"] in MATCHES:
            goal.match = data["match"]
        else:
            doc.bad(("match",), f"must be one of {', '.join(MATCHES)}, got {kind(data['match'])}")
    if data.get("pmk-goal") != 1 or isinstance(data.get("pmk-goal"), bool):
        doc.bad(("pmk-goal",), f"must be the integer 1, got {kind(data.get('pmk-goal'))}")
    items = data.get("goal")
    if not isinstance(items, list) or not items:
        got = "an empty list: there is nothing to plan for" if items == [] else kind(items)
        doc.bad(("goal",), f"must be a non-empty list of goal items ([mug1, on, tray1], {{object: mug1, region: PR5}}...), got {got}")
        items = []
    for k, item in enumerate(items):
        path = ("goal", k)
        where = f"goal[{k}]"
        line = doc.line(path)
        if isinstance(item, list):
            if len(item) != 3:
                doc.bad(path, f"a relation is [object, on|inside, what], got a list of {len(item)}")
                continue
            if item[1] not in RELATIONS:
                doc.bad((*path, 1), f"'{item[1]}' is not a relation a goal takes: on or inside (a region: {{object, region}})")
                continue
            a, b = name(doc, (*path, 0), item[0]), name(doc, (*path, 2), item[2])
            if a and b:
                if a == b:
                    doc.bad(path, f"{a} cannot be {item[1]} itself")
                else:
                    goal.items.append(Item(str(item[1]), a, b, where=where, line=line))
        elif isinstance(item, dict):
            keys(doc, path, item, ("object", "region", "position", "tolerance", "rpy", "orientation", "angle_tolerance"))
            obj = name(doc, (*path, "object"), item.get("object")) if "object" in item else None
            if "object" not in item:
                doc.bad(path, "missing: object, what must end there")
            if ("region" in item) == ("position" in item):
                doc.bad(path, "give region (a placement region) or position ([x, y, z], the box centre), one of them")
                continue
            turned = [k for k in ("rpy", "orientation", "angle_tolerance") if k in item]
            if "region" in item:
                if turned:
                    doc.bad((*path, turned[0]), "an orientation goes with a position ({object, position, rpy}), not a region")
                region = name(doc, (*path, "region"), item["region"])
                if obj and region:
                    goal.items.append(Item("region", obj, region, where=where, line=line))
            else:
                position = vector(doc, (*path, "position"), item["position"], 3, bounds.POSITION)
                tol = number(doc, (*path, "tolerance"), item["tolerance"], TOLERANCE) if "tolerance" in item else DEFAULT_TOLERANCE
                q, angle = _orientation(doc, path, item)
                if obj and position and tol is not None and angle is not None:
                    goal.items.append(Item("position", obj, position=position, tolerance=tol, orientation=q,  # type: ignore[arg-type]
                                           angle_tolerance=angle, where=where, line=line))
        else:
            doc.bad(path, f"an item is [object, on|inside, what] or {{object, region}} or {{object, position}}, got {kind(item)}")
    keep = data.get("keep", [])
    for k, ident in enumerate(keep if isinstance(keep, list) else [keep]):
        path = ("keep", k) if isinstance(keep, list) else ("keep",)
        found = name(doc, path, ident)
        if found:
            goal.keep.append(found)
            goal.keep_lines.append(doc.line(path))
    _contradictions(doc, goal)
    return goal


def _orientation(doc: Document, path: tuple, item: dict) -> tuple[tuple[float, float, float, float] | None, float | None]:
    """A position item's orientation (rpy, radians, or a quaternion x, y, z, w) and its angle
    tolerance; (None, default) when it gives none: the object keeps the orientation it has."""
    from pmk_cli.situation.geometry import quat_from_rpy

    angle = number(doc, (*path, "angle_tolerance"), item["angle_tolerance"], ANGLE_TOLERANCE) if "angle_tolerance" in item \
        else DEFAULT_ANGLE
    if "rpy" in item and "orientation" in item:
        doc.bad((*path, "orientation"), "give rpy or orientation, not both")
        return None, angle
    if "rpy" in item:
        rpy = vector(doc, (*path, "rpy"), item["rpy"], 3, bounds.ANGLE)
        return (quat_from_rpy(*rpy) if rpy else None), angle  # type: ignore[misc]
    if "orientation" in item:
        q = vector(doc, (*path, "orientation"), item["orientation"], 4, bounds.QUATERNION)
        if q is None:
            return None, angle
        norm = sum(v * v for v in q) ** 0.5
        if abs(norm - 1) > 1e-3:
            doc.bad((*path, "orientation"), f"a quaternion [x, y, z, w] of norm 1 (within 0.001), got norm {norm:.6g}")
            return None, angle
        return tuple(v / norm for v in q), angle  # type: ignore[return-value]
    if "angle_tolerance" in item:
        doc.bad((*path, "angle_tolerance"), "an angle tolerance needs an orientation: rpy or orientation")
    return None, angle


def _path(item: Item) -> tuple[object, ...]:
    """The key path of an item ("goal[3]" -> ("goal", 3)), for its line."""
    return ("goal", int(item.where[5:-1])) if item.where.startswith("goal[") else ("goal",)


def _contradictions(doc: Document, goal: Goal) -> None:
    """Items that cannot all hold, whatever the knowledge base says."""
    by_object: dict[str, list[Item]] = {}
    for item in goal.items:
        by_object.setdefault(item.object, []).append(item)
    for obj, items in by_object.items():
        places = [i for i in items if i.kind in ("region", "position")] + [i for i in items if i.kind in RELATIONS]
        relations = [i for i in items if i.kind in RELATIONS]
        regions = {i.target for i in items if i.kind == "region"}
        if len(regions) > 1:
            doc.bad(_path(places[-1]), f"{obj} cannot end in two places: {', '.join(i.describe() for i in places)}")
        # an object rests on or in one thing: on two things, or on one and inside another, cannot both hold
        if len({(i.kind, i.target) for i in relations}) > 1:
            doc.bad(_path(relations[-1]), f"{obj} cannot be {' and '.join(i.kind + ' ' + str(i.target) for i in relations)}: "
                                          "it rests on or in one thing")
        points = [i for i in items if i.kind == "position"]
        for k, a in enumerate(points):
            for b in points[k + 1:]:
                if max(abs(x - y) for x, y in zip(a.position, b.position)) > 2 * DEFAULT_TOLERANCE:  # type: ignore[arg-type]
                    doc.bad(_path(b), f"{obj} cannot end at two positions: {list(a.position)} ({a.where}) and {list(b.position)}")  # type: ignore[arg-type]
    relations = [i for i in goal.items if i.kind in RELATIONS]
    for k, a in enumerate(relations):
        for b in relations[k + 1:]:
            if (a.object, a.target) == (b.target, b.object):
                doc.bad(_path(b), f"{a.object} and {b.object} cannot each be on or inside the other ({a.where} and {b.where})")
    for k, ident in enumerate(goal.keep):
        if ident in by_object:
            doc.bad(("keep", k), f"{ident} must not be moved, and the goal says where it must end: "
                                 "if it is there already, leave it out of the goal")
