"""Incremental OWL 2 RL: the entailments of new ABox triples against a compiled TBox.

owlrl re-derives the whole closure on every call, which costs seconds for an ontology and
minutes for a scene. The TBox's closure does not change when individuals are added, so the
entailments of new individuals follow from the OWL 2 RL instance rules applied to the new
triples only, with the TBox as look-up tables (:mod:`tbox`) and the rest of the knowledge base
as context for the rules with two ABox premises. Rules implemented (OWL 2 RL profile, tables
4-6): cax-sco (with the closure's eqc/int/uni subsumptions), cls-hv1, cls-hv2, cls-svf1,
cls-svf2, cls-avf, cls-int1, prp-dom, prp-rng, prp-spo1, prp-inv1/2, prp-symp, prp-trp, and the
checks cax-dw and cls-nothing2. Equality (sameAs from functional or inverse-functional
properties, keys, max cardinality) and property chains are not: :func:`needs_full_closure`
tells the caller to run owlrl instead when new triples touch them.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from pmk_cli.core import terms as t
from pmk_cli.core.tbox import TBox

Triple = tuple[str, str, str]
TYPE = t.TYPE


@dataclass
class Context:
    """What the knowledge base already holds, for rules whose premises span old and new."""

    types: Callable[[str], set[str]] = lambda node: set()
    objects: Callable[[str, str], set[str]] = lambda s, p: set()
    subjects: Callable[[str, str], set[str]] = lambda p, o: set()


@dataclass
class Entailment:
    triples: dict[Triple, str] = field(default_factory=dict)  # inferred triple -> src
    errors: list[str] = field(default_factory=list)


def needs_full_closure(tbox: TBox, triples: Iterable[Triple]) -> str | None:
    """The first property of ``triples`` that fires a rule this engine does not implement."""
    unsupported = tbox.equality_set
    if not unsupported:
        return None
    for _s, p, _o in triples:
        if p in unsupported:
            return p
        for q in tbox.superprops.get(p, ()):
            if q in unsupported:
                return q
    return None


def entail(tbox: TBox, delta: Iterable[tuple[str, str, str, str]], context: Context | None = None) -> Entailment:
    """Forward-chain the OWL RL instance rules from ``delta`` (s, p, o, src) to a fixpoint.
    Returns only triples not in ``delta``, each attributed to the src that caused it."""
    ctx = context or Context()
    result = Entailment()
    spo: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    pos: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    given: set[Triple] = set()
    queue: list[tuple[Triple, str]] = []

    def known(s: str, p: str, o: str) -> bool:
        return o in spo[s][p]

    def add(triple: Triple, src: str, asserted: bool = False) -> None:
        s, p, o = triple
        if known(s, p, o):
            return
        if p == TYPE and o in ctx.types(s):
            spo[s][p].add(o)
            pos[p][o].add(s)
            return
        spo[s][p].add(o)
        pos[p][o].add(s)
        if asserted:
            given.add(triple)
        else:
            result.triples[triple] = src
        queue.append((triple, src))

    def types_of(node: str) -> set[str]:
        return spo[node][TYPE] | ctx.types(node)

    def objects(s: str, p: str) -> set[str]:
        return spo[s][p] | ctx.objects(s, p)

    def subjects(p: str, o: str) -> set[str]:
        return pos[p][o] | ctx.subjects(p, o)

    for s, p, o, src in delta:
        add((s, p, o), src, asserted=True)
    while queue:
        (s, p, o), src = queue.pop()
        if p == TYPE:
            _type_rules(tbox, s, o, src, add, types_of, objects, subjects, result)
        else:
            _property_rules(tbox, s, p, o, src, add, types_of, objects, subjects)
    for triple in given:
        result.triples.pop(triple, None)
    return result


def _type_rules(tb: TBox, x: str, c: str, src: str, add, types_of, objects, subjects, result: Entailment) -> None:
    for d in tb.supers.get(c, ()):
        if d != c:
            add((x, TYPE, d), src)
    hv = tb.has_value.get(c)
    if hv:
        add((x, hv[0], hv[1]), src)  # cls-hv1
    every = tb.every.get(c)
    if every:
        for y in objects(x, every[0]):  # cls-avf
            if not t.is_literal(y):
                add((y, TYPE, every[1]), src)
    for inter in tb.inter_by_member.get(c, ()):  # cls-int1
        have = types_of(x)
        if all(m in have for m in tb.intersections[inter]):
            add((x, TYPE, inter), src)
    for r in tb.some_by_filler.get(c, ()):  # cls-svf1, the filler's side
        for w in subjects(tb.some[r][0], x):
            add((w, TYPE, r), src)
    if c == t.NOTHING:
        result.errors.append(f"{t.local_name(x)} is a member of owl:Nothing")
    for d in tb.disjoint.get(c, ()):
        if d in types_of(x):
            message = f"{t.local_name(x)} is a member of the disjoint classes {t.local_name(c)} and {t.local_name(d)}"
            if message not in result.errors:
                result.errors.append(message)


def _property_rules(tb: TBox, s: str, p: str, o: str, src: str, add, types_of, objects, subjects) -> None:
    obj = not t.is_literal(o)
    for c in tb.domain.get(p, ()):
        add((s, TYPE, c), src)
    if obj:
        for c in tb.range.get(p, ()):
            add((o, TYPE, c), src)
    for q in tb.superprops.get(p, ()):
        add((s, q, o), src)
    if obj:
        for q in tb.inverses.get(p, ()):
            add((o, q, s), src)
        if p in tb.symmetric_set:
            add((o, p, s), src)
        if p in tb.transitive_set:
            for z in list(objects(o, p)):
                add((s, p, z), src)
            for w in list(subjects(p, s)):
                add((w, p, o), src)
    for r in tb.hv_by_pv.get((p, o), ()):  # cls-hv2
        add((s, TYPE, r), src)
    for r in tb.some_by_p.get(p, ()):  # cls-svf1 / cls-svf2
        filler = tb.some[r][1]
        if filler == t.THING or (obj and filler in types_of(o)):
            add((s, TYPE, r), src)
    if obj:
        for r in tb.every_by_p.get(p, ()):  # cls-avf, the subject's side
            if r in types_of(s):
                add((o, TYPE, tb.every[r][1]), src)
