"""Reasoning about the asserted individuals: their OWL 2 RL entailments, one value per
single-valued property, and only their most specific types kept (the rest is read back through
the class hierarchy). Called by the write path (:mod:`pmk_cli.assertion`) inside its transaction.

Two ways to the same closure (README, "What is entailed"):
- the fast path (:mod:`shapes`): each new individual closed alone with the ontology, one per
  shape, stored under its own src, when no rule can join two individuals' facts: a re-assert or
  retract then replaces exactly that individual's rows;
- the complete path: the whole ABox (every asserted individual, and the situation when rules
  read the spatial properties) closed at once, stored under ``#abox`` and recomputed on every
  write while the knowledge base needs it; with ``--reasoner owlrl`` by owlrl itself.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Collection, Iterable
from dataclasses import dataclass, field

from pmk_cli.reasoning import engine as reasoner
from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.rules import SAME, Inconsistency
from pmk_cli.reasoning.shapes import entail_individuals
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.reasoning.values import resolve
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G

Triple = tuple[str, str, str]
Row = tuple[int, str, str, str, str]
MASS, CONTENT_MASS, FILLED = t.pmk("mass"), t.pmk("contentMass"), t.pmk("filled")
ABOX_SRC = "#abox"  # the src of a whole-ABox closure's rows
ONTOLOGY_GRAPHS = (G.ONTOLOGY, G.CLOSURE)


class KBContext(reasoner.Context):
    """The reasoner's context: the ontology and its closure as stored (never other
    individuals' facts: those are either independent, or closed together with the new ones).
    Look-ups are cached, and :meth:`prefetch` loads many nodes in a few queries: a
    1,000-object scene otherwise costs thousands of single-row queries."""

    def __init__(self, store: Backend, tb: TBox) -> None:
        self.store = store
        self.tb = tb
        self._types: dict[str, set[str]] = {}
        self._rows: dict[tuple[str, str], set[str]] = {}
        self._complete: set[str] = set()  # nodes whose every row is in _rows
        self._by_subject: dict[str, set[tuple[str, str]]] = defaultdict(set)
        self._subjects: dict[tuple[str, str], set[str]] = {}
        self._pointing: dict[str, set[tuple[str, str]]] | None = None

    def prefetch(self, nodes: Iterable[str]) -> None:
        todo = sorted({n for n in nodes if n not in self._complete and not t.is_literal(n)})
        for _g, s, p, o, _src in self.store.quads_for_subjects(todo, ONTOLOGY_GRAPHS):
            self._rows.setdefault((s, p), set()).add(o)
            self._by_subject[s].add((p, o))
        self._complete.update(todo)

    def present(self, nodes: Iterable[str]) -> set[str]:
        todo = list(nodes)
        self.prefetch(todo)
        return {n for n in todo if self._by_subject.get(n) or n in self.tb.kb_mentioned_set}

    def objects(self, s: str, p: str) -> set[str]:
        key = (s, p)
        if key not in self._rows:
            if s in self._complete or t.is_literal(s):
                return set()
            self._rows[key] = {o for g, _src, o in self.store.objects_src(s, p) if g in ONTOLOGY_GRAPHS}
        return self._rows[key]

    def types(self, node: str) -> set[str]:
        """Stored types and their superclasses."""
        if node not in self._types:
            direct = self.objects(node, t.TYPE)
            self._types[node] = direct | {d for c in direct for d in self.tb.super_sets.get(c, ())}
        return self._types[node]

    def subjects(self, p: str, o: str) -> set[str]:
        key = (p, o)
        if key not in self._subjects:
            self._subjects[key] = {s for g, _src, s in self.store.subjects_src(p, o) if g in ONTOLOGY_GRAPHS}
        return self._subjects[key]

    def about(self, node: str) -> set[tuple[str, str]]:
        self.prefetch([node])
        return self._by_subject.get(node, set())

    def pointing(self, node: str) -> set[tuple[str, str]]:
        if self._pointing is None:  # only equality needs it: the whole ontology, once
            self._pointing = defaultdict(set)
            for _g, s, p, o, _src in self.store.quads(ONTOLOGY_GRAPHS):
                self._pointing[o].add((s, p))
        return self._pointing.get(node, set())


@dataclass
class Reasoned:
    rows: list[Row]  # INFERRED rows to write
    complete: bool  # from a closure of the whole ABox: they replace every individual's rows
    errors: list[Inconsistency] = field(default_factory=list)


def reason(store: Backend, tb: TBox, plan: dict[str, list[Triple]], engine: str, warnings: list[str],
           others: dict[str, list[Triple]] | None = None, situation: list[Triple] | None = None,
           fast: bool = True) -> Reasoned:
    """INFERRED rows for the planned individuals (IRI -> triples), one value per single-valued
    property. ``others``: every other asserted individual, when the knowledge base's last
    closure was complete (their rows must be redone with these). ``situation``: the spatial
    facts, when rules read the spatial properties (the complete path then closes them too).
    ``fast``: the fast path may be tried (not when the situation will join the closure)."""
    ctx = KBContext(store, tb)
    if engine != "owlrl" and fast and situation is None:
        batch = {**(others or {}), **plan}
        found = entail_individuals(tb, _by_src(batch), ctx, implier(tb))
        if found is not None:
            return Reasoned(_rows(store, tb, batch, found, warnings), complete=False, errors=found.errors)
    everything = {**(others if others is not None else asserted_individuals(store, set(plan))), **plan}
    delta = [(s, p, o, ABOX_SRC) for triples in everything.values() for s, p, o in triples]
    delta += [(s, p, o, ABOX_SRC) for s, p, o in situation or ()]
    if engine == "owlrl":
        found = _owlrl_entail(store, delta)
    else:
        ctx.prefetch(list(everything) + [s for s, _p, _o, _src in delta])
        found = reasoner.entail(tb, delta, ctx)
    return Reasoned(_rows(store, tb, everything, found, warnings), complete=True, errors=found.errors)


def asserted_individuals(store: Backend, skip: Collection[str] = ()) -> dict[str, list[Triple]]:
    """Every asserted individual (IRI -> its asserted triples) but those in ``skip``."""
    by_src: dict[str, list[Triple]] = defaultdict(list)
    for _g, s, p, o, src in store.quads((G.ASSERTED,)):
        by_src[src].append((s, p, o))
    out: dict[str, list[Triple]] = {}
    for src, triples in by_src.items():
        x = next((s for s, _p, _o in triples if t.local_name(s) == src), None)
        if x is not None and x not in skip:
            out[x] = triples
    return out


def _by_src(individuals: dict[str, list[Triple]]) -> dict[str, list[Triple]]:
    return {t.local_name(x): triples for x, triples in individuals.items()}


def _owlrl_entail(store: Backend, delta: list[tuple[str, str, str, str]]) -> reasoner.Entailment:
    """The reference: owlrl's full closure of the ontology files plus every asserted triple
    (and the situation, when given), less what was given and what the ontology's own closure
    holds. Its inconsistency reports become errors under the rule name "owlrl"."""
    import owlrl
    import rdflib

    base_rows = [(s, p, o) for _g, s, p, o, _src in store.quads(ONTOLOGY_GRAPHS)]
    graph = onto.graph_of([(s, p, o) for _g, s, p, o, _src in store.quads((G.ONTOLOGY,))] + [(s, p, o) for s, p, o, _ in delta])
    known = set(base_rows) | {(s, p, o) for s, p, o, _ in delta}
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    result = reasoner.Entailment()
    error_nodes = set(graph.subjects(rdflib.RDF.type, rdflib.URIRef(t.ERRNS + "ErrorMessage")))
    for node in error_nodes:
        for m in graph.objects(node, rdflib.URIRef(t.ERRNS + "error")):
            if "does not match its datatype" not in str(m):  # owlrl's bug: it rejects "0.0"^^xsd:double
                result.errors.append(Inconsistency("owlrl", (), str(m).replace("{", "{{").replace("}", "}}")))
    schema = _schema_terms(graph)
    for s, p, o in graph:
        if isinstance(s, (rdflib.Literal, rdflib.BNode)) or isinstance(p, rdflib.BNode) or s in schema \
                or (p == rdflib.OWL.sameAs and s == o):
            continue
        triple = (onto.to_nt(s), onto.to_nt(p), onto.to_nt(o))
        if triple not in known:
            result.triples[triple] = ABOX_SRC
    return result


def _schema_terms(graph) -> set:
    """Classes, properties, datatypes and the vocabulary's own terms: owlrl's closure of an ABox
    also says things about them (a datatype's disjointness once a literal uses it), which are
    not facts about individuals."""
    import rdflib

    vocab = (str(rdflib.RDF), str(rdflib.RDFS), str(rdflib.OWL), str(rdflib.XSD))
    meta = {rdflib.OWL.Class, rdflib.RDFS.Class, rdflib.RDFS.Datatype, rdflib.OWL.Restriction, rdflib.RDF.Property,
            rdflib.OWL.ObjectProperty, rdflib.OWL.DatatypeProperty, rdflib.OWL.AnnotationProperty, rdflib.OWL.Ontology}
    terms = {s for s, _p, o in graph.triples((None, rdflib.RDF.type, None)) if o in meta}
    return terms | {s for s in graph.subjects() if isinstance(s, rdflib.URIRef) and str(s).startswith(vocab)}


def _rows(store: Backend, tb: TBox, individuals: dict[str, list[Triple]], found: reasoner.Entailment,
          warnings: list[str]) -> list[Row]:
    """The entailments as INFERRED rows: new ones only, literal subjects dropped (a literal's
    sameAs is kept while chaining, not stored), one value per single-valued property."""
    warnings.extend(e.message for e in found.errors)
    stored: dict[str, list[tuple[int, str, str]]] = defaultdict(list)
    for g, s, p, o in store.rows_for_subjects(list(individuals), ONTOLOGY_GRAPHS):
        stored[s].append((g, p, o))
    existing = {(s, p, o) for s, rows in stored.items() for _g, p, o in rows}
    inferred = {tr: src for tr, src in found.triples.items() if tr not in existing and not t.is_literal(tr[0])}
    by_subject: dict[str, list[tuple[str, str]]] = defaultdict(list)
    for s, p, o in inferred:
        by_subject[s].append((p, o))
    rows: list[Row] = []
    closed: dict[frozenset[str], set[str]] = {}  # the reasoner left out implied types: resolution reads them all
    chosen: dict[str, tuple[dict[str, set[str]], dict[str, str]]] = {}
    for x, triples in individuals.items():
        chosen[x] = _resolve_individual(tb, x, triples, stored.get(x, []), by_subject.get(x, []), inferred, warnings, closed, rows)
    # the rest: about the individuals' other nodes (pose, size) and shared nodes (CanBody componentOf can01)
    rest = {tr: src for tr, src in inferred.items() if tr[0] not in individuals}
    rows.extend((int(G.INFERRED), s, p, o, src) for (s, p, o), src in _resolve_rest(store, tb, rest, chosen).items())
    owner = {s: src for x, triples in individuals.items() for src in (t.local_name(x),) for s, _p, _o in triples}
    return _most_specific_types(tb, individuals, stored, owner, rows)


def _most_specific_types(tb: TBox, plan: dict[str, list[Triple]], stored: dict[str, list[tuple[int, str, str]]],
                         owner: dict[str, str], rows: list[tuple[int, str, str, str, str]]) -> list[tuple[int, str, str, str, str]]:
    """Drop the inferred types of the new individuals' nodes that are superclasses of another
    of their types: readers get them back from the stored class hierarchy (Reader.types,
    Backend.subjects, SPARQL), and they were nearly half of all rows written (a Cup's WSubject,
    Artifact, owl:Thing, its hasValue restrictions...). Equivalent classes are both kept."""
    types: dict[str, set[str]] = defaultdict(set)
    for triples in plan.values():
        for s, p, o in triples:
            if p == t.TYPE:
                types[s].add(o)
    for s, got in stored.items():
        types[s].update(o for _g, p, o in got if p == t.TYPE)
    for _g, s, p, o, _src in rows:
        if p == t.TYPE:
            types[s].add(o)
    implied = implier(tb)
    keyed = {s: frozenset(v) for s, v in types.items() if s in owner}
    return [r for r in rows if not (r[2] == t.TYPE and r[1] in keyed and r[3] in implied(keyed[r[1]]))]


def implier(tb: TBox):
    """types -> those of them that another one implies (a strict superclass: equivalent classes
    imply each other and are both kept), memoised: nodes of one shape share their type set."""
    supers = tb.super_sets
    memo: dict[frozenset[str], set[str]] = {}

    def implied(have: frozenset[str]) -> set[str]:
        if have not in memo:
            memo[have] = {c for d in have for c in supers.get(d, ()) if c != d and d not in supers.get(c, ())}
        return memo[have]
    return implied


def _resolve_rest(store: Backend, tb: TBox, rest: dict[Triple, str],
                  chosen: dict[str, tuple[dict[str, set[str]], dict[str, str]]]) -> dict[Triple, str]:
    """One value per single-valued property of the other subjects that got values (an ontology
    individual the same as a scene one, a default reached through a shared node): an equal of
    an asserted individual shows that individual's values; any other keeps its ontology value,
    else the most specific class's default."""
    values: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    for s, p, o in rest:
        if p in tb.single_set:
            values[s][p].add(o)
    if not values:
        return rest
    # the equality entailed now, or stated in the ontology (kb:b2 owl:sameAs ex:crate): either
    # way the node shows its asserted equal's values, its box among them (docs/reasoning.md)
    stored_rows: dict[str, list[tuple[int, str, str]]] = defaultdict(list)
    for g, s, p, o in store.rows_for_subjects(list(values)):
        stored_rows[s].append((g, p, o))
    same: dict[str, set[str]] = defaultdict(set)
    for s, p, o in rest:
        if p == SAME and o in chosen:
            same[s].add(o)
    for s, rows in stored_rows.items():
        same[s].update(o for _g, p, o in rows if p == SAME and o in chosen)
    drop: set[Triple] = set()
    for s, props in values.items():
        if same.get(s):
            mine, winners = chosen[sorted(same[s])[0]]
            winners = {**{p: sorted(v)[0] for p, v in mine.items() if v}, **winners}
        else:
            own: dict[str, set[str]] = defaultdict(set)
            entailed: dict[str, set[str]] = defaultdict(set)
            types = {o for (x, p, o) in rest if x == s and p == t.TYPE}
            for g, p, o in stored_rows.get(s, ()):
                if p in props:
                    (own if g == G.ONTOLOGY else entailed)[p].add(o)
                elif p == t.TYPE:
                    types.add(o)
            for p, found in props.items():
                entailed[p] |= found
            types |= {d for c in list(types) for d in tb.super_sets.get(c, ())}
            winners, _conflicts = resolve(tb, types, own, entailed)
        drop.update((s, p, o) for p, found in props.items() for o in found if o != winners.get(p))
    return {tr: src for tr, src in rest.items() if tr not in drop}


def _resolve_individual(tb: TBox, x: str, asserted: list[Triple], stored: list[tuple[int, str, str]],
                        mine: list[tuple[str, str]], inferred: dict[Triple, str],
                        warnings: list[str], closed: dict[frozenset[str], set[str]], rows: list[Row]
                        ) -> tuple[dict[str, set[str]], dict[str, str]]:
    """Append x's INFERRED rows to ``rows``; return its own and chosen single values.
    ``stored``: the ontology's (g, p, o) rows about x; ``mine``: what reasoning gave it;
    ``closed``: a memo of type sets with their superclasses."""
    src = t.local_name(x)
    own: dict[str, set[str]] = defaultdict(set)
    entailed: dict[str, set[str]] = defaultdict(set)
    types = {o for s, p, o in asserted if p == t.TYPE} | {o for p, o in mine if p == t.TYPE}
    types |= {o for g, p, o in stored if p == t.TYPE}
    key = frozenset(types)
    if key not in closed:
        closed[key] = types | {c for d in types for c in tb.super_sets.get(d, ())}
    types = closed[key]
    for s, p, o in asserted:
        if p in tb.single_set:
            own[p].add(o)
    for g, p, o in stored:
        if p in tb.single_set:
            (own if g == G.ONTOLOGY else entailed)[p].add(o)
    for p, o in mine:
        if p in tb.single_set:
            entailed[p].add(o)
    winners, conflicts = resolve(tb, types, own, entailed)
    warnings.extend(f"{src}: {c}" for c in conflicts)
    # A dropped value leaves with its copies on the property's super-properties (ex:weight
    # above pmk:mass): readers see one value wherever they look.
    dropped = {(q, v) for p, values in entailed.items() if len(values) > 1 or p in own
               for v in values if v != winners.get(p) and v not in own.get(p, ()) for q in tb.superprops.get(p, ())}
    kept = ({(q, v) for p, v in winners.items() for q in tb.superprops.get(p, ())}
            | {(q, v) for p, values in own.items() for v in values for q in tb.superprops.get(p, ())}) if dropped else set()
    for p, o in mine:
        if p not in tb.single_set and ((p, o) not in dropped or (p, o) in kept):
            rows.append((int(G.INFERRED), x, p, o, inferred[(x, p, o)]))
    # The mass in the object's current state: a filled object carries its content too; a
    # mass the scene gives is the total and wins.
    filled = any(p == FILLED and t.value(o) is True for _s, p, o in asserted)
    scene_mass = any(p == MASS for _s, p, _o in asserted)
    if filled and not scene_mass and winners.get(MASS):
        content = winners.get(CONTENT_MASS)
        if not content:
            warnings.append(f"{src}: filled, but its class gives no content mass; mass unchanged")
        else:
            winners[MASS] = t.double(t.number(winners[MASS]) + t.number(content))
            own.pop(MASS, None)
    for p, o in winners.items():
        if not own.get(p):
            rows.append((int(G.INFERRED), x, p, o, src))
    return own, winners
