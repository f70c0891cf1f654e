"""The knowledge base as a SPARQL dataset: the quads every SPARQL view of it holds (the
embedded index of :mod:`sparql`, a server's public graphs in :mod:`remote`).

The default graph is the union of DEFAULT: the union graph (every graph's rows, with the implied
types and one value per single-valued property, the value every command shows) and the packed
situation; each named graph is also there under its own IRI (protocol.GRAPH_IRI) for those who
want to see what was asserted and inferred.
"""

from __future__ import annotations

from collections.abc import Iterator

from pmk_cli.storage.protocol import GRAPH_IRI, PRECEDENCE, SITUATION_PARTS, Backend, G
from pmk_cli.storage.terms import SUBCLASS, TYPE

UNION = "https://w3id.org/pmk/graph/union"


def union_triples(store: Backend) -> set[tuple[str, str, str]]:
    """What the knowledge base says, as SPARQL's default graph has it: every graph, the
    implied types, one value per single-valued property (the value every command shows)."""
    return set(_union(store, _with_implied_types(list(store.all_rows()))))


def _union(store: Backend, rows: list[tuple[int, str, str, str]]) -> list[tuple[str, str, str]]:
    single = set(store.meta("single_valued", []))  # type: ignore[arg-type]
    rank = {int(g): i for i, g in enumerate(PRECEDENCE)}
    best: dict[tuple[str, str], int] = {}
    for g, s, p, o in rows:
        if p in single:
            key, r = (s, p), rank[g]
            if r < best.get(key, 99):
                best[key] = r
    return [(s, p, o) for g, s, p, o in rows if p not in single or rank[g] == best[(s, p)]]


def _with_implied_types(rows: list[tuple[int, str, str, str]]) -> list[tuple[int, str, str, str]]:
    """The rows plus the superclass memberships that are implied and not stored (a scene
    individual keeps only its most specific types), in the inferred graph, as owlrl gives them."""
    supers: dict[str, set[str]] = {}
    types: dict[str, set[str]] = {}
    for _g, s, p, o in rows:
        if p == SUBCLASS:
            supers.setdefault(s, set()).add(o)
        elif p == TYPE:
            types.setdefault(s, set()).add(o)
    extra = [(int(G.INFERRED), s, TYPE, d) for s, have in types.items()
             for d in sorted({d for c in have for d in supers.get(c, ())} - have)]
    return rows + extra


# The default graph a query sees is the union of these graphs: the rows, resolved to one value
# per single-valued property, and the packed situation (spatial facts are never single-valued,
# so they need no resolution and are written once, not twice).
SPATIAL_EXTRA = "https://w3id.org/pmk/graph/union-situation"
DEFAULT = (UNION, GRAPH_IRI[G.SITUATION], SPATIAL_EXTRA)


def row_quads(store: Backend) -> Iterator[list[tuple[str, str, str, str]]]:
    """The index's quads (graph IRI, s, p, o) but the packed situation's, in batches: the
    resolved rows in the union graph, then every named graph."""
    rows = [(g, s, p, o) for g, s, p, o, _src in store.quads(tuple(G))]
    rows += [(int(G.TEMPORAL), s, p, o) for s, p, o in store.episode_triples()]
    rows = _with_implied_types(rows)
    yield [(UNION, s, p, o) for s, p, o in _union(store, rows)]
    iris = {int(g): GRAPH_IRI[g] for g in G}
    yield [(iris[g], s, p, o) for g, s, p, o in rows]


def situation_quads(store: Backend) -> Iterator[list[tuple[str, str, str, str]]]:
    """The packed situation's quads, a chunk of terms at a time (a 10,000-object KB holds
    over two million spatial facts; spatial facts are never single-valued, so they need no
    resolution and are in the default graph through SITUATION and SPATIAL_EXTRA)."""
    for g in SITUATION_PARTS:
        terms, flat = store.situation_ids(g)
        graphs = [GRAPH_IRI[g]] if g == G.SITUATION else [GRAPH_IRI[g], SPATIAL_EXTRA]
        for graph in graphs:
            step = 3 * 65536
            for at in range(0, len(flat), step):
                part = flat[at:at + step]
                yield [(graph, terms[a], terms[b], terms[c]) for a, b, c in zip(part[0::3], part[1::3], part[2::3])]


