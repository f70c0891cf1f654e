"""OWL 2 RL entailment of ABox triples against a compiled TBox, to a fixpoint.

owlrl re-derives the whole closure on every call, which costs seconds for an ontology and
minutes for a scene. The TBox's closure does not change when individuals are added, so the
entailments of new triples follow from the OWL 2 RL instance rules (:mod:`rules`) applied from
the new triples only, with the TBox as look-up tables (:mod:`tbox`) and the ontology's own
facts and closure as the context (semi-naive evaluation: every derivation uses at least one
new fact). The result is the closure's new part: equal to owlrl's closure of context plus
triples, less what the context already held (the differential test checks it).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from pmk_cli.reasoning import rules
from pmk_cli.reasoning.rules import SAME, Context, Facts, Inconsistency
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
TYPE = t.TYPE


@dataclass
class Entailment:
    triples: dict[Triple, str] = field(default_factory=dict)  # inferred triple -> src
    errors: list[Inconsistency] = field(default_factory=list)
    generalised: list[Triple] = field(default_factory=list)  # facts about a literal: used while chaining, not kept


def entail(tbox: TBox, delta: Iterable[tuple[str, str, str, str]], context: Context | None = None) -> Entailment:
    """Forward-chain the OWL RL instance rules from ``delta`` (s, p, o, src) to a fixpoint.
    Returns only triples not in ``delta`` nor in the context, each attributed to the src of
    the delta triple it was derived from (first come); and the inconsistencies found."""
    ctx = context or Context()
    result = Entailment()
    f = Facts(ctx, tbox)
    given: set[Triple] = set()
    queue: list[tuple[Triple, str]] = []
    src = ""
    same = tbox.same_set

    def add(triple: Triple, asserted: bool = False) -> None:
        s, p, o = triple
        if f.has(s, p, o):
            return
        f.put(s, p, o)
        if p == TYPE and o in ctx.types(s):
            return  # known: its consequences are in the context's closure already
        if asserted:
            given.add(triple)
        else:
            result.triples[triple] = src
        queue.append((triple, src))

    def flag(error: Inconsistency) -> None:
        if error not in seen_errors:
            seen_errors.add(error)
            result.errors.append(error)

    seen_errors: set[Inconsistency] = set()
    for s, p, o, src in delta:
        add((s, p, o), asserted=True)
    while queue:
        (s, p, o), src = queue.pop()
        if p == TYPE:
            rules.type_rules(tbox, f, s, o, add, flag)
        elif p == SAME:
            f.equalities = True
            rules.equality_rules(tbox, f, s, o, add, flag)
        else:
            rules.property_rules(tbox, f, s, p, o, add, flag)
        if f.equalities or s in same or o in same:
            rules.replace_equals(f, s, p, o, add, flag)
    for triple in given:
        result.triples.pop(triple, None)
    # owlrl's post-processing: a blank-node predicate ([ owl:inverseOf sumo:part ] in the IEEE
    # ontology) is generalised RDF, kept while chaining and dropped from the answer; with the
    # IEEE union these were 45% of a scene's inferred rows. So are reflexive sameAs (eq-ref).
    # So are facts about a literal ("1" rdf:type ex:C), which took part as a node, as in owlrl;
    # they are kept aside, for the fast path to see that two individuals met at a literal.
    for triple in [tr for tr in result.triples if t.is_bnode(tr[1]) or (tr[1] == SAME and tr[0] == tr[2]) or t.is_literal(tr[0])]:
        if t.is_literal(triple[0]) and not (triple[1] == SAME and triple[0] == triple[2]):
            result.generalised.append(triple)
        del result.triples[triple]
    return result


def property_expansion(tb: TBox, p: str) -> frozenset[tuple[str, bool]] | None:
    """What prp-spo1, prp-inv1/2 and prp-symp derive from one ``p`` triple, as (q, swapped)
    pairs, ``(p, False)`` included: s p o gives s q o, or o q s when swapped.

    This lets a caller with many triples of few properties (the situation: 290,000 facts of
    nine relations) entail them per property instead of per triple. None when p, or a property
    it implies, fires any other rule (domain, range, transitivity, a restriction on it,
    equality): those triples need :func:`entail`."""
    seen: set[tuple[str, bool]] = set()
    todo = [(p, False)]
    while todo:
        q, swapped = todo.pop()
        if (q, swapped) in seen:
            continue
        if q in tb.read_props:
            return None
        seen.add((q, swapped))
        todo.extend((r, swapped) for r in tb.superprops.get(q, ()))
        todo.extend((r, not swapped) for r in tb.inverses.get(q, ()))
        if q in tb.symmetric_set:
            todo.append((q, not swapped))
    return frozenset((q, swapped) for q, swapped in seen if not t.is_bnode(q))  # as in entail


class MemoryContext(Context):
    """A context over triples in memory (a closed graph: an ontology and its closure), for
    callers without a knowledge base: tests, benchmarks, a library user's own graph."""

    def __init__(self, triples: Iterable[Triple], tb: TBox) -> None:
        self.spo: dict[str, dict[str, set[str]]] = {}
        self.pos: dict[tuple[str, str], set[str]] = {}
        self.ops: dict[str, set[tuple[str, str]]] = {}
        for s, p, o in triples:
            self.spo.setdefault(s, {}).setdefault(p, set()).add(o)
            self.pos.setdefault((p, o), set()).add(s)
            self.ops.setdefault(o, set()).add((s, p))
        self.tb = tb

    def objects(self, s: str, p: str) -> set[str]:  # type: ignore[override]
        return self.spo.get(s, {}).get(p, set())

    def subjects(self, p: str, o: str) -> set[str]:  # type: ignore[override]
        return self.pos.get((p, o), set())

    def types(self, node: str) -> set[str]:  # type: ignore[override]
        direct = self.objects(node, TYPE)
        return direct | {d for c in direct for d in self.tb.super_sets.get(c, ())}

    def about(self, node: str) -> set[tuple[str, str]]:  # type: ignore[override]
        return {(p, o) for p, objs in self.spo.get(node, {}).items() for o in objs}

    def pointing(self, node: str) -> set[tuple[str, str]]:  # type: ignore[override]
        return self.ops.get(node, set())

    def present(self, nodes: Iterable[str]) -> set[str]:
        return {n for n in nodes if n in self.spo or n in self.ops}
