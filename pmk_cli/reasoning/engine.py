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

import os
from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
TYPE = t.TYPE


@dataclass
class Context:
    """What the knowledge base already holds, for rules whose premises span old and new."""

    types: Callable[[str], set[str]] = lambda node: set()
    objects: Callable[[str, str], set[str]] = lambda s, p: set()
    subjects: Callable[[str, str], set[str]] = lambda p, o: set()

    def prefetch(self, nodes: Iterable[str]) -> None:
        """A hint: these nodes' rows will be asked for (a stored context loads them at once)."""

    def present(self, nodes: Iterable[str]) -> set[str]:
        """Those of ``nodes`` the context already holds rows about."""
        return set()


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
    # owlrl's post-processing: a blank-node predicate ([ owl:inverseOf sumo:part ] in the IEEE
    # ontology) is generalised RDF, kept while chaining and dropped from the answer; with the
    # IEEE union these were 45% of a scene's inferred rows.
    for triple in [tr for tr in result.triples if t.is_bnode(tr[1])]:
        del result.triples[triple]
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
        if (q in tb.domain or q in tb.range or q in tb.transitive_set or q in tb.equality_set
                or q in tb.hv_props or q in tb.some_by_p or q in tb.every_by_p):
            return None
        seen.add((q, swapped))
        todo.extend((r, swapped) for r in tb.superprops.get(q, ()))
        todo.extend((r, not swapped) for r in tb.inverses.get(q, ()))
        if q in tb.symmetric_set:
            todo.append((q, not swapped))
    return frozenset((q, swapped) for q, swapped in seen if not t.is_bnode(q))  # as in entail


def entail_individuals(tbox: TBox, individuals: dict[str, list[Triple]], context: Context | None = None,
                       implied: Callable[[frozenset[str]], set[str]] | None = None) -> Entailment:
    """:func:`entail` for a batch of individuals, each given as src -> its triples (about its
    own nodes: the subjects of its triples, e.g. an object and its pose node).

    A scene of 1,000 objects has a handful of shapes: "a Cup with a pose node of seven numbers
    and a size", and so on. Two individuals of one shape, whose triples differ only in their own
    nodes and in literals no rule reads, have the same entailments up to renaming, so one
    representative per shape is reasoned over and the rest renamed. When any individual cannot
    be renamed safely (it mentions another's nodes, or its entailments reach beyond its own
    nodes, where they could interact: see :func:`_local`), the whole batch goes through
    :func:`entail`. An individual whose nodes the context already knows (an ontology individual
    re-asserted) is a shape of its own: its stored rows take part in its entailments.

    ``implied`` (a node's types -> those of them its other types imply) drops, per shape, the
    entailed types a caller does not store: with a deep class hierarchy they are most of the
    entailments, and renaming them for every member only to drop them costs more than reasoning."""
    owned = {n: src for src, triples in individuals.items() for n, _p, _o in triples}
    ctx = context or Context()

    def joint() -> Entailment:
        ctx.prefetch(list(owned) + [o for triples in individuals.values() for _s, _p, o in triples if t.is_iri(o)])
        return entail(tbox, _flat(individuals), ctx)

    shapes: dict[tuple, list[tuple[str, dict[str, str]]]] = defaultdict(list)
    inert: dict[str, bool] = {}
    known = ctx.present(owned)
    for src, triples in individuals.items():
        key = _shape(tbox, triples, owned, inert)
        if key is None:
            return joint()
        shape, roles = key
        if known.intersection(roles):
            shape = (shape, src)
        shapes[shape].append((src, roles))
    result = Entailment()
    for members in shapes.values():
        rep, rep_roles = members[0]
        found = entail(tbox, _flat({rep: individuals[rep]}), ctx)
        if found.errors or not all(_local(tbox, tr, rep_roles, owned) for tr in found.triples):
            return joint()
        if implied is not None:
            found.triples = _prune_types(found.triples, individuals[rep], rep_roles, ctx, implied)
        for src, roles in members:
            node = {role: n for n, role in roles.items()}
            rename = {n: node[role] for n, role in rep_roles.items()}
            for s, p, o in found.triples:
                result.triples[(rename.get(s, s), p, rename.get(o, o))] = src
    return result


def _prune_types(found: dict[Triple, str], asserted: list[Triple], mine: dict[str, str], ctx: Context,
                 implied: Callable[[frozenset[str]], set[str]]) -> dict[Triple, str]:
    """``found`` without the types of the individual's own nodes that their other types imply
    (asserted, entailed or stored types alike: the members of a shape have the same ones)."""
    types: dict[str, set[str]] = defaultdict(set)
    for s, p, o in [*asserted, *found]:
        if p == TYPE and s in mine:
            types[s].add(o)
    drop = {n: implied(frozenset(have | ctx.types(n))) for n, have in types.items()}
    return {tr: src for tr, src in found.items() if not (tr[1] == TYPE and tr[2] in drop.get(tr[0], ()))}


def _local(tb: TBox, triple: Triple, mine: dict[str, str], owned: dict[str, str]) -> bool:
    """Whether an entailment of one individual stays its own: about its nodes, or pointing at
    them from a shared node (CanBody componentOf can01) through a non-transitive property, so
    that no rule can chain it with another individual's."""
    s, p, o = triple
    if o in owned and o not in mine:
        return False
    return s in mine or (o in mine and p not in tb.transitive_set)


def _flat(individuals: dict[str, list[Triple]]) -> list[tuple[str, str, str, str]]:
    return [(s, p, o, src) for src, triples in individuals.items() for s, p, o in triples]


def _shape(tb: TBox, triples: list[Triple], owned: dict[str, str], inert: dict[str, bool]):
    """(shape key, own node -> role) of one individual; None when it cannot be renamed. A node's
    role is what follows the common prefix of the individual's nodes (``>`` for kb:o5,
    ``.pose>`` for kb:o5.pose), so alike individuals have alike roles."""
    mine = {s for s, _p, _o in triples}
    prefix = os.path.commonprefix(sorted(mine)) if len(mine) > 1 else next(iter(mine), "")[:-1]
    roles = {n: n[len(prefix):] for n in mine}
    canon = []
    for s, p, o in triples:
        if o in mine:
            o = "@" + roles[o]
        elif o in owned:
            return None  # another individual's node: their entailments may interact
        elif t.is_literal(o):
            if p not in inert:
                inert[p] = _inert(tb, p)
            if inert[p]:
                o = "?"  # no rule reads this value: individuals differing in it share a shape
        canon.append(("@" + roles[s], p, o))
    return tuple(sorted(canon)), roles


def _inert(tb: TBox, p: str) -> bool:
    """No rule copies or compares a value of p (only prp-dom reads p, and it ignores the value)."""
    return (not tb.superprops.get(p) or set(tb.superprops[p]) <= {p}) and not tb.inverses.get(p) \
        and p not in tb.symmetric_set and p not in tb.transitive_set and p not in tb.equality_set \
        and p not in tb.hv_props and p not in tb.some_by_p and p not in tb.every_by_p
