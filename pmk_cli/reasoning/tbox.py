"""The ontology's closure compiled into lookup tables for the incremental reasoner.

Built once per ontology (at materialisation) from the OWL 2 RL closure, stored as JSON in the
knowledge base, and loaded by every assert: with these tables the entailments of a new
individual are dictionary look-ups, not another pass over the whole ontology.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend

_O = t.OWL
_R = t.RDFS
SUBCLASS = t.SUBCLASS
TYPE = t.TYPE
SUBPROP = f"<{_R}subPropertyOf>"
DOMAIN = f"<{_R}domain>"
RANGE = f"<{_R}range>"
LABEL = t.LABEL
INVERSE = f"<{_O}inverseOf>"
ON_PROPERTY = f"<{_O}onProperty>"
HAS_VALUE = f"<{_O}hasValue>"
SOME = f"<{_O}someValuesFrom>"
ALL = f"<{_O}allValuesFrom>"
INTERSECTION = f"<{_O}intersectionOf>"
DISJOINT = f"<{_O}disjointWith>"
COMPLEMENT = f"<{_O}complementOf>"
CHAIN = f"<{_O}propertyChainAxiom>"
HAS_KEY = f"<{_O}hasKey>"
MAX_CARD = f"<{_O}maxCardinality>"
MAX_QCARD = f"<{_O}maxQualifiedCardinality>"
FIRST = f"<{t.RDF}first>"
REST = f"<{t.RDF}rest>"
NIL = f"<{t.RDF}nil>"
OWL_CLASS = f"<{_O}Class>"
SYMMETRIC = f"<{_O}SymmetricProperty>"
TRANSITIVE = f"<{_O}TransitiveProperty>"
FUNCTIONAL = f"<{_O}FunctionalProperty>"
INV_FUNCTIONAL = f"<{_O}InverseFunctionalProperty>"
SINGLE_VALUED = t.pmk("singleValued")


@dataclass
class TBox:
    supers: dict[str, list[str]] = field(default_factory=dict)
    has_value: dict[str, list[str]] = field(default_factory=dict)      # R -> [p, v]
    some: dict[str, list[str]] = field(default_factory=dict)           # R -> [p, D]
    every: dict[str, list[str]] = field(default_factory=dict)          # R -> [p, D]
    intersections: dict[str, list[str]] = field(default_factory=dict)  # C -> [C1..Cn]
    superprops: dict[str, list[str]] = field(default_factory=dict)
    inverses: dict[str, list[str]] = field(default_factory=dict)
    symmetric: list[str] = field(default_factory=list)
    transitive: list[str] = field(default_factory=list)
    domain: dict[str, list[str]] = field(default_factory=dict)
    range: dict[str, list[str]] = field(default_factory=dict)
    disjoint: dict[str, list[str]] = field(default_factory=dict)
    # properties whose use fires a rule the incremental engine leaves to owlrl (equality,
    # property chains, keys, max cardinality)
    equality: list[str] = field(default_factory=list)
    single_valued: list[str] = field(default_factory=list)
    declared_by: dict[str, list[str]] = field(default_factory=dict)    # hasValue R -> classes with C subClassOf R stated
    classes: list[str] = field(default_factory=list)
    labels: dict[str, list[str]] = field(default_factory=dict)

    # ---- derived indexes (not stored) -------------------------------------------------
    def __post_init__(self) -> None:
        self.index()

    def index(self) -> None:
        self.hv_by_pv: dict[tuple[str, str], list[str]] = defaultdict(list)
        for r, (p, v) in self.has_value.items():
            self.hv_by_pv[(p, v)].append(r)
        self.hv_props = {p for p, _v in self.hv_by_pv}  # properties some hasValue restriction is on
        self.some_by_p: dict[str, list[str]] = defaultdict(list)
        for r, (p, _d) in self.some.items():
            self.some_by_p[p].append(r)
        self.some_by_filler: dict[str, list[str]] = defaultdict(list)
        for r, (_p, d) in self.some.items():
            self.some_by_filler[d].append(r)
        self.every_by_p: dict[str, list[str]] = defaultdict(list)
        for r, (p, _d) in self.every.items():
            self.every_by_p[p].append(r)
        self.inter_by_member: dict[str, list[str]] = defaultdict(list)
        for c, members in self.intersections.items():
            for m in members:
                self.inter_by_member[m].append(c)
        self.symmetric_set = set(self.symmetric)
        self.transitive_set = set(self.transitive)
        self.single_set = set(self.single_valued)
        self.equality_set = set(self.equality)
        self.super_sets = {c: set(s) for c, s in self.supers.items()}

    def to_json(self) -> dict[str, object]:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}

    @classmethod
    def from_json(cls, data: dict[str, object]) -> TBox:
        return cls(**data)  # type: ignore[arg-type]

    # ---- questions ----------------------------------------------------------------------
    def is_subclass(self, c: str, d: str) -> bool:
        return c == d or d in self.super_sets.get(c, ())

    def superclasses(self, c: str) -> set[str]:
        return self.super_sets.get(c, {c})


def compile_tbox(closure: Iterable[tuple[str, str, str]], source: Iterable[tuple[str, str, str]]) -> TBox:
    """Compile the closure (every triple, ontology plus entailments) into a TBox.
    ``source`` is the ontology as written, for which class states which default."""
    by_sp: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    types: dict[str, set[str]] = defaultdict(set)
    triples = list(closure)
    for s, p, o in triples:
        by_sp[s][p].append(o)
        if p == TYPE:
            types[s].add(o)

    def one(s: str, p: str) -> str | None:
        values = by_sp.get(s, {}).get(p)
        return values[0] if values else None

    def rdf_list(head: str) -> list[str]:
        items, seen = [], set()
        while head != NIL and head not in seen:
            seen.add(head)
            first = one(head, FIRST)
            if first is None:
                break
            items.append(first)
            head = one(head, REST) or NIL
        return items

    tb = TBox()
    supers: dict[str, set[str]] = defaultdict(set)
    superprops: dict[str, set[str]] = defaultdict(set)
    inverses: dict[str, set[str]] = defaultdict(set)
    domain: dict[str, set[str]] = defaultdict(set)
    rng: dict[str, set[str]] = defaultdict(set)
    disjoint: dict[str, set[str]] = defaultdict(set)
    equality: set[str] = set()
    for s, p, o in triples:
        if p == SUBCLASS:
            supers[s].add(o)
            supers[s].add(s)
        elif p == SUBPROP and s != o:
            superprops[s].add(o)
        elif p == INVERSE:
            inverses[s].add(o)
            inverses[o].add(s)
        elif p == DOMAIN:
            domain[s].add(o)
        elif p == RANGE and not o.startswith(f"<{t.XSD}") and o != f"<{_R}Literal>":
            rng[s].add(o)
        elif p == DISJOINT:
            disjoint[s].add(o)
            disjoint[o].add(s)
        elif p == INTERSECTION:
            tb.intersections[s] = rdf_list(o)
        elif p in (CHAIN, HAS_KEY):
            # prp-spo2 and prp-key fire on the use of the listed properties
            equality.update(rdf_list(o))
        elif p == SINGLE_VALUED and t.value(o) is True:
            tb.single_valued.append(s)
    for r, props in by_sp.items():
        prop = props.get(ON_PROPERTY, [None])[0]
        if prop is None:
            continue
        if HAS_VALUE in props:
            tb.has_value[r] = [prop, props[HAS_VALUE][0]]
        if SOME in props:
            tb.some[r] = [prop, props[SOME][0]]
        if ALL in props:
            tb.every[r] = [prop, props[ALL][0]]
        if MAX_CARD in props or MAX_QCARD in props:
            equality.add(prop)
    for s, kinds in types.items():
        if SYMMETRIC in kinds:
            tb.symmetric.append(s)
        if TRANSITIVE in kinds:
            tb.transitive.append(s)
        if FUNCTIONAL in kinds or INV_FUNCTIONAL in kinds:
            equality.add(s)
        if OWL_CLASS in kinds and t.is_iri(s):
            tb.classes.append(s)
    for s, p, o in source:
        if p == SUBCLASS and o in tb.has_value and t.is_iri(s):
            tb.declared_by.setdefault(o, []).append(s)
    for s, props in by_sp.items():
        if LABEL in props and t.is_iri(s):
            tb.labels[s] = sorted({str(t.value(v)) for v in props[LABEL]})
    tb.supers = {c: sorted(v) for c, v in supers.items()}
    tb.superprops = {p: sorted(v) for p, v in superprops.items()}
    tb.inverses = {p: sorted(v) for p, v in inverses.items()}
    tb.domain = {p: sorted(v) for p, v in domain.items()}
    tb.range = {p: sorted(v) for p, v in rng.items()}
    tb.disjoint = {c: sorted(v) for c, v in disjoint.items()}
    tb.equality = sorted(equality)
    tb.single_valued.sort()
    tb.symmetric.sort()
    tb.transitive.sort()
    tb.classes.sort()
    tb.index()
    return tb


def load_tbox(store: Backend) -> TBox:
    """The TBox compiled when the knowledge base's ontologies were last loaded."""
    return TBox.from_json(store.meta("tbox"))  # type: ignore[arg-type]
