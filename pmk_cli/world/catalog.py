"""`pmk list KIND`: the names an argument can take (objects, regions, arms, robots, sensors,
tasks), with what each is, so that nobody has to write SPARQL to find "PR5". The kinds and
their classes are :data:`pmk_cli.storage.reader.KINDS`, the same ones a misspelt name is
checked against."""

from __future__ import annotations

from pmk_cli.errors import UsageError
from pmk_cli.results import Result, Table, Vector
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G
from pmk_cli.storage.reader import KB, KINDS, opened
from pmk_cli.world.model import World

PLURAL = {plural: kind for kind, (_cls, plural) in KINDS.items()}


def list_kind(path: KB, plural: str) -> Result:
    kind = PLURAL.get(plural)
    if kind is None:
        raise UsageError(f"unknown kind '{plural}'", hint=f"one of: {', '.join(PLURAL)}")
    with opened(path) as reader:
        world = World.of(reader)
        rows = [_describe(world, kind, term) for term in reader.members(kind)]
    rows.sort(key=lambda r: r["id"])
    extra = [k for k in rows[0] if k not in ("id", "class")] if rows else []
    table = Table(["id", "class", *(k.replace("_", " ") for k in extra)],
                  [[r["id"], r["class"], *(_cell(k, r[k]) for k in extra)] for r in rows], title=plural)
    return Result(rows, [table])


def _cell(key: str, value: object) -> object:
    """A row's value as a table cell: points and intervals as vectors (their own CSV columns)."""
    if key in VECTORS and isinstance(value, list):
        return Vector(value, VECTORS[key]) if value else None
    return value


VECTORS = {"position": ("x", "y", "z"), "x": ("min", "max"), "y": ("min", "max")}


def _describe(world: World, kind: str, term: str) -> dict[str, object]:
    v = world.view
    classes = v.asserted_types(term)
    row: dict[str, object] = {"id": t.local_name(term), "class": t.local_name(classes[0]) if classes else None}
    name = lambda x: t.local_name(x) if x else None  # noqa: E731
    if kind == "object":
        pose = v.pose(term)
        row["position"] = list(pose[0]) if pose else []
        scene = v.memo("scene sources", lambda: set(v.store.sources(G.ASSERTED)))
        row["from"] = "scene" if row["id"] in scene else "ontology"
    elif kind == "region":
        region = world.region(term)
        row["surface"] = region.surface if region else name(v.value(term, t.pmk("onSurface")))
        row["x"] = [region.min_x, region.max_x] if region else []
        row["y"] = [region.min_y, region.max_y] if region else []
    elif kind == "arm":
        row["robot"] = name(v.value(term, t.pmk("armOf")))
        row["gripper"] = name(v.value(term, t.pmk("hasGripper")))
        row["payload"] = v.number(term, t.pmk("payload"))
    elif kind == "robot":
        row["arms"] = [t.local_name(a) for a in v.values(term, t.pmk("hasArm"))]
    elif kind == "sensor":
        row["mounted_on"] = name(v.value(term, t.pmk("mountedOn")))
        frame = v.value(term, t.pmk("frameId"))
        row["frame_id"] = str(t.value(frame)) if frame else None
    elif kind == "task":
        row["label"] = v.label(term)
        row["for"] = name(v.value(term, t.pmk("targetClass")))
    return row
