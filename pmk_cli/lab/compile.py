"""A lab, read (:mod:`reading`), as the triples of the ontology's schema and instance layers:
what `ontology/ioc-lab.ttl` holds for the IOC-Lab, in the same shape, so every command answers
from a lab file through the code that answers from an OWL one.

Class defaults are `owl:hasValue` restrictions (OWL 2 RL gives every instance its class's
facts), a class's size, grasp parts and push regions are individuals of their own (CupSize,
CupRimWall), poses and sizes of individuals are nodes named after them (mainTable_pose). The
same file gives the same triples, in the same order: the blank nodes are named by class and
property, never by a counter over the file.
"""

from __future__ import annotations

from collections import defaultdict
from decimal import Decimal

from pmk_cli.lab.model import Entry, Lab, LabClass, Pose
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
TYPE, LABEL, COMMENT = t.TYPE, t.LABEL, f"<{t.RDFS}comment>"
OWL = {k: f"<{t.OWL}{k}>" for k in ("Ontology", "Class", "Restriction", "onProperty", "hasValue")}
INTEGERS = {"tagId", "order"}
TEXTS = {"frameId", "implementation", "detectorLabel", "reachMap", "symmetry"}


def decimal(value: float) -> str:
    """A number as Turtle writes 0.15: an xsd:decimal (so that a lab file and the same lab in
    Turtle give the same literals)."""
    return f'"{format(Decimal(repr(float(value))), "f")}"^^<{t.XSD}decimal>'


def literal(prop: str, value: object) -> str:
    if prop in INTEGERS:
        return t.integer(int(value))  # type: ignore[call-overload]
    if prop in TEXTS or isinstance(value, str) and not value.startswith("<"):
        return t.string(str(value))
    if isinstance(value, str):
        return value  # a term
    return decimal(float(value))  # type: ignore[arg-type]


def compile_lab(lab: Lab) -> list[Triple]:
    out: list[Triple] = []
    base = lab.namespace.rstrip("#/")
    out.append((t.iri(base), TYPE, OWL["Ontology"]))
    out.append((t.iri(base), LABEL, t.string(lab.label or lab.name)))
    env = lab.iri(lab.name)
    out += [(env, TYPE, t.pmk("SemanticEnvironment")), (env, LABEL, t.string(lab.label or lab.name))]
    if lab.comment:
        out.append((env, COMMENT, t.string(lab.comment)))
    for cls in lab.classes:
        out += _class(lab, cls)
    for entry in lab.entries:
        out += _entry(lab, entry, env)
    for foi, props in sorted(lab.observes.items()):
        out += [(foi, t.pmk("hasObservableProperty"), p) for p in props]
    return out


def _class(lab: Lab, cls: LabClass) -> list[Triple]:
    me = lab.iri(cls.name)
    out = [(me, TYPE, OWL["Class"]), (me, LABEL, t.string(cls.label or cls.name))]
    out += [(me, t.SUBCLASS, parent) for parent in cls.parents]
    restrictions: list[tuple[str, str]] = []  # (property, value term)
    parts: list[Triple] = []
    if "size" in cls.values:
        node = lab.iri(f"{cls.name}Size")
        parts += [(node, TYPE, t.pmk("Size"))] + [(node, t.pmk(k), decimal(v)) for k, v in zip(("dx", "dy", "dz"), cls.values["size"])]  # type: ignore[call-overload]
        restrictions.append(("hasSize", node))
    for prop, value in cls.values.items():
        if prop == "size":
            continue
        if prop == "detectorLabel":  # an annotation of the class itself, not a default of its members
            out.append((me, t.pmk(prop), t.string(str(value))))
        else:
            restrictions.append((prop, literal(prop, value)))
    for part in cls.grasp:
        node = lab.iri(part.id)
        parts += [(node, TYPE, t.pmk("GraspPart")), (node, LABEL, t.string(part.label))]
        if part.width is not None:
            parts.append((node, t.pmk("width"), decimal(part.width)))
        if part.approach:
            parts.append((node, t.pmk("approach"), part.approach))
        if part.axis:
            parts.append((node, t.pmk("closingAxis"), t.string(part.axis)))
        restrictions.append(("hasGraspPart", node))
    for part in cls.push:
        node = lab.iri(part.id)
        parts += [(node, TYPE, t.pmk("PushRegion")), (node, LABEL, t.string(part.label))]
        restrictions.append(("hasPushRegion", node))
    restrictions += [("hasPlacementRegion", lab.iri(r)) for r in cls.placement]
    count: dict[str, int] = defaultdict(int)
    for prop, value in restrictions:
        count[prop] += 1
        node = f"_:{_bnode(lab.prefix)}_{_bnode(cls.name)}_{prop}_{count[prop]}"
        out += [(me, t.SUBCLASS, node), (node, TYPE, OWL["Restriction"]), (node, OWL["onProperty"], t.pmk(prop)),
                (node, OWL["hasValue"], value)]
    if cls.comment:
        out.append((me, COMMENT, t.string(cls.comment)))
    return out + parts


def _bnode(prefix: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in prefix)


def _pose(lab: Lab, node_name: str, pose: Pose) -> tuple[str, list[Triple]]:
    node = lab.iri(node_name)
    values = (*pose.position, *pose.orientation)
    return node, [(node, TYPE, t.pmk("Pose"))] + [(node, t.pmk(k), decimal(v)) for k, v in zip(("x", "y", "z", "qx", "qy", "qz", "qw"), values)]


def _entry(lab: Lab, entry: Entry, env: str) -> list[Triple]:
    me = lab.iri(entry.id)
    out = [(me, TYPE, entry.cls)]
    if entry.label:
        out.append((me, LABEL, t.string(entry.label)))
    if entry.kind == "robot" or (entry.kind == "sensor" and entry.pose is not None):  # in the lab; a mounted sensor moves with its arm
        out.append((me, t.pmk("locatedIn"), env))
    if entry.pose is not None:
        node, triples = _pose(lab, f"{entry.id}_pose", entry.pose)
        out.append((me, t.pmk("hasPose"), node))
        out += triples
    mount = entry.values.get("mount")
    if isinstance(mount, Pose):
        node, triples = _pose(lab, f"{entry.id}_mount", mount)
        out.append((me, t.pmk("mountPose"), node))
        out += triples
    size = entry.values.get("size")
    if size is not None:
        node = lab.iri(f"{entry.id}_size")
        out.append((me, t.pmk("hasSize"), node))
        out += [(node, TYPE, t.pmk("Size"))] + [(node, t.pmk(k), decimal(v)) for k, v in zip(("dx", "dy", "dz"), size)]  # type: ignore[call-overload]
    for prop, value in entry.values.items():
        if prop not in ("size", "mount"):
            out.append((me, t.pmk(prop), literal(prop, value)))
    for prop, targets in entry.links.items():
        out += [(me, t.pmk(prop), x if x.startswith("<") else lab.iri(x)) for x in targets]
    if entry.comment:
        out.append((me, COMMENT, t.string(entry.comment)))
    return out


def turtle(triples: list[Triple], prefixes: dict[str, str]) -> str:
    """The triples as Turtle, one subject a paragraph, in the order they were made (what `pmk lab
    compile` prints, for reading and for other OWL tools)."""
    names = {**prefixes, **{k: v for k, v in t.PREFIXES.items() if k in ("pmk", "rdf", "rdfs", "owl", "xsd")}}
    def shown(term: str) -> str:
        if t.is_iri(term):
            short = t.compact(term[1:-1], names)
            return short if short != term[1:-1] else term
        if term.endswith((f"^^<{t.XSD}decimal>", f"^^<{t.XSD}integer>")):
            return t.literal_parts(term)[0]  # Turtle's own numbers: 0.15, 4
        return term

    lines = [f"@prefix {p}: <{ns}> ." for p, ns in sorted(names.items())] + [""]
    by_subject: dict[str, list[tuple[str, str]]] = {}
    for s, p, o in triples:
        by_subject.setdefault(s, []).append((p, o))
    for s, pairs in by_subject.items():
        body = " ;\n    ".join(f"{'a' if p == TYPE else shown(p)} {shown(o)}" for p, o in pairs)
        lines.append(f"{shown(s)} {body} .")
    return "\n".join(lines) + "\n"
