"""The ontology's closure compiled into lookup tables for the incremental reasoner.

Built once per ontology (at materialisation) from the OWL 2 RL closure, stored as JSON in the
knowledge base, and loaded by every assert: with these tables the entailments of a new
individual are dictionary look-ups, not another pass over the whole ontology.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation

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
ON_CLASS = f"<{_O}onClass>"
ON_DATARANGE = f"<{_O}onDataRange>"
ONE_OF = f"<{_O}oneOf>"
EQUIVALENT = f"<{_O}equivalentClass>"
UNION = f"<{_O}unionOf>"
DATATYPE = f"<{_R}Datatype>"
SAME_AS = f"<{_O}sameAs>"
DIFFERENT = f"<{_O}differentFrom>"
MEMBERS = f"<{_O}members>"
DISTINCT_MEMBERS = f"<{_O}distinctMembers>"
PROP_DISJOINT = f"<{_O}propertyDisjointWith>"
SOURCE_IND = f"<{_O}sourceIndividual>"
ASSERTION_PROP = f"<{_O}assertionProperty>"
TARGET_IND = f"<{_O}targetIndividual>"
TARGET_VALUE = f"<{_O}targetValue>"
ALL_DISJOINT_CLASSES = f"<{_O}AllDisjointClasses>"
ALL_DISJOINT_PROPS = f"<{_O}AllDisjointProperties>"
ALL_DIFFERENT = f"<{_O}AllDifferent>"
IRREFLEXIVE = f"<{_O}IrreflexiveProperty>"
ASYMMETRIC = f"<{_O}AsymmetricProperty>"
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
    disjoint: dict[str, list[str]] = field(default_factory=dict)       # cax-dw, cax-adc
    complement: dict[str, list[str]] = field(default_factory=dict)     # cls-com, both ways
    # properties whose triples of two different individuals can meet in a rule at a shared node
    # (functional, inverse-functional, key, chain and max-cardinality properties)
    equality: list[str] = field(default_factory=list)
    functional: list[str] = field(default_factory=list)                # prp-fp
    inv_functional: list[str] = field(default_factory=list)            # prp-ifp
    keys: dict[str, list[list[str]]] = field(default_factory=dict)     # C -> its keys (prp-key)
    chains: list[list[object]] = field(default_factory=list)           # [q, [p1..pn]] (prp-spo2)
    max_card: dict[str, list[object]] = field(default_factory=dict)    # R -> [p, 0|1, class or ""] (cls-maxc, cls-maxqc)
    irreflexive: list[str] = field(default_factory=list)               # prp-irp
    asymmetric: list[str] = field(default_factory=list)                # prp-asyp
    prop_disjoint: dict[str, list[str]] = field(default_factory=dict)  # prp-pdw, prp-adp
    negative: list[list[str]] = field(default_factory=list)            # [x, p, y] (prp-npa1/2)
    different: dict[str, list[str]] = field(default_factory=dict)      # eq-diff2/3 (owl:AllDifferent)
    same_nodes: list[str] = field(default_factory=list)                # nodes the ontology states owl:sameAs of
    literal_types: dict[str, list[str]] = field(default_factory=dict)  # datatype -> the datatypes its literals have
    datatype_disjoint: list[list[str]] = field(default_factory=list)   # pairs of disjoint datatypes
    value_range: dict[str, list[str]] = field(default_factory=dict)    # p -> datatypes of its range (dt-not-type)
    one_of: dict[str, list[str]] = field(default_factory=dict)         # C -> its listed members (cls-oo)
    kb_mentioned: list[str] = field(default_factory=list)              # scene-namespace nodes the ontology names
    single_valued: list[str] = field(default_factory=list)
    declared_by: dict[str, list[str]] = field(default_factory=dict)    # hasValue R -> classes with C subClassOf R stated
    classes: list[str] = field(default_factory=list)                   # typed owl:Class
    used_classes: list[str] = field(default_factory=list)              # not typed so, used as classes by class axioms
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
        self.functional_set = set(self.functional)
        self.inv_functional_set = set(self.inv_functional)
        self.irreflexive_set = set(self.irreflexive)
        self.asymmetric_set = set(self.asymmetric)
        self.same_set = set(self.same_nodes)
        self.kb_mentioned_set = set(self.kb_mentioned)
        self.datatype_disjoint_set = {frozenset(pair) for pair in self.datatype_disjoint}
        self.negative_set = {tuple(x) for x in self.negative}
        self.negative_props = {p for _x, p, _y in self.negative}
        self.keys_by_p: dict[str, list[tuple[str, list[str]]]] = defaultdict(list)
        for c, keys in self.keys.items():
            for key in keys:
                for p in set(key):
                    self.keys_by_p[p].append((c, key))
        self.chain_links: dict[str, list[tuple[str, list[str], int]]] = defaultdict(list)
        for q, links in self.chains:  # type: ignore[misc]
            for i, p in enumerate(links):  # type: ignore[arg-type]
                self.chain_links[p].append((q, links, i))  # type: ignore[arg-type]
        self.max_by_p: dict[str, list[str]] = defaultdict(list)
        self.max_by_class: dict[str, list[str]] = defaultdict(list)  # qualifying class -> restrictions
        for r, (p, _n, c) in self.max_card.items():
            self.max_by_p[p].append(r)  # type: ignore[index]
            if c:
                self.max_by_class[c].append(r)  # type: ignore[index]
        # the allValuesFrom restrictions and ranges whose datatype dt-not-type checks a value against
        self.value_every = {r for r, (_p, d) in self.every.items() if d in MAPPED}
        self.value_props = set(self.value_range) | {self.every[r][0] for r in self.value_every}
        # properties some rule reads beyond copying a triple to a super-property or inverse
        self.read_props = (set(self.domain) | set(self.range) | self.transitive_set | self.equality_set
                           | self.hv_props | set(self.some_by_p) | set(self.every_by_p) | self.irreflexive_set
                           | self.asymmetric_set | set(self.prop_disjoint) | self.negative_props | self.value_props)
        self.super_sets = {c: set(s) for c, s in self.supers.items()}
        # the classes (a datatype among them) whose members some rule reads: a literal typed with
        # another one by cls-avf or prp-rng is typed for nothing (generalised RDF, dropped)
        self.read_classes = set(self.some_by_filler) | set(self.inter_by_member) | set(self.disjoint) | \
            set(self.complement) | set(self.max_by_class) | {c for c, s in self.super_sets.items() if s - {c}}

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
    complement: dict[str, set[str]] = defaultdict(set)
    pdw: dict[str, set[str]] = defaultdict(set)
    different: dict[str, set[str]] = defaultdict(set)
    same_nodes: set[str] = set()
    value_range: dict[str, set[str]] = defaultdict(set)
    symmetric = {INVERSE: inverses, DISJOINT: disjoint, COMPLEMENT: complement, PROP_DISJOINT: pdw}  # both ways
    for s, p, o in triples:
        if p in symmetric:
            symmetric[p][s].add(o)
            symmetric[p][o].add(s)
        elif p == SUBCLASS:
            supers[s].add(o)
            supers[s].add(s)
        elif p == SUBPROP and s != o:
            superprops[s].add(o)
        elif p == DOMAIN:
            domain[s].add(o)
        elif p == RANGE and o in MAPPED:  # a datatype: dt-not-type checks the values
            value_range[s].add(o)
        elif p == RANGE and not o.startswith(f"<{t.XSD}"):
            rng[s].add(o)
        elif p == INTERSECTION:
            tb.intersections[s] = rdf_list(o)
        elif p == CHAIN:
            links = rdf_list(o)
            tb.chains.append([s, links])
            equality.update(links)
        elif p == HAS_KEY:
            key = rdf_list(o)
            tb.keys.setdefault(s, []).append(key)
            equality.update(key)
        elif p == SAME_AS and s != o and not t.is_literal(s):
            same_nodes.update((s, o))
        elif p == SINGLE_VALUED and t.value(o) is True:
            tb.single_valued.append(s)
        elif p == ONE_OF:
            tb.one_of[s] = rdf_list(o)
    for r, props in by_sp.items():
        kinds = types.get(r, set())
        listed = props.get(MEMBERS) or props.get(DISTINCT_MEMBERS)
        members = rdf_list(listed[0]) if listed else []
        for a in members:  # cax-adc, prp-adp, eq-diff2/3: every pair of the list
            for b in members:
                if a != b:
                    (disjoint if ALL_DISJOINT_CLASSES in kinds else pdw if ALL_DISJOINT_PROPS in kinds else different)[a].add(b)
        if SOURCE_IND in props and ASSERTION_PROP in props and (TARGET_IND in props or TARGET_VALUE in props):
            target = (props.get(TARGET_IND) or props[TARGET_VALUE])[0]
            tb.negative.append([props[SOURCE_IND][0], props[ASSERTION_PROP][0], target])
        prop = props.get(ON_PROPERTY, [None])[0]
        if prop is None:
            continue
        if HAS_VALUE in props:
            tb.has_value[r] = [prop, props[HAS_VALUE][0]]
        if SOME in props:
            tb.some[r] = [prop, props[SOME][0]]
        if ALL in props:
            tb.every[r] = [prop, props[ALL][0]]
        for card in (MAX_CARD, MAX_QCARD):
            n = t.value(props[card][0]) if card in props else None
            if n in (0, 1):  # OWL 2 RL has rules for these two only
                filler = (props.get(ON_CLASS) or props.get(ON_DATARANGE) or [""])[0] if card == MAX_QCARD else ""
                tb.max_card[r] = [prop, n, "" if filler == t.THING else filler]
                equality.add(prop)
    for s, kinds in types.items():
        if SYMMETRIC in kinds:
            tb.symmetric.append(s)
        if TRANSITIVE in kinds:
            tb.transitive.append(s)
        if IRREFLEXIVE in kinds:
            tb.irreflexive.append(s)
        if ASYMMETRIC in kinds:
            tb.asymmetric.append(s)
        if FUNCTIONAL in kinds:
            tb.functional.append(s)
            equality.add(s)
        if INV_FUNCTIONAL in kinds:
            tb.inv_functional.append(s)
            equality.add(s)
    tb.classes = sorted(s for s, kinds in types.items() if OWL_CLASS in kinds and t.is_iri(s))
    tb.used_classes = sorted(_used_classes(triples, types, rdf_list) - set(tb.classes))
    tb.literal_types, tb.datatype_disjoint = _literal_types()
    scene = f"<{t.KB}"
    tb.kb_mentioned = sorted({n for tr in triples for n in (tr[0], tr[2]) if n.startswith(scene)})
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
    tb.complement = {c: sorted(v) for c, v in complement.items()}
    tb.prop_disjoint = {p: sorted(v) for p, v in pdw.items()}
    tb.different = {x: sorted(v) for x, v in different.items()}
    tb.same_nodes = sorted(same_nodes)
    tb.negative.sort()
    tb.chains.sort()
    for name in ("functional", "inv_functional", "irreflexive", "asymmetric"):
        getattr(tb, name).sort()
    tb.equality = sorted(equality)
    tb.single_valued.sort()
    tb.symmetric.sort()
    tb.transitive.sort()
    tb.value_range = {p: sorted(v) for p, v in value_range.items()}
    tb.index()
    return tb


# Where a term is a class by what the vocabulary says of the statement it is in (RDFS: the domain
# and range of rdfs:subClassOf are rdfs:Class; OWL 2's RDF mapping: those of owl:equivalentClass,
# owl:disjointWith, owl:complementOf and the subject of owl:unionOf, owl:intersectionOf,
# owl:oneOf, owl:hasKey), as Turtle users write a class: ``ex:Tumbler rdfs:subClassOf ioc:Cup .``
_CLASS_SUBJECT = {SUBCLASS, EQUIVALENT, DISJOINT, COMPLEMENT, INTERSECTION, UNION, ONE_OF, HAS_KEY}
_CLASS_OBJECT = {SUBCLASS, EQUIVALENT, DISJOINT, COMPLEMENT}
_VOCABULARY = tuple(f"<{ns}" for ns in (t.RDF, t.RDFS, t.OWL, t.XSD))


def _used_classes(triples: list[tuple[str, str, str]], types: dict[str, set[str]], rdf_list: Callable[[str], list[str]]) -> set[str]:
    """The named classes a class axiom uses as classes (not datatypes, nor the RDF, RDFS, OWL and
    XSD vocabulary). owlrl's closure does not type them owl:Class (OWL 2 RL has no rule for
    it): they are named here, in the TBox, for scene files to use, and the closure stays owlrl's."""
    used: set[str] = set()
    for s, p, o in triples:
        if p in _CLASS_SUBJECT:
            used.add(s)
        if p in _CLASS_OBJECT:
            used.add(o)
        elif p in (INTERSECTION, UNION):
            used.update(rdf_list(o))
    return {c for c in used if t.is_iri(c) and not c.startswith(_VOCABULARY) and DATATYPE not in types.get(c, ())}


def _literal_types() -> tuple[dict[str, list[str]], list[list[str]]]:
    """The datatypes a literal of each datatype belongs to (rules dt-type2 and owlrl's datatype
    subsumptions: an xsd:int is also an xsd:long, xsd:integer, xsd:decimal), and the disjoint
    datatypes (two literals entailed the same across them are an inconsistency), read from
    owlrl so that pmk gives its answers. Plain literals have no datatype, as in owlrl, and
    nothing is an rdfs:Literal."""
    from owlrl.AxiomaticTriples import OWLRL_Datatypes_Disjointness
    from owlrl.XsdDatatypes import OWL_Datatype_Subsumptions, OWL_RL_Datatypes

    types = {f"<{dt}>": sorted({f"<{dt}>"} | {f"<{d}>" for d in OWL_Datatype_Subsumptions.get(dt, ())}) for dt in OWL_RL_Datatypes}
    return types, sorted([f"<{a}>", f"<{b}>"] for a, _p, b in OWLRL_Datatypes_Disjointness)


def load_tbox(store: Backend) -> TBox:
    """The TBox compiled when the knowledge base's ontologies were last loaded."""
    return TBox.from_json(store.meta("tbox"))  # type: ignore[arg-type]


# ---- the OWL 2 datatype map (W3C OWL 2 Structural Specification, section 4) ---------------
# For rule dt-not-type: whether a literal's value is in a datatype's value space. The spaces fall
# into pairwise disjoint families: the reals (owl:real, owl:rational, xsd:decimal, xsd:integer and
# its subtypes, each an interval), xsd:double, xsd:float (OWL 2 makes these two and the reals three
# disjoint spaces, though the numbers look alike), the strings (xsd:string and its subtypes, each a
# lexical pattern; rdf:PlainLiteral also holds the language-tagged ones), xsd:boolean,
# xsd:hexBinary, xsd:base64Binary, xsd:anyURI, the time instants (xsd:dateTimeStamp: those with a
# time zone) and rdf:XMLLiteral; rdfs:Literal holds every value. owlrl checks less: only its
# disjointness table's top datatypes, and only between datatypes its input's literals use.
_X, _F = t.XSD, t.RDF
LITERAL = f"<{_R}Literal>"
PLAIN = f"<{_F}PlainLiteral>"

# the integer datatypes, as intervals (None: unbounded)
_INTERVALS: dict[str, tuple[int | None, int | None]] = {
    "integer": (None, None), "nonNegativeInteger": (0, None), "positiveInteger": (1, None),
    "nonPositiveInteger": (None, 0), "negativeInteger": (None, -1),
    "long": (-2**63, 2**63 - 1), "int": (-2**31, 2**31 - 1), "short": (-2**15, 2**15 - 1), "byte": (-128, 127),
    "unsignedLong": (0, 2**64 - 1), "unsignedInt": (0, 2**32 - 1), "unsignedShort": (0, 2**16 - 1), "unsignedByte": (0, 255),
}
INTEGERS = {f"<{_X}{n}>": bounds for n, bounds in _INTERVALS.items()}
REALS = {f"<{_X}decimal>", f"<{_O}real>", f"<{_O}rational>"}
# the string datatypes, as the patterns of their lexical forms (XML's names approximated by \w)
_NAME = r"[^\W\d][\w.:-]*"
STRINGS: dict[str, re.Pattern[str] | None] = {
    f"<{_X}string>": None,
    f"<{_X}normalizedString>": re.compile(r"[^\r\n\t]*"),
    f"<{_X}token>": re.compile(r"(?:[^\s]+(?: [^\s]+)*)?"),
    f"<{_X}language>": re.compile(r"[a-zA-Z]{1,8}(?:-[a-zA-Z0-9]{1,8})*"),
    f"<{_X}Name>": re.compile(_NAME),
    f"<{_X}NCName>": re.compile(_NAME.replace(":", "")),
    f"<{_X}NMTOKEN>": re.compile(r"[\w.:-]+"),
}
_OTHERS = ("double", "float", "boolean", "hexBinary", "base64Binary", "anyURI", "dateTime")
STAMP = f"<{_X}dateTimeStamp>"
XML = f"<{_F}XMLLiteral>"
_ZONE = re.compile(r"(?:Z|[+-]\d\d:\d\d)$")


def datatype_family(datatype: str) -> str | None:
    """The family of disjoint value spaces a datatype of the map belongs to, or None."""
    if datatype in REALS or datatype in INTEGERS:
        return "real"
    if datatype in STRINGS or datatype == PLAIN:
        return "string"
    if datatype == STAMP:
        return f"<{_X}dateTime>"
    if datatype == XML or datatype in {f"<{_X}{n}>" for n in _OTHERS}:
        return datatype
    return None


MAPPED = {*REALS, *INTEGERS, *STRINGS, PLAIN, STAMP, XML, LITERAL, *(f"<{_X}{n}>" for n in _OTHERS)}


def value_in(datatype: str, literal: str) -> bool | None:
    """Whether ``literal``'s value is in ``datatype``'s value space, its value being what its
    datatype says (``"2.0"^^xsd:decimal`` is an xsd:integer, ``"300"^^xsd:int`` no xsd:byte; a
    plain literal is a string, as RDF 1.1 reads it). None: the map does not say, of a datatype
    outside it (a user's own, xsd:date) or of a literal its datatype does not accept
    (``"abc"^^xsd:integer``: pmk does not report ill-typed literals; owlrl's check of them
    rejects valid doubles, "0.0")."""
    if datatype == LITERAL:
        return True
    target = datatype_family(datatype)
    lexical, own, lang = t.literal_parts(literal)
    if lang is not None:  # a language-tagged string: in rdf:PlainLiteral only
        return None if target is None else datatype == PLAIN
    own = own or f"<{_X}string>"
    mine = datatype_family(own)
    if target is None or mine is None:
        return None
    if mine != target:
        return False
    if target == "real":
        return _in_reals(datatype, own, lexical)
    if target == "string":
        pattern = STRINGS.get(datatype)
        return True if pattern is None else bool(pattern.fullmatch(lexical))
    if datatype == STAMP and own != STAMP:
        return bool(_ZONE.search(lexical.strip()))
    return True


def _in_reals(datatype: str, own: str, lexical: str) -> bool | None:
    if datatype not in INTEGERS:
        return True  # every value of a real datatype is a decimal's, a rational's, a real's
    if own in INTEGERS and INTEGERS[datatype] == (None, None):
        return True  # an integer datatype's literal is an integer
    try:
        number = Decimal(lexical.strip())
    except InvalidOperation:
        return None
    if not number.is_finite() or number != number.to_integral_value():
        return False if number.is_finite() else None
    low, high = INTEGERS[datatype]
    return (low is None or number >= low) and (high is None or number <= high)
