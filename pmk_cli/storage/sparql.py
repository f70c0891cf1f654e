"""SPARQL over the knowledge base (SELECT and ASK), with pyoxigraph.

The stored rows are N-Triples terms, so they load into an in-memory Oxigraph store as N-Quads
with no conversion. The default graph is the union of the named graphs, with one value per
single-valued property (the one every other pmk answer shows); each named graph is also there
under its own IRI (store.GRAPH_IRI) for those who want to see what was asserted and inferred.
"""

from __future__ import annotations

import re

from pmk_cli.errors import UsageError
from pmk_cli.results import Result, Table
from pmk_cli.storage.protocol import GRAPH_IRI, PRECEDENCE, Backend, G
from pmk_cli.storage.reader import KB, opened
from pmk_cli.storage.terms import SUBCLASS, TYPE

UNION = "https://w3id.org/pmk/graph/union"


def _nquads(store: Backend, named: bool = True) -> str:
    """The KB as N-Quads: the union graph (one value per single-valued property) and, when
    ``named``, every named graph too. The union is loaded as the default graph, not computed
    by the engine, because it must hide the class defaults an instance's own value replaced."""
    rows = _with_implied_types(list(store.all_rows()))
    union = f"<{UNION}> ."
    lines = [f"{s} {p} {o} {union}" for s, p, o in _union(store, rows)]
    if named:
        iris = {int(g): f"<{GRAPH_IRI[g]}> ." for g in G}
        lines.extend(f"{s} {p} {o} {iris[g]}" for g, s, p, o in rows)
    return "\n".join(lines)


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


_NAMES_GRAPHS = re.compile(r"\b(GRAPH|FROM)\b", re.I)


def _graph(store: Backend, named: bool):
    import pyoxigraph as ox

    graph = ox.Store()
    graph.load(_nquads(store, named).encode(), format=ox.RdfFormat.N_QUADS)
    return graph


def query_sparql(path: KB, query: str) -> Result:
    import pyoxigraph as ox

    with opened(path) as reader:
        # The named graphs only for a query that names graphs: half the loading otherwise.
        named = bool(_NAMES_GRAPHS.search(query))
        graph = reader.memo(("oxigraph", named), lambda: _graph(reader.store, named))  # loaded once per open KB
    try:
        answer = graph.query(query, default_graph=ox.NamedNode(UNION),
                             named_graphs=[ox.NamedNode(GRAPH_IRI[g]) for g in G])
    except SyntaxError as exc:
        raise UsageError(f"SPARQL syntax error: {exc}", hint="check the query; prefixes must be declared") from None
    except (OSError, ValueError) as exc:
        raise UsageError(f"SPARQL query failed: {exc}") from None
    if isinstance(answer, ox.QueryBoolean):
        value = bool(answer)
        return Result(value, [Table(["answer"], [["true" if value else "false"]])], answer=value)
    if not isinstance(answer, ox.QuerySolutions):
        raise UsageError("only SELECT and ASK queries are answered", hint="for CONSTRUCT, use `pmk kb export` and a SPARQL tool")
    names = [v.value for v in answer.variables]
    out = []
    for solution in answer:
        row = {}
        for name in names:
            term = solution[name]
            if term is not None:
                row[name] = term.value
        out.append(row)
    table = Table(names, [[r.get(n, "") for n in names] for r in out])
    return Result(out, [table])
