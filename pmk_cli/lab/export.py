"""`pmk lab export`: the knowledge base's labs, lab files and OWL ones alike, written back as one
lab file. It reads the ontology as written (the sources' own triples, not the closure: a
class's default is exported once, on the class), so a scene asserted with the exported lab in a
new knowledge base gets the same answers (a test runs the round trip both ways).

What has no key in the lab format (an OWL axiom beyond class defaults, say) is left out, and
the warnings say which subjects lost something.
"""

from __future__ import annotations

from collections import Counter, defaultdict

from pmk_cli.lab.equipment import GRIPPER_KINDS
from pmk_cli.lab.reading import APPROACHES
from pmk_cli.results import Result
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G
from pmk_cli.storage.reader import KB, Reader, opened
from pmk_cli.world.objects import axis_of, symmetry_of

ON, HAS_VALUE = f"<{t.OWL}onProperty>", f"<{t.OWL}hasValue>"
COMMENT = f"<{t.RDFS}comment>"
SECTIONS = (("robots", "Robot"), ("sensors", "Sensor"), ("regions", "PlacementRegion"), ("tasks", "Task"),
            ("furniture", "Furniture"), ("objects", "WSubject"))  # a lab file's section of each kind of individual
CLASS_FIGURES = {"mass": "mass", "contentMass": "content_mass", "friction": "friction", "payload": "payload",
                 "minAperture": "min_aperture", "maxAperture": "max_aperture", "maxPushForce": "max_push_force"}


class _Source:
    """The labs' own triples, indexed: s -> p -> [o] in the order written."""

    def __init__(self, rows: list[tuple[str, str, str, str]]) -> None:
        self.by: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
        for s, p, o, _src in rows:
            if o not in self.by[s][p]:
                self.by[s][p].append(o)

    def one(self, s: str, p: str) -> str | None:
        found = self.by.get(s, {}).get(p)
        return found[0] if found else None

    def all(self, s: str, p: str) -> list[str]:
        return list(self.by.get(s, {}).get(p, []))


def _num(term: str | None) -> float | int | None:
    if term is None:
        return None
    value = t.number(term)
    return int(value) if float(value).is_integer() and "." not in t.literal_parts(term)[0] and "e" not in t.literal_parts(term)[0].lower() else value


def _pose(src: _Source, node: str | None) -> dict | None:
    if node is None:
        return None
    values = [_num(src.one(node, t.pmk(k))) for k in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    if any(v is None for v in values[:3]):
        return None
    pose: dict[str, object] = {"position": [float(v) for v in values[:3]]}  # type: ignore[arg-type]
    if all(v is not None for v in values[3:]) and [float(v) for v in values[3:]] != [0.0, 0.0, 0.0, 1.0]:  # type: ignore[arg-type]
        pose["orientation"] = [float(v) for v in values[3:]]  # type: ignore[arg-type]
    return pose


def _size(src: _Source, node: str | None) -> list[float] | None:
    values = [_num(src.one(node, t.pmk(k))) for k in ("dx", "dy", "dz")] if node else []
    return [float(v) for v in values] if values and all(v is not None for v in values) else None  # type: ignore[arg-type]


def export_labs(path: KB) -> Result:
    import yaml

    with opened(path) as reader:
        doc, warnings = _document(reader)
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120, default_flow_style=None)
    return Result(doc, [], text=text, warnings=warnings)


def _document(reader: Reader) -> tuple[dict, list[str]]:
    store = reader.store
    listing = [k for k in store.meta("ontologies", []) or [] if k["name"] != "pmk.ttl"]  # type: ignore[union-attr]
    rows = [r for r in store.graph_rows(G.ONTOLOGY) if r[3] in {k["name"] for k in listing}]
    src = _Source(rows)
    v = reader
    is_a = lambda x, c: t.pmk(c) in v.types(x)  # noqa: E731
    subjects = [s for s in src.by if t.is_iri(s) and f"<{t.OWL}Ontology>" not in src.all(s, t.TYPE)]
    namespaces = Counter(s[1:-1].rsplit("#", 1)[0] + "#" if "#" in s else s[1:-1].rsplit("/", 1)[0] + "/" for s in subjects
                         if not s.startswith(f"<{t.PMK}"))
    namespace = namespaces.most_common(1)[0][0] if namespaces else "https://w3id.org/pmk/lab/exported#"
    prefixes = {ns: p for k in listing for p, ns in dict(k.get("prefixes") or {}).items()}
    env = next((s for s in subjects if t.pmk("SemanticEnvironment") in src.all(s, t.TYPE)), None)
    name = t.local_name(env) if env else "exported"
    out: dict[str, object] = {"pmk-lab": 1, "lab": name}
    if env and src.one(env, t.LABEL):
        out["label"] = t.value(src.one(env, t.LABEL))  # type: ignore[arg-type]
    out["namespace"] = namespace
    if namespace in prefixes:
        out["prefix"] = prefixes[namespace]
    warnings = [f"individuals of other namespaces than {namespace} get IRIs in it ({', '.join(sorted(namespaces)[:3])})"
                ] if len(namespaces) > 1 else []
    classes = [s for s in subjects if f"<{t.OWL}Class>" in src.all(s, t.TYPE) and not s.startswith(f"<{t.PMK}")]
    parts: set[str] = set()
    out["classes"] = {t.local_name(c): _class(src, c, parts, warnings) for c in classes}
    kinds = {"robots": [], "sensors": [], "furniture": [], "regions": [], "objects": [], "tasks": []}
    placed = set()
    for s in subjects:
        if s in classes or s == env or s.startswith(f"<{t.PMK}") or s in parts or not src.all(s, t.TYPE):
            continue
        section = next((key for key, cls in SECTIONS if is_a(s, cls)), None)  # the first that fits: a robot is a WSubject too
        if section:
            kinds[section].append(s)
    out["robots"] = {t.local_name(r): _robot(src, v, r, placed) for r in kinds["robots"]}
    out["sensors"] = {t.local_name(s): _sensor(src, s) for s in kinds["sensors"]}
    out["furniture"] = {t.local_name(f): _thing(src, f) for f in kinds["furniture"]}
    out["regions"] = {t.local_name(r): _region(src, r) for r in kinds["regions"]}
    out["objects"] = {t.local_name(o): _thing(src, o, obj=True) for o in kinds["objects"]}
    out["tasks"] = {t.local_name(x): _task(src, v, x) for x in kinds["tasks"]}
    return {k: val for k, val in out.items() if val != {}}, warnings


def _common(src: _Source, s: str, body: dict, label_default: str | None = None) -> dict:
    label = src.one(s, t.LABEL)
    if label and t.value(label) != label_default:
        body["label"] = t.value(label)
    comment = src.one(s, COMMENT)
    if comment:
        body["comment"] = t.value(comment)
    return body


def _own_class(src: _Source, s: str) -> str | None:
    types = [x for x in src.all(s, t.TYPE) if t.is_iri(x)]
    return t.local_name(types[0]) if types else None


def _class(src: _Source, c: str, parts: set[str], warnings: list[str]) -> dict:
    body: dict[str, object] = {}
    parents = [t.local_name(p) for p in src.all(c, t.SUBCLASS) if t.is_iri(p)]
    body["parent"] = parents[0] if len(parents) == 1 else parents
    grasp, push, placement = [], [], []
    for node in src.all(c, t.SUBCLASS):
        if t.is_iri(node):
            continue
        prop, value = src.one(node, ON), src.one(node, HAS_VALUE)
        if not prop or value is None:
            continue
        local = t.local_name(prop)
        if local == "hasSize":
            body["size"] = _size(src, value)
            parts.add(value)
        elif local in CLASS_FIGURES:
            body[CLASS_FIGURES[local]] = _num(value)
        elif local == "hasMaterial":
            body["material"] = t.local_name(value)
        elif local == "symmetry":
            if symmetry_of(value):
                body["symmetry"] = symmetry_of(value)
            else:  # a lab file's key takes box or cylinder only, and pmk reads any other value as box
                warnings.append(f"{t.local_name(c)}: pmk:symmetry {value} is not box or cylinder, left out (pmk reads it as box)")
        elif local == "hasGraspPart":
            parts.add(value)
            part: dict[str, object] = {"part": t.value(src.one(value, t.LABEL) or t.string(t.local_name(value)))}
            if src.one(value, t.pmk("width")):
                part["width"] = _num(src.one(value, t.pmk("width")))
            approach = src.one(value, t.pmk("approach"))
            part["approach"] = next((k for k, a in APPROACHES.items() if approach and t.local_name(approach) == a), "side")
            axis = src.one(value, t.pmk("closingAxis"))
            if axis and axis_of(axis):
                part["axis"] = axis_of(axis)
            elif axis:
                warnings.append(f"{t.local_name(value)}: pmk:closingAxis {axis} is not x, y or z, left out")
            part["id"] = t.local_name(value)
            grasp.append(part)
        elif local == "hasPushRegion":
            parts.add(value)
            push.append({"region": t.value(src.one(value, t.LABEL) or t.string(t.local_name(value))), "id": t.local_name(value)})
        elif local == "hasPlacementRegion":
            placement.append(t.local_name(value))
    if grasp:
        body["grasp"] = grasp
    if push:
        body["push"] = push
    if placement:
        body["placement"] = placement
    if src.one(c, t.pmk("detectorLabel")):
        body["detector_label"] = t.value(src.one(c, t.pmk("detectorLabel")))  # type: ignore[arg-type]
    return _common(src, c, body, t.local_name(c))


def _robot(src: _Source, v: Reader, r: str, placed: set[str]) -> dict:
    body: dict[str, object] = {"class": _own_class(src, r)}
    pose = _pose(src, src.one(r, t.pmk("hasPose")))
    if pose:
        body["pose"] = pose
    arms = {}
    for a in src.all(r, t.pmk("hasArm")):
        arm: dict[str, object] = {"class": _own_class(src, a)}
        if src.one(a, t.pmk("payload")):
            arm["payload"] = _num(src.one(a, t.pmk("payload")))
        reach = []
        for area in src.all(a, t.pmk("reaches")):
            lo = [float(_num(src.one(area, t.pmk(k))) or 0.0) for k in ("minX", "minY", "minZ")]
            hi = [float(_num(src.one(area, t.pmk(k))) or 0.0) for k in ("maxX", "maxY", "maxZ")]
            reach.append({"name": t.local_name(area), "min": lo, "max": hi})
        if reach:
            arm["reach"] = reach
        if src.one(a, t.pmk("reachMap")):  # from a URDF: the map itself, so the lab needs no URDF to answer again
            arm["reach_map"] = t.value(src.one(a, t.pmk("reachMap")))
        g = src.one(a, t.pmk("hasGripper"))
        if g:
            gripper: dict[str, object] = {"id": t.local_name(g)}
            cls = _own_class(src, g)
            if cls in GRIPPER_KINDS.values():
                gripper["kind"] = next(k for k, c in GRIPPER_KINDS.items() if c == cls)
            elif cls and cls != "Gripper":
                gripper["class"] = cls
            for prop, key in (("minAperture", "min_aperture"), ("maxAperture", "max_aperture"), ("maxPushForce", "max_push_force")):
                if src.one(g, t.pmk(prop)):
                    gripper[key] = _num(src.one(g, t.pmk(prop)))
            arm["gripper"] = gripper
        carried = src.all(a, t.pmk("carries")) + [s for s in src.by if src.one(s, t.pmk("mountedOn")) == a]
        if carried:
            arm["carries"] = sorted({t.local_name(s) for s in carried})
        arms[t.local_name(a)] = _common(src, a, arm)
    body["arms"] = arms
    return _common(src, r, body)


def _sensor(src: _Source, s: str) -> dict:
    body: dict[str, object] = {"kind": _own_class(src, s)}
    pose, mount = _pose(src, src.one(s, t.pmk("hasPose"))), _pose(src, src.one(s, t.pmk("mountPose")))
    if pose:
        body["pose"] = pose
    if mount:
        body["mount"] = mount
    if src.one(s, t.pmk("frameId")):
        body["frame_id"] = t.value(src.one(s, t.pmk("frameId")))  # type: ignore[arg-type]
    low, high = _num(src.one(s, t.pmk("minRange"))), _num(src.one(s, t.pmk("maxRange")))
    if low is not None and high is not None:
        body["range"] = [float(low), float(high)]
    seen = src.all(s, t.pmk("observedRegion"))
    if seen:
        body["observes"] = t.local_name(seen[0]) if len(seen) == 1 else [t.local_name(x) for x in seen]
    foi = src.one(s, t.pmk("hasFeatureOfInterest"))
    if foi:
        body["feature"] = t.local_name(foi)
    process = src.one(s, t.pmk("usesProcess"))
    if process:
        proc: dict[str, object] = {"name": t.local_name(process)}
        if src.one(process, t.pmk("implementation")):
            proc["implementation"] = t.value(src.one(process, t.pmk("implementation")))  # type: ignore[arg-type]
        props = src.all(foi, t.pmk("hasObservableProperty")) if foi else []
        if props:
            proc["observes"] = [t.local_name(p) for p in props]
        body["process"] = _common(src, process, proc, t.local_name(process))
    return _common(src, s, body)


def _thing(src: _Source, x: str, obj: bool = False) -> dict:
    body: dict[str, object] = {"class": _own_class(src, x)}
    if obj and src.one(x, t.pmk("tagId")):
        body["tag"] = int(t.number(src.one(x, t.pmk("tagId"))))  # type: ignore[arg-type]
    if obj and src.all(x, t.pmk("hasPlacementRegion")):
        body["regions"] = [t.local_name(r) for r in src.all(x, t.pmk("hasPlacementRegion"))]
    pose = _pose(src, src.one(x, t.pmk("hasPose")))
    if pose:
        body["pose"] = pose
    size = _size(src, src.one(x, t.pmk("hasSize")))
    if size:
        body["size"] = size
    if obj and src.one(x, t.pmk("mass")):
        body["mass"] = _num(src.one(x, t.pmk("mass")))
    return _common(src, x, body)


def _region(src: _Source, r: str) -> dict:
    values = [float(_num(src.one(r, t.pmk(k))) or 0.0) for k in ("minX", "minY", "maxX", "maxY")]
    surface = src.one(r, t.pmk("onSurface"))
    body: dict[str, object] = {"on": t.local_name(surface) if surface else None, "min": values[:2], "max": values[2:]}
    return _common(src, r, body)


def _task(src: _Source, v: Reader, x: str) -> dict:
    body: dict[str, object] = {"class": _own_class(src, x)}
    target = src.one(x, t.pmk("targetClass"))
    if target:
        body["for"] = t.local_name(target)
    steps = sorted(src.all(x, t.pmk("hasSubTask")), key=lambda s: _num(src.one(s, t.pmk("order"))) or 0)
    prefix = f"{t.local_name(x)}_"
    body["steps"] = [{t.local_name(s).removeprefix(prefix): _own_class(src, s)} for s in steps]
    uses = [t.local_name(f) for s in steps for f in src.all(s, t.pmk("hasAtomicFunction"))]
    if uses:
        body["uses"] = list(dict.fromkeys(uses))
    return _common(src, x, body)
