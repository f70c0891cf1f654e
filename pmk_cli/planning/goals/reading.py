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
TOLERANCE = bounds.Bound("a goal's tolerance", "m", 0.001, 1.0)
HINT = "fix the listed items; the goal format is docs/goals.md in pmk's repository"


@dataclass(frozen=True)
class Item:
    """One thing that must hold at the end."""

    kind: str  # "on" | "inside" | "region" | "position"
    object: str
    target: str | None = None  # what it is on or inside, or the region
    position: tuple[float, float, float] | None = None  # world frame (a scene goal's, after its frame)
    tolerance: float = DEFAULT_TOLERANCE
    where: str = ""  # goal[2], for messages

    def text(self) -> object:
        """As the user wrote it (the JSON's "goal")."""
        if self.kind in RELATIONS:
            return [self.object, self.kind, self.target]
        if self.kind == "region":
            return {"object": self.object, "region": self.target}
        return {"object": self.object, "position": list(self.position or ()), "tolerance": self.tolerance}

    def describe(self) -> str:
        if self.kind in RELATIONS:
            return f"{self.object} {self.kind} {self.target}"
        if self.kind == "region":
            return f"{self.object} in {self.target}"
        x, y, z = self.position or (0, 0, 0)
        return f"{self.object} at ({x:.2f}, {y:.2f}, {z:.2f}) within {self.tolerance:g} m"


@dataclass
class Goal:
    file: str
    items: list[Item] = field(default_factory=list)
    keep: list[str] = field(default_factory=list)
    scene: scenes.Scene | None = None  # a target scene: its items are made from it with the KB (goalplan)
    match: str = "identity"  # "class": interchangeable objects trade goal positions (planning/matching.py)

    def objects(self) -> list[str]:
        return list(dict.fromkeys(i.object for i in self.items))


def read_goal(file: str, data: bytes, tolerance: float = DEFAULT_TOLERANCE) -> Goal:
    """A goal file, or a scene file as the target scene; InputError listing every problem."""
    head = data[:4096]
    if b"pmk-goal" not in head:  # a scene: scene-format.md's checks, then its objects are the goal
        sc = scenes.parse_scene(file, data)
        return Goal(file, scene=sc, match="class", items=[Item("position", o.id, position=o.position, tolerance=tolerance, where=f"objects[{o.index}]")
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
        doc.bad(("goal",), f"must be a non-empty list of goal items, got {kind(items)}")
        items = []
    for k, item in enumerate(items):
        path = ("goal", k)
        where = f"goal[{k}]"
        if isinstance(item, list):
            if len(item) != 3 or item[1] not in RELATIONS:
                doc.bad(path, f"a relation is [object, on|inside, what], got {kind(item)}")
                continue
            a, b = name(doc, (*path, 0), item[0]), name(doc, (*path, 2), item[2])
            if a and b:
                if a == b:
                    doc.bad(path, f"{a} cannot be {item[1]} itself")
                else:
                    goal.items.append(Item(str(item[1]), a, b, where=where))
        elif isinstance(item, dict):
            keys(doc, path, item, ("object", "region", "position", "tolerance"))
            obj = name(doc, (*path, "object"), item.get("object")) if "object" in item else None
            if "object" not in item:
                doc.bad(path, "missing: object, what must end there")
            if ("region" in item) == ("position" in item):
                doc.bad(path, "give region (a placement region) or position ([x, y, z], the box centre), one of them")
                continue
            if "region" in item:
                region = name(doc, (*path, "region"), item["region"])
                if obj and region:
                    goal.items.append(Item("region", obj, region, where=where))
            else:
                position = vector(doc, (*path, "position"), item["position"], 3, bounds.POSITION)
                tol = number(doc, (*path, "tolerance"), item["tolerance"], TOLERANCE) if "tolerance" in item else DEFAULT_TOLERANCE
                if obj and position and tol is not None:
                    goal.items.append(Item("position", obj, position=position, tolerance=tol, where=where))  # type: ignore[arg-type]
        else:
            doc.bad(path, f"an item is [object, on|inside, what] or {{object, region}} or {{object, position}}, got {kind(item)}")
    keep = data.get("keep", [])
    for k, ident in enumerate(keep if isinstance(keep, list) else [keep]):
        found = name(doc, ("keep", k) if isinstance(keep, list) else ("keep",), ident)
        if found:
            goal.keep.append(found)
    _contradictions(doc, goal)
    return goal


def _contradictions(doc: Document, goal: Goal) -> None:
    """Items that cannot all hold, whatever the knowledge base says."""
    by_object: dict[str, list[Item]] = {}
    for item in goal.items:
        by_object.setdefault(item.object, []).append(item)
    for obj, items in by_object.items():
        places = [i for i in items if i.kind in ("region", "position")] + [i for i in items if i.kind in RELATIONS]
        supports = {i.target for i in items if i.kind in RELATIONS}
        regions = {i.target for i in items if i.kind == "region"}
        positions = [i.position for i in items if i.kind == "position"]
        if len(regions) > 1 or len(supports) > 1 and all(i.kind == "inside" for i in items if i.kind in RELATIONS) and len(
                [i for i in items if i.kind == "inside"]) > 1:
            doc.bad(("goal",), f"{obj} cannot end in two places: {', '.join(i.describe() for i in places)}")
        for a in positions:
            for b in positions:
                if a is not b and a and b and max(abs(x - y) for x, y in zip(a, b)) > 2 * DEFAULT_TOLERANCE:
                    doc.bad(("goal",), f"{obj} cannot end at two positions: {a} and {b}")
    inside = {(i.object, i.target) for i in goal.items if i.kind in RELATIONS}
    for a, b in inside:
        if (b, a) in inside:
            doc.bad(("goal",), f"{a} and {b} cannot each be on or inside the other")
    for k, ident in enumerate(goal.keep):
        if ident in by_object:
            doc.bad(("keep", k), f"{ident} must not be moved, and the goal says where it must end: "
                                 "if it is there already, leave it out of the goal")
