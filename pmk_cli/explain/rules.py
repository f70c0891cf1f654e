"""The OWL 2 RL rules read backwards: for a fact, every instance of a rule that concludes it
and whose premises the knowledge base holds (W3C, OWL 2 Profiles, section 4.3, tables 4-9, by
their names). The schema rules (scm-*) explain the closure's subsumptions the instance rules
read; pmk's own rules (the spatial relations, a filled object's mass) are in :mod:`spatial`.

Premises are facts that hold (each explained in turn); ``axiom`` is what a rule reads of a class
expression or a property chain (a restriction's onProperty and hasValue, a list's members): the
ontology's triples, written with the axiom that names the expression.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from pmk_cli.explain.view import View
from pmk_cli.reasoning.tbox import value_in
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
_O, _R = t.OWL, t.RDFS
TYPE, SUB = t.TYPE, t.SUBCLASS
EQC, SUBP, EQP = f"<{_O}equivalentClass>", f"<{_R}subPropertyOf>", f"<{_O}equivalentProperty>"
DOMAIN, RANGE, INV = f"<{_R}domain>", f"<{_R}range>", f"<{_O}inverseOf>"
ON, HV, SVF, AVF = f"<{_O}onProperty>", f"<{_O}hasValue>", f"<{_O}someValuesFrom>", f"<{_O}allValuesFrom>"
INTER, UNION, ONE_OF = f"<{_O}intersectionOf>", f"<{_O}unionOf>", f"<{_O}oneOf>"
CHAIN, KEY, SAME = f"<{_O}propertyChainAxiom>", f"<{_O}hasKey>", f"<{_O}sameAs>"
MAXC, MAXQC, ON_CLASS = f"<{_O}maxCardinality>", f"<{_O}maxQualifiedCardinality>", f"<{_O}onClass>"
SYMMETRIC, TRANSITIVE = f"<{_O}SymmetricProperty>", f"<{_O}TransitiveProperty>"
FUNCTIONAL, INV_FUNCTIONAL = f"<{_O}FunctionalProperty>", f"<{_O}InverseFunctionalProperty>"
CLASS_KINDS = (f"<{_O}Class>", f"<{_R}Class>")
PROPERTY_KINDS = (f"<{_O}ObjectProperty>", f"<{_O}DatatypeProperty>", f"<{t.RDF}Property>")
SCHEMA = {SUB, EQC, SUBP, EQP, DOMAIN, RANGE}
EQUIVALENCES = {EQC: (SUB, "scm-eqc2", CLASS_KINDS, "scm-cls"), EQP: (SUBP, "scm-eqp2", PROPERTY_KINDS, "scm-op")}


@dataclass(frozen=True)
class Instance:
    rule: str
    premises: tuple[Triple, ...]
    axiom: tuple[Triple, ...] = ()
    figures: tuple[tuple[str, object], ...] = field(default=(), compare=False)  # a pmk rule's numbers


def instances(v: View, fact: Triple) -> Iterator[Instance]:
    s, p, o = fact
    if p == TYPE:
        yield from _type(v, s, o)
    elif p == SUB:
        yield from _subclass(v, s, o)
    elif p in EQUIVALENCES:  # scm-eqc2 / scm-eqp2: both subsumptions; c equivalentClass c: its declaration
        sub, rule, kinds, declared = EQUIVALENCES[p]
        if s != o and v.holds((s, sub, o)) and v.holds((o, sub, s)):
            yield Instance(rule, ((s, sub, o), (o, sub, s)))
        if s == o:
            yield from _declared(v, s, kinds, declared)
    elif p == SUBP:
        yield from _subproperty(v, s, o)
    elif p in (DOMAIN, RANGE):
        kind = "dom" if p == DOMAIN else "rng"
        for c in v.subjects(SUB, o):  # scm-dom1 / scm-rng1: a narrower class, widened
            if c != o and v.holds((s, p, c)):
                yield Instance(f"scm-{kind}1", ((s, p, c), (c, SUB, o)))
        for q in v.objects(s, SUBP):  # scm-dom2 / scm-rng2: a super-property's
            if q != s and v.holds((q, p, o)):
                yield Instance(f"scm-{kind}2", ((q, p, o), (s, SUBP, q)))
    elif p == SAME:
        yield from _same(v, s, o)
    else:
        yield from _property(v, s, p, o)
    if p not in SCHEMA and p != SAME:
        for s2 in v.objects(s, SAME) - {s}:  # eq-rep-s
            if v.holds((s2, p, o)):
                yield Instance("eq-rep-s", ((s2, SAME, s), (s2, p, o)))
        for o2 in v.objects(o, SAME) - {o}:  # eq-rep-o (of a literal too: View.literal_same)
            if v.holds((s, p, o2)):
                yield Instance("eq-rep-o", ((o2, SAME, o), (s, p, o2)))


def _declared(v: View, x: str, kinds: tuple[str, ...], rule: str) -> Iterator[Instance]:
    for kind in kinds:
        if v.holds((x, TYPE, kind)):
            yield Instance(rule, ((x, TYPE, kind),))


def _type(v: View, x: str, c: str) -> Iterator[Instance]:
    types = v.types(x)
    for b in types:
        if b == c:
            continue
        if v.holds((b, SUB, c)):
            yield Instance("cax-sco", ((x, TYPE, b), (b, SUB, c)))
        if (b, EQC, c) in v.ontology:
            yield Instance("cax-eqc1", ((x, TYPE, b), (b, EQC, c)))
        if (c, EQC, b) in v.ontology:
            yield Instance("cax-eqc2", ((x, TYPE, b), (c, EQC, b)))
    prop = v.one(c, ON)
    if prop is not None:
        value, some = v.one(c, HV), v.one(c, SVF)
        if value is not None and value in v.objects(x, prop):  # cls-hv2
            yield Instance("cls-hv2", ((x, prop, value),), tuple(v.structure(c)))
        if some is not None:
            for y in v.objects(x, prop):
                if some == t.THING:
                    yield Instance("cls-svf2", ((x, prop, y),), tuple(v.structure(c)))
                elif t.is_literal(y):
                    if t.literal_parts(y)[1] == some or value_in(some, y):  # a datatype filler: the literal's type (dt-type2)
                        yield Instance("cls-svf1", ((x, prop, y),), tuple(v.structure(c)))
                elif some in v.types(y):
                    yield Instance("cls-svf1", ((x, prop, y), (y, TYPE, some)), tuple(v.structure(c)))
    for r in v.told(AVF, c):  # cls-avf: x is a value of a member of (p only c)
        q = v.one(r, ON)
        if q is None:
            continue
        for u in v.subjects(q, x):
            if r in v.types(u):
                yield Instance("cls-avf", ((u, TYPE, r), (u, q, x)), tuple(v.structure(r)))
    members = v.rdf_list(v.one(c, INTER)) if v.one(c, INTER) else []
    if members and all(m in types for m in members):  # cls-int1
        premises, axiom = _defined(v, c, INTER)
        yield Instance("cls-int1", tuple(dict.fromkeys((x, TYPE, m) for m in members)) + premises, axiom)
    for head in v.told(t.iri(f"{t.RDF}first"), c):  # c is a member of a list: an intersection's (cls-int2) or a union's (cls-uni)
        for owner, kind in _list_owners(v, head):
            if kind == INTER and owner in types:
                premises, axiom = _defined(v, owner, INTER)
                yield Instance("cls-int2", ((x, TYPE, owner), *premises), axiom)
    union = v.rdf_list(v.one(c, UNION)) if v.one(c, UNION) else []
    for m in union:
        if m in types:
            premises, axiom = _defined(v, c, UNION)
            yield Instance("cls-uni", ((x, TYPE, m), *premises), axiom)
    listed = v.rdf_list(v.one(c, ONE_OF)) if v.one(c, ONE_OF) else []
    if x in listed:
        premises, axiom = _defined(v, c, ONE_OF)
        yield Instance("cls-oo", premises, axiom)
    for q in v.pos[DOMAIN].get(c, ()):  # prp-dom
        for y in v.objects(x, q):
            yield Instance("prp-dom", ((x, q, y), (q, DOMAIN, c)))
    if not t.is_literal(x):
        for q in v.pos[RANGE].get(c, ()):  # prp-rng
            for u in v.subjects(q, x):
                yield Instance("prp-rng", ((u, q, x), (q, RANGE, c)))


def _defined(v: View, c: str, key: str) -> tuple[tuple[Triple, ...], tuple[Triple, ...]]:
    """What a rule reads of class ``c``'s definition by ``key`` (its intersectionOf list, say):
    for a named class, the defining triple as a premise (an axiom of the ontology, with its
    list); for a class expression, its triples (the axiom that names it carries them)."""
    if t.is_bnode(c):
        return (), tuple(v.structure(c))
    head = v.one(c, key)
    return ((c, key, head),), ()


def _list_owners(v: View, cell: str) -> Iterator[tuple[str, str]]:
    """The class expressions whose intersectionOf or unionOf list holds ``cell``."""
    todo, seen = [cell], set()
    while todo:
        node = todo.pop()
        if node in seen:
            continue
        seen.add(node)
        for kind in (INTER, UNION):
            for owner in v.told(kind, node):
                yield owner, kind
        todo.extend(v.told(t.iri(f"{t.RDF}rest"), node))


def _subclass(v: View, c: str, d: str) -> Iterator[Instance]:
    if c == d or d == t.THING or c == t.NOTHING:
        yield from _declared(v, d if c == t.NOTHING else c, CLASS_KINDS, "scm-cls")
    for rule, (a, b) in (("scm-eqc1", (c, d)), ("scm-eqc1", (d, c))):
        if a != b and v.holds((a, EQC, b)):
            yield Instance(rule, ((a, EQC, b),))
    for e in v.objects(c, SUB):  # scm-sco
        if e not in (c, d) and v.holds((e, SUB, d)):
            yield Instance("scm-sco", ((c, SUB, e), (e, SUB, d)))
    inter = v.one(c, INTER)
    if inter and d in v.rdf_list(inter):
        yield Instance("scm-int", *_defined(v, c, INTER))
    union = v.one(d, UNION)
    if union and c in v.rdf_list(union):
        yield Instance("scm-uni", *_defined(v, d, UNION))
    p1, p2 = v.one(c, ON), v.one(d, ON)
    if p1 is None or p2 is None:
        return
    shape = tuple(v.structure(c)) + tuple(v.structure(d))
    for key, rule in ((HV, "scm-hv"), (SVF, "scm-svf"), (AVF, "scm-avf")):
        y1, y2 = v.one(c, key), v.one(d, key)
        if y1 is None or y2 is None:
            continue
        if key == HV:
            if y1 == y2 and v.holds((p1, SUBP, p2)):
                yield Instance(rule, ((p1, SUBP, p2),), shape)
            continue
        if p1 == p2 and y1 != y2 and v.holds((y1, SUB, y2)):
            yield Instance(f"{rule}1", ((y1, SUB, y2),), shape)
        narrower, wider = (p1, p2) if key == SVF else (p2, p1)  # scm-avf2 turns the subsumption round
        if y1 == y2 and v.holds((narrower, SUBP, wider)):
            yield Instance(f"{rule}2", ((narrower, SUBP, wider),), shape)


def _subproperty(v: View, p: str, q: str) -> Iterator[Instance]:
    if p == q:
        yield from _declared(v, p, PROPERTY_KINDS, "scm-op")
    for a, b in ((p, q), (q, p)):
        if (a, EQP, b) in v.ontology:
            yield Instance("scm-eqp1", ((a, EQP, b),))
    for r in v.objects(p, SUBP):  # scm-spo
        if r not in (p, q) and v.holds((r, SUBP, q)):
            yield Instance("scm-spo", ((p, SUBP, r), (r, SUBP, q)))


def _property(v: View, s: str, p: str, o: str) -> Iterator[Instance]:
    for q in v.pos[SUBP].get(p, ()):  # prp-spo1 (through a default pmk did not keep, too: View.replaced)
        if q != p and (v.holds((s, q, o)) or v.replaced((s, q, o))):
            yield Instance("prp-spo1", ((s, q, o), (q, SUBP, p)))
    for q in v.objects(p, EQP) | v.pos[EQP].get(p, set()):  # prp-eqp1/2
        if q != p and v.holds((s, q, o)):
            axiom = (p, EQP, q) if (p, EQP, q) in v.ontology else (q, EQP, p)
            yield Instance("prp-eqp1" if axiom[0] == q else "prp-eqp2", ((s, q, o), axiom))
    if not t.is_literal(o):
        for q in v.objects(p, INV):  # prp-inv1
            if v.holds((o, q, s)):
                yield Instance("prp-inv1", ((o, q, s), (p, INV, q)))
        for q in v.pos[INV].get(p, ()):  # prp-inv2
            if v.holds((o, q, s)):
                yield Instance("prp-inv2", ((o, q, s), (q, INV, p)))
        if v.holds((p, TYPE, SYMMETRIC)) and v.holds((o, p, s)):
            yield Instance("prp-symp", ((o, p, s), (p, TYPE, SYMMETRIC)))
        if v.holds((p, TYPE, TRANSITIVE)):
            for z in v.objects(s, p):
                if z not in (s, o) and v.holds((z, p, o)):
                    yield Instance("prp-trp", ((s, p, z), (z, p, o), (p, TYPE, TRANSITIVE)))
    for r in v.told(HV, o):  # cls-hv1
        if v.one(r, ON) == p and r in v.types(s):
            yield Instance("cls-hv1", ((s, TYPE, r),), tuple(v.structure(r)))
    for head in v.told_spo[p].get(CHAIN, ()):  # prp-spo2
        chain = v.rdf_list(head)
        for path in _paths(v, s, chain, o):
            yield Instance("prp-spo2", (*path, (p, CHAIN, head)))


def _paths(v: View, s: str, chain: list[str], end: str, limit: int = 4) -> Iterator[list[Triple]]:
    """Paths s p1 z1 p2 ... pn end (a few: each is a derivation)."""
    found = 0

    def walk(node: str, k: int, path: list[Triple]) -> Iterator[list[Triple]]:
        if k == len(chain) - 1:
            if v.holds((node, chain[k], end)):
                yield [*path, (node, chain[k], end)]
            return
        for z in sorted(v.objects(node, chain[k])):
            if not t.is_literal(z):
                yield from walk(z, k + 1, [*path, (node, chain[k], z)])

    if chain:
        for path in walk(s, 0, []):
            yield path
            found += 1
            if found >= limit:
                return


def _same(v: View, x: str, y: str) -> Iterator[Instance]:
    if v.holds((y, SAME, x)) and x != y:
        yield Instance("eq-sym", ((y, SAME, x),))
    for z in v.objects(x, SAME):
        if z not in (x, y) and v.holds((z, SAME, y)):
            yield Instance("eq-trans", ((x, SAME, z), (z, SAME, y)))
    for p in v.pos[TYPE].get(FUNCTIONAL, ()):  # prp-fp: one subject, two values
        for u in v.subjects(p, x):
            if v.holds((u, p, y)):
                yield Instance("prp-fp", ((p, TYPE, FUNCTIONAL), (u, p, x), (u, p, y)))
    for p in v.pos[TYPE].get(INV_FUNCTIONAL, ()):  # prp-ifp: two subjects, one value
        for z in v.objects(x, p):
            if v.holds((y, p, z)):
                yield Instance("prp-ifp", ((p, TYPE, INV_FUNCTIONAL), (x, p, z), (y, p, z)))
    for card, rule in ((MAXC, "cls-maxc2"), (MAXQC, "cls-maxqc")):
        for r in v.told(card, t.integer(1)) | v.told(card, f'"1"^^<{t.XSD}nonNegativeInteger>'):
            p, kind = v.one(r, ON), v.one(r, ON_CLASS)
            if p is None:
                continue
            for u in v.subjects(p, x):
                if r in v.types(u) and v.holds((u, p, y)):
                    extra: tuple[Triple, ...] = ()
                    name = rule
                    if card == MAXQC:
                        name = "cls-maxqc4" if kind in (None, t.THING) else "cls-maxqc3"
                        if name == "cls-maxqc3":
                            if kind not in v.types(x) or kind not in v.types(y):
                                continue
                            extra = ((x, TYPE, kind), (y, TYPE, kind))
                    yield Instance(name, ((u, TYPE, r), (u, p, x), (u, p, y), *extra), tuple(v.structure(r)))
    for c in sorted({c for c, p, _o in v.ontology if p == KEY}):  # prp-key
        for head in v.told_spo[c][KEY]:
            keys = v.rdf_list(head)
            if not keys or c not in v.types(x) or c not in v.types(y):
                continue
            shared = []
            for p in keys:
                common = sorted(v.objects(x, p) & v.objects(y, p))
                if not common:
                    break
                shared += [(x, p, common[0]), (y, p, common[0])]
            else:
                yield Instance("prp-key", ((x, TYPE, c), (y, TYPE, c), *shared, (c, KEY, head)))
