"""Reasoning for object features: once perception gives the object's id, everything the
knowledge base knows and infers about it (section 5.3)."""

from __future__ import annotations

from pmk_cli.results import Result, Table, Vector
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import HAS_POSE, KB, opened

OWL_PREFIX = f"<{t.OWL}"


def name_of(term: str, iri: bool) -> str:
    return t.lexical(term) if iri and t.is_iri(term) else t.local_name(term)


def most_specific(tb_supers: dict[str, list[str]], classes: list[str]) -> str | None:
    for c in classes:
        if all(c == d or d in tb_supers.get(c, ()) for d in classes):
            return c
    return classes[0] if classes else None


def query_features(path: KB, obj: str, iri: bool = False) -> Result:
    with opened(path) as view:
        store = view.store
        x = view.resolve(obj)
        types = view.types(x)
        named = sorted(c for c in types if t.is_iri(c) and not c.startswith(OWL_PREFIX))
        asserted = view.asserted_types(x)
        supers = {c: [o for _, o in store.objects(c, t.SUBCLASS)] for c in asserted}
        cls = most_specific(supers, asserted)
        pose = view.pose(x, HAS_POSE)
        size = view.size(x)
        mass = view.number(x, t.pmk("mass"))
        material = view.value(x, t.pmk("hasMaterial"))
        color = view.value(x, t.pmk("hasColor"))
        tag = view.value(x, t.pmk("tagId"))
        filled = view.value(x, t.pmk("filled"))
        components = view.values(x, t.pmk("hasComponent"))
        friction = view.number(x, t.pmk("friction"))
        stamp = view.number(x, t.pmk("stamp"))
        pose_node = view.value(x, HAS_POSE)
        provenance = None
        if pose_node and view.value(pose_node, t.pmk("origin")):
            sensor, process = view.value(pose_node, t.pmk("observedBy")), view.value(pose_node, t.pmk("observedWith"))
            provenance = {"sensor": name_of(sensor, iri) if sensor else None, "process": name_of(process, iri) if process else None,
                          "stamp": view.number(pose_node, t.pmk("stamp")), "origin": t.value(view.value(pose_node, t.pmk("origin")))}
        data = {
            "object": name_of(x, iri),
            "class": name_of(cls, iri) if cls else None,
            "classes": sorted({name_of(c, iri) for c in named}),
            "position": list(pose[0]) if pose else None,
            "orientation": list(pose[1]) if pose else None,
            "size": list(size) if size else None,
            "mass": mass,
            "material": view.label(material) if material else None,
            "color": view.label(color) if color else None,
            "tag": int(t.number(tag)) if tag else None,
            "filled": bool(t.value(filled)) if filled else False,
            "components": sorted(name_of(c, iri) for c in components),
            "friction": friction,
            "stamp": stamp,
            "provenance": provenance,
        }
    rows = [[k, _cell(v)] for k, v in data.items() if k != "provenance"]
    if provenance:
        rows += [[f"provenance {k}", _fmt(v)] for k, v in provenance.items()]
    return Result(data, [Table(["feature", "value"], rows, title=f"features of {data['object']}")])


def _cell(value: object) -> object:
    if isinstance(value, list) and value and all(isinstance(v, float) for v in value):
        return Vector(value)  # a position, an orientation, a size
    if isinstance(value, list):
        return [_fmt(v) for v in value]
    return _fmt(value)


def _fmt(value: object) -> object:
    if isinstance(value, bool):
        return "true" if value else "false"
    return value
