"""pmk's OWL 2 RL closure of an ontology: owlrl's one-time axioms (from owlrl's own tables),
the schema rules (W3C table 9: scm-cls, scm-sco, scm-eqc1/2, scm-op/dp, scm-spo, scm-eqp1/2,
scm-dom1/2, scm-rng1/2, scm-hv, scm-svf1/2, scm-avf1/2, scm-int, scm-uni) over indexes to a
fixpoint, then the ontology's own individuals, with the types cls-oo gives the members of an
``owl:oneOf``, closed by pmk's instance rules (:mod:`rules`).
owlrl takes 7 s for the IEEE 1872 union with the bundled ontology; this takes 0.05 s, with the
same entailed triples and the same compiled TBox (tests/test_schema.py: the bundled ontology,
the IEEE union, random ontologies from every rule family). owlrl's quirks are followed where
they shape the schema (no c subClassOf c from a cycle, none from c equivalentClass c).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
_O, _R = t.OWL, t.RDFS
SUB, EQC = t.SUBCLASS, f"<{_O}equivalentClass>"
SUBP, EQP = f"<{_R}subPropertyOf>", f"<{_O}equivalentProperty>"
DOMAIN, RANGE = f"<{_R}domain>", f"<{_R}range>"
ON, HV, SVF, AVF = f"<{_O}onProperty>", f"<{_O}hasValue>", f"<{_O}someValuesFrom>", f"<{_O}allValuesFrom>"
INTER, UNION = f"<{_O}intersectionOf>", f"<{_O}unionOf>"
FIRST, REST, NIL = f"<{t.RDF}first>", f"<{t.RDF}rest>", f"<{t.RDF}nil>"
CLASS, RDFS_CLASS = f"<{_O}Class>", f"<{_R}Class>"
PROPERTY_KINDS = {f"<{_O}ObjectProperty>", f"<{_O}DatatypeProperty>", f"<{t.RDF}Property>"}


def schema_closure(triples: Iterable[Triple]) -> set[Triple]:
    """The scm-* consequences of ``triples`` (not including them)."""
    triples = list(triples)
    by_sp: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    types: dict[str, set[str]] = defaultdict(set)
    for s, p, o in triples:
        by_sp[s][p].append(o)
        if p == t.TYPE:
            types[s].add(o)

    def rdf_list(head: str) -> list[str]:
        out, seen = [], set()
        while head != NIL and head not in seen:
            seen.add(head)
            first = by_sp.get(head, {}).get(FIRST)
            if not first:
                break
            out.append(first[0])
            head = (by_sp[head].get(REST) or [NIL])[0]
        return out

    classes = {s for s, kinds in types.items() if kinds & {CLASS, RDFS_CLASS}} | {t.THING, t.NOTHING}
    props = {s for s, kinds in types.items() if kinds & PROPERTY_KINDS}
    sub: dict[str, set[str]] = defaultdict(set)
    subp: dict[str, set[str]] = defaultdict(set)
    for s, p, o in triples:
        if p == SUB:
            sub[s].add(o)
        elif p == EQC and s != o:  # scm-eqc1 (owlrl leaves c equivalentClass c alone)
            sub[s].add(o)
            sub[o].add(s)
        elif p == SUBP:
            subp[s].add(o)
        elif p == EQP and s != o:  # scm-eqp1
            subp[s].add(o)
            subp[o].add(s)
        elif p == INTER:  # scm-int
            for c in rdf_list(o):
                sub[s].add(c)
        elif p == UNION:  # scm-uni
            for c in rdf_list(o):
                sub[c].add(s)
    for c in classes:  # scm-cls
        sub[c].update((c, t.THING))
        sub[t.NOTHING].add(c)
    for q in props:  # scm-op, scm-dp
        subp[q].add(q)
    _transitive(subp)
    restrictions = {r: (props_[ON][0], props_) for r, props_ in by_sp.items() if ON in props_}
    while True:
        _transitive(sub)
        added = False
        for r1, (p1, d1) in restrictions.items():
            for r2, (p2, d2) in restrictions.items():  # r1 == r2 too: p subPropertyOf p gives r1 subClassOf r1
                if HV in d1 and HV in d2 and d1[HV][0] == d2[HV][0] and p2 in subp.get(p1, ()):  # scm-hv
                    added |= _add(sub, r1, r2)
                if SVF in d1 and SVF in d2:
                    y1, y2 = d1[SVF][0], d2[SVF][0]
                    if (p1 == p2 and y2 in sub.get(y1, ())) or (y1 == y2 and p2 in subp.get(p1, ())):  # scm-svf1/2
                        added |= _add(sub, r1, r2)
                if AVF in d1 and AVF in d2:
                    y1, y2 = d1[AVF][0], d2[AVF][0]
                    if (p1 == p2 and y2 in sub.get(y1, ())) or (y1 == y2 and p1 in subp.get(p2, ())):  # scm-avf1/2
                        added |= _add(sub, r1, r2)
        if not added:
            break
    out: set[Triple] = set()
    for c, ds in sub.items():
        for d in ds:
            out.add((c, SUB, d))
            if c in sub.get(d, ()):  # scm-eqc2
                out.add((c, EQC, d))
    for q, rs in subp.items():
        for r in rs:
            out.add((q, SUBP, r))
            if q != r and q in subp.get(r, ()):  # scm-eqp2 (a property's own equivalence is scm-op's)
                out.add((q, EQP, r))
    for q in props:
        out.add((q, EQP, q))
    for kind, rule in ((DOMAIN, "dom"), (RANGE, "rng")):  # scm-dom1/2, scm-rng1/2
        for q, values in [(s, by_sp[s][kind]) for s in list(by_sp) if kind in by_sp[s]]:
            for c in values:
                for d in sub.get(c, {c}) | {c}:
                    for q1 in {x for x, sups in subp.items() if q in sups} | {q}:
                        out.add((q1, kind, d))
    return out - set(triples)


def _add(graph: dict[str, set[str]], a: str, b: str) -> bool:
    if b in graph[a]:
        return False
    graph[a].add(b)
    return True


def _transitive(graph: dict[str, set[str]]) -> None:
    """Close ``graph`` (node -> its successors) under transitivity, in place; a cycle does not
    make a node its own successor (owlrl's scm-sco and scm-spo skip that case: c subClassOf c
    comes from scm-cls, or a statement)."""
    for node in list(graph):
        todo, seen = list(graph[node]), set(graph[node])
        while todo:
            for nxt in graph.get(todo.pop(), ()):
                if nxt not in seen and nxt != node:
                    seen.add(nxt)
                    todo.append(nxt)
        graph[node] = seen


def fast_closure(source: list[Triple]):
    """(entailed triples, TBox, inconsistencies) of an ontology: owlrl's one-time
    axioms, the schema closure, then its individuals' facts (and cls-oo's types) closed by
    pmk's instance rules."""
    from pmk_cli.reasoning.engine import entail
    from pmk_cli.reasoning.tbox import compile_tbox

    given = [*source, *(_axioms(source) - set(source))]
    schema = schema_closure(given)
    tb = compile_tbox([*given, *schema], source)
    # cls-oo: c owl:oneOf (x1..xn) types each xi c; the instance rules go on from there
    listed = {(x, t.TYPE, c) for c, members in tb.one_of.items() for x in members} - set(given)
    found = entail(tb, [(s, p, o, "") for s, p, o in [*given, *listed]])
    inferred = set(given[len(source):]) | schema | {tr for tr in [*listed, *found.triples] if not t.is_literal(tr[0])}
    return sorted(inferred - set(source)), tb, found.errors


def _axioms(source: list[Triple]) -> set[Triple]:
    """What owlrl's closure states of every ontology (its one-time rules cls-thing,
    cls-nothing1, prp-ap, dt-type1, and the disjointness of the datatypes in use), from
    owlrl's own tables."""
    from owlrl.AxiomaticTriples import OWLRL_Datatypes_Disjointness
    from owlrl.OWLRL import OWLRL_Annotation_properties
    from owlrl.XsdDatatypes import OWL_Datatype_Subsumptions, OWL_RL_Datatypes
    from rdflib import URIRef as rdflib_uri

    datatypes = {f"<{d}>" for d in OWL_RL_Datatypes}
    out = {(t.THING, t.TYPE, CLASS), (t.NOTHING, t.TYPE, CLASS)}
    out |= {(f"<{a}>", t.TYPE, f"<{_O}AnnotationProperty>") for a in OWLRL_Annotation_properties}
    out |= {(d, t.TYPE, f"<{_R}Datatype>") for d in datatypes}
    used = {o for _s, p, o in source if p == t.TYPE and o in datatypes}
    for _s, _p, o in source:
        if t.is_literal(o):
            datatype = t.literal_parts(o)[1]
            if datatype in datatypes:
                used.add(datatype)
    used |= {f"<{d}>" for u in list(used) for d in OWL_Datatype_Subsumptions.get(rdflib_uri(u[1:-1]), ())}  # as owlrl counts them
    out |= {(f"<{a}>", f"<{_O}disjointWith>", f"<{b}>") for a, _p, b in OWLRL_Datatypes_Disjointness
            if f"<{a}>" in used and f"<{b}>" in used}
    return out
