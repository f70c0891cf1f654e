"""Reasoning about newly asserted individuals: their OWL RL entailments (pmk's incremental
engine, or owlrl's full closure as the reference), one value per single-valued property, and
only their most specific types kept (the rest is read back through the class hierarchy).
Called by the write path (:mod:`pmk_cli.assertion.scenes`) inside its transaction."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

from pmk_cli.reasoning import engine as reasoner
from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.reasoning.values import resolve
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G

Triple = tuple[str, str, str]
Row = tuple[int, str, str, str, str]
MASS, CONTENT_MASS, FILLED = t.pmk("mass"), t.pmk("contentMass"), t.pmk("filled")


class KBContext(reasoner.Context):
    """Reasoner context over the stored graphs, minus the rows being replaced. Look-ups are
    cached, and :meth:`prefetch` loads many nodes in a few queries: a 1,000-object scene
    otherwise costs thousands of single-row queries."""

    def __init__(self, store: Backend, replaced: set[str], tb: TBox | None = None) -> None:
        self.store = store
        self.replaced = replaced
        self.tb = tb
        self._types: dict[str, set[str]] = {}
        self._rows: dict[tuple[str, str], set[str]] = {}
        self._complete: set[str] = set()  # nodes whose every row is in _rows
        self._subjects: dict[tuple[str, str], set[str]] = {}

    def _kept(self, g: int, src: str) -> bool:
        return not (g in (G.ASSERTED, G.INFERRED) and src in self.replaced)

    def prefetch(self, nodes: Iterable[str]) -> None:
        todo = sorted({n for n in nodes if n not in self._complete})
        for g, s, p, o, src in self.store.quads_for_subjects(todo):
            if self._kept(g, src):
                self._rows.setdefault((s, p), set()).add(o)
        self._complete.update(todo)

    def present(self, nodes: Iterable[str]) -> set[str]:
        todo = list(nodes)
        self.prefetch(todo)
        return {s for (s, _p), objs in self._rows.items() if objs}.intersection(todo)

    def objects(self, s: str, p: str) -> set[str]:
        key = (s, p)
        if key not in self._rows:
            if s in self._complete:
                return set()
            rows = self.store.objects_src(s, p)
            self._rows[key] = {o for g, src, o in rows if self._kept(g, src)}
        return self._rows[key]

    def types(self, node: str) -> set[str]:
        """Stored types and their superclasses: the new individuals' implied types are not
        stored (see _most_specific_types)."""
        if node not in self._types:
            direct = self.objects(node, t.TYPE)
            self._types[node] = direct | {d for c in direct for d in self.tb.super_sets.get(c, ())} if self.tb else direct
        return self._types[node]

    def subjects(self, p: str, o: str) -> set[str]:
        key = (p, o)
        if key not in self._subjects:
            rows = self.store.subjects_src(p, o)
            self._subjects[key] = {s for g, src, s in rows if self._kept(g, src)}
        return self._subjects[key]


def _owlrl_entail(store: Backend, delta: list[tuple[str, str, str, str]], owner: dict[str, str]) -> reasoner.Entailment:
    """The reference path: owlrl's full closure of the ontology plus every asserted triple."""
    import owlrl
    import rdflib

    replaced = set(owner.values())
    graph = onto.graph_of([(s, p, o) for g, s, p, o, src in store.quads((G.ONTOLOGY, G.ASSERTED))
                           if g == G.ONTOLOGY or src not in replaced]
                          + [(s, p, o) for s, p, o, _src in delta])
    base = set(graph)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    result = reasoner.Entailment()
    for s, p, o in graph:
        if (s, p, o) in base or isinstance(s, (rdflib.Literal, rdflib.BNode)) or (p == rdflib.OWL.sameAs and s == o):
            continue
        triple = (onto.to_nt(s), onto.to_nt(p), onto.to_nt(o))
        if triple[0] in owner or triple[2] in owner:
            result.triples[triple] = owner.get(triple[0]) or owner[triple[2]]
    return result


def reason(store: Backend, tb: TBox, plan: dict[str, list[Triple]], engine: str, warnings: list[str]) -> list[tuple[int, str, str, str, str]]:
    """INFERRED rows for the planned individuals, one value per single-valued property."""
    owner: dict[str, str] = {}
    delta = []
    for x, triples in plan.items():
        src = t.local_name(x)
        for s, p, o in triples:
            owner.setdefault(s, src)
            delta.append((s, p, o, src))
    replaced = set(owner.values())
    if engine == "incremental" and reasoner.needs_full_closure(tb, [(s, p, o) for s, p, o, _ in delta]):
        warnings.append("the ontology needs equality or property-chain reasoning for these objects: using owlrl's full closure")
        engine = "owlrl"
    if engine == "owlrl":
        entailment = _owlrl_entail(store, delta, owner)
    else:
        context = KBContext(store, replaced, tb)
        individuals: dict[str, list[Triple]] = defaultdict(list)
        for s, p, o, src in delta:
            individuals[src].append((s, p, o))
        entailment = reasoner.entail_individuals(tb, individuals, context, implier(tb))
    warnings.extend(entailment.errors)
    stored: dict[str, list[tuple[int, str, str]]] = defaultdict(list)
    for g, s, p, o in store.rows_for_subjects(list(owner)):
        if g in (G.ONTOLOGY, G.CLOSURE):
            stored[s].append((g, p, o))
    existing = {(s, p, o) for s, rows in stored.items() for _g, p, o in rows}
    inferred = {tr: src for tr, src in entailment.triples.items() if tr not in existing}
    by_subject: dict[str, list[tuple[str, str]]] = defaultdict(list)
    for s, p, o in inferred:
        by_subject[s].append((p, o))
    rows = []
    closed: dict[frozenset[str], set[str]] = {}  # the reasoner left out implied types: resolution reads them all
    for x, triples in plan.items():
        rows.extend(_resolve_individual(tb, x, triples, stored.get(x, []), by_subject.get(x, []), inferred, warnings, closed))
    # the rest: about the individuals' other nodes (pose, size) and shared nodes (CanBody componentOf can01)
    rows.extend((int(G.INFERRED), s, p, o, src) for (s, p, o), src in inferred.items() if s not in plan)
    return _most_specific_types(tb, plan, stored, owner, rows)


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


def _resolve_individual(tb: TBox, x: str, asserted: list[Triple], stored: list[tuple[int, str, str]],
                        mine: list[tuple[str, str]], inferred: dict[Triple, str],
                        warnings: list[str], closed: dict[frozenset[str], set[str]]) -> list[tuple[int, str, str, str, str]]:
    """``stored``: the ontology's (g, p, o) rows about x; ``mine``: what reasoning gave it;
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
    rows = []
    for p, o in mine:
        if p not in tb.single_set:
            rows.append((int(G.INFERRED), x, p, o, inferred[(x, p, o)]))
    # The mass in the object's current state: a filled object carries its content too; a
    # mass the scene gives is the total and wins.
    filled = any(p == FILLED and t.value(o) is True for _s, p, o in asserted)
    scene_mass = any(p == MASS for _s, p, _o in asserted)
    if filled and not scene_mass and winners.get(MASS):
        content = winners.get(CONTENT_MASS)
        if not content:
            warnings.append(f"{src}: filled, but its class gives no content mass; mass unchanged")
        winners[MASS] = t.double(t.number(winners[MASS]) + (t.number(content) if content else 0.0))
        own.pop(MASS, None)
    for p, o in winners.items():
        if not own.get(p):
            rows.append((int(G.INFERRED), x, p, o, src))
    return rows
