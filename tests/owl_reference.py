"""The reference the differential tests compare pmk with: rdflib + owlrl over the same input.

Nothing here uses pmk's reasoner. A knowledge base's input is read back from its graphs (the
ontology files as parsed, what was asserted, the spatial facts computed from the boxes) and
closed by owlrl; the ontology's stored closure (owlrl's, made when it was loaded) is added to
the input, which changes nothing in the result (a closure is idempotent) and saves owlrl's
first passes. The comparison projects both sides onto the ABox: facts about individuals,
without ``x rdf:type owl:Thing`` and ``x owl:sameAs x`` (true of everything).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

from pmk_cli.reasoning import ontology as onto
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.dataset import _union, _with_implied_types
from pmk_cli.storage.protocol import G

Triple = tuple[str, str, str]
SAME = f"<{t.OWL}sameAs>"
LEXICAL_BUG = "does not match its datatype"  # owlrl rejects "0.0"^^xsd:double: not an inconsistency


def owlrl_closure(triples: Iterable[Triple]) -> tuple[set[Triple], list[str]]:
    """owlrl's OWL 2 RL closure of ``triples`` (N-Triples terms), and its error reports."""
    import owlrl
    import rdflib

    graph = onto.graph_of(triples)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    errors = [str(m) for node in graph.subjects(rdflib.RDF.type, rdflib.URIRef(t.ERRNS + "ErrorMessage"))
              for m in graph.objects(node, rdflib.URIRef(t.ERRNS + "error")) if LEXICAL_BUG not in str(m)]
    out = set()
    for s, p, o in graph:
        if isinstance(s, (rdflib.Literal, rdflib.BNode)) or isinstance(p, rdflib.BNode):
            continue
        out.add((onto.to_nt(s), onto.to_nt(p), onto.to_nt(o)))
    return out, errors


def project(triples: Iterable[Triple], subjects: set[str] | None = None, prefix: str = f"<{t.KB}") -> set[Triple]:
    """The ABox facts: subjects in the scene namespace or in ``subjects``."""
    keep = subjects or set()
    return {(s, p, o) for s, p, o in triples
            if (s.startswith(prefix) or s in keep) and not (p == t.TYPE and o == t.THING) and not (p == SAME and s == o)}


def kb_input(kb) -> list[Triple]:
    store = backends.open_read(kb)
    try:
        rows = [(s, p, o) for _g, s, p, o, _src in store.quads((G.ONTOLOGY, G.CLOSURE, G.ASSERTED))]
        return rows + store.situation_triples(G.SITUATION)
    finally:
        store.close()


def kb_view(kb) -> tuple[set[Triple], set[str], list[str]]:
    """What the knowledge base says (SPARQL's union, the episodes left out), its single-valued
    properties, and the inconsistencies its last write found."""
    store = backends.open_read(kb)
    try:
        rows = [r for r in store.all_rows() if r[0] != G.TEMPORAL]
        union = set(_union(store, _with_implied_types(rows)))
        single = set(store.meta("single_valued", []))
        errors = list((store.meta("reasoning", {}) or {}).get("inconsistencies", []))
        return union, single, errors
    finally:
        store.close()


def scene_subjects(kb) -> set[str]:
    """The asserted individuals and their nodes, and the boxes of the situation."""
    store = backends.open_read(kb)
    try:
        return {s for _g, s, _p, _o, _src in store.quads((G.ASSERTED,))} | {s for s, _p, _o in store.situation_triples(G.SITUATION)}
    finally:
        store.close()


def differences(kb, subjects: set[str] | None = None) -> dict[str, object]:
    """What pmk's KB and owlrl's closure of its input disagree on (empty when they agree), about
    the scene namespace, the asserted individuals and ``subjects``.
    Single-valued properties: pmk keeps one of owlrl's values, the one of the most specific
    class (documented); any of owlrl's values passes, and none may be missing or extra."""
    ours, single, our_errors = kb_view(kb)
    theirs, their_errors = owlrl_closure(kb_input(kb))
    # a value dropped for a single-valued property is dropped from its super-properties too
    supers = {o for s, p, o in ours if p == f"<{t.RDFS}subPropertyOf>" and s in single and o not in single}
    subjects = (subjects or set()) | scene_subjects(kb)
    ours, theirs = project(ours, subjects), project(theirs, subjects)
    resolved = single | supers
    plain_ours = {tr for tr in ours if tr[1] not in resolved}
    plain_theirs = {tr for tr in theirs if tr[1] not in resolved}
    values_ours, values_theirs = defaultdict(set), defaultdict(set)
    for s, p, o in ours - plain_ours:
        values_ours[(s, p)].add(o)
    for s, p, o in theirs - plain_theirs:
        values_theirs[(s, p)].add(o)
    out: dict[str, object] = {}
    if plain_ours - plain_theirs:
        out["pmk only"] = sorted(plain_ours - plain_theirs)
    if plain_theirs - plain_ours:
        out["owlrl only"] = sorted(plain_theirs - plain_ours)
    filled = {s for s, p, o in ours if p == t.pmk("filled") and t.value(o) is True}
    bad = sorted(k for k in set(values_ours) | set(values_theirs)
                 if not values_ours.get(k) or (k[1] in single and len(values_ours[k]) != 1)
                 or not (values_ours[k] <= values_theirs.get(k, set()) or _filled_mass(k, filled, values_ours, values_theirs)))
    if bad:
        out["single-valued"] = [(k, sorted(values_ours.get(k, ())), sorted(values_theirs.get(k, ()))) for k in bad]
    if bool(our_errors) != bool(their_errors):
        out["inconsistent"] = {"pmk": our_errors, "owlrl": their_errors}
    return out


def _filled_mass(key, filled: set[str], ours, theirs) -> bool:
    """pmk's mass of a filled object is its class's mass plus its content's (documented): a
    sum of owlrl's values, not one of them."""
    s, p = key
    if p != t.pmk("mass") or s not in filled or len(ours[key]) != 1:
        return False
    total = t.number(next(iter(ours[key])))
    return any(abs(t.number(m) + t.number(c) - total) < 1e-9 for m in theirs.get(key, ()) for c in theirs.get((s, t.pmk("contentMass")), ()))
