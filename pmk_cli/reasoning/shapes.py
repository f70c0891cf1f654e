"""The fast path: the entailments of many individuals, one representative per shape.

A scene of 1,000 objects has a handful of shapes: "a Cup with a pose node of seven numbers and
a size", and so on. When no rule can join the facts of two individuals (each one's entailments
stay its own: :func:`_local`), the closure of all of them is the union of each one's closure
with the ontology, and two individuals of one shape, whose triples differ only in their own
nodes and in literals no rule reads, have the same entailments up to renaming. So one
representative per shape is reasoned over (:func:`engine.entail`, every rule) and the rest
renamed. When any individual's entailments are not its own, :func:`entail_individuals` says so
and the caller closes the whole ABox at once (the complete path): that, not the shortcut, is
the reference semantics.
"""

from __future__ import annotations

import os
from collections import defaultdict
from collections.abc import Callable

from pmk_cli.reasoning.engine import Context, Entailment, Triple, entail
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t

TYPE = t.TYPE


def entail_individuals(tbox: TBox, individuals: dict[str, list[Triple]], context: Context | None = None,
                       implied: Callable[[frozenset[str]], set[str]] | None = None) -> Entailment | None:
    """:func:`entail` for a batch of individuals, each given as src -> its triples (about its
    own nodes: the subjects of its triples, e.g. an object and its pose node), or None when
    they are not independent of each other (or of individuals stored before: independence is
    a property of each one alone, so the answer holds for the whole knowledge base).

    An individual whose nodes the context mentions (an ontology individual re-asserted, or one
    an ontology triple points at) is a shape of its own: those facts take part in its closure.
    ``implied`` (a node's types -> those of them its other types imply) drops, per shape, the
    entailed types a caller does not store: with a deep class hierarchy they are most of the
    entailments, and renaming them for every member only to drop them costs more than reasoning."""
    owned = {n: src for src, triples in individuals.items() for n, _p, _o in triples}
    ctx = context or Context()
    shapes: dict[tuple, list[tuple[str, dict[str, str]]]] = defaultdict(list)
    inert: dict[str, bool] = {}
    known = ctx.present(owned)
    for src, triples in individuals.items():
        key = _shape(tbox, triples, owned, inert)
        if key is None:
            return None
        shape, roles = key
        if known.intersection(roles):
            shape = (shape, src)
        shapes[shape].append((src, roles))
    result = Entailment()
    for members in shapes.values():
        rep, rep_roles = members[0]
        found = entail(tbox, [(s, p, o, rep) for s, p, o in individuals[rep]], ctx)
        if found.generalised:  # its facts reached a literal as a node (a functional property's values made the same...)
            return None
        if not all(_local(tbox, tr, rep_roles, owned) for tr in [*individuals[rep], *found.triples]):
            return None
        if implied is not None:
            found.triples = _prune_types(found.triples, individuals[rep], rep_roles, ctx, implied)
        for src, roles in members:
            node = {role: n for n, role in roles.items()}
            rename = {n: node[role] for n, role in rep_roles.items()}
            for s, p, o in found.triples:
                result.triples[(rename.get(s, s), p, rename.get(o, o))] = src
            result.errors.extend(e.renamed(rename) for e in found.errors)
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
    """Whether a fact of one individual (asserted or entailed) stays its own: no rule can join
    it with another individual's. It is about the individual's nodes, or points at them from a
    shared node (CanBody componentOf can01); it does not touch another individual's nodes;
    and where it crosses to a shared node (an ontology individual, a literal), its property is
    none that two individuals' facts can meet in at that node: transitive, functional,
    inverse-functional, key, chain or max-cardinality properties (``tb.equality``)."""
    s, p, o = triple
    if (o in owned and o not in mine) or (s in owned and s not in mine):
        return False
    if s in mine and o in mine:
        return True
    if s not in mine and o not in mine:
        return False  # about a shared node: a type of a sensor, a sameAs of two literals
    if t.is_literal(o):
        return p not in tb.inv_functional_set and p not in tb.keys_by_p
    return p not in tb.transitive_set and p not in tb.equality_set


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
                o = "?" + o[o.rfind('"'):]  # no rule reads this value, only its datatype (cls-svf1): '?"^^<dt>'
        canon.append(("@" + roles[s], p, o))
    return tuple(sorted(canon)), roles


def _inert(tb: TBox, p: str) -> bool:
    """No rule copies or compares a value of p (prp-dom reads p and ignores the value;
    cls-svf1 with a datatype filler reads only the datatype, which the shape keeps; dt-not-type
    reads the value, xsd:byte's interval or xsd:token's pattern, and its report names it)."""
    return (not tb.superprops.get(p) or set(tb.superprops[p]) <= {p}) and not tb.inverses.get(p) \
        and p not in tb.symmetric_set and p not in tb.transitive_set and p not in tb.equality_set \
        and p not in tb.hv_props and p not in tb.chain_links and p not in tb.negative_props and p not in tb.prop_disjoint \
        and p not in tb.value_props
