"""SPARQL over the knowledge base (SELECT and ASK), with pyoxigraph.

The stored rows are N-Triples terms, so they load into an Oxigraph store as N-Quads with no
conversion: a persistent index beside the knowledge base, built by the first query after each
write. The default graph is the union of the named graphs, with one value per
single-valued property (the one every other pmk answer shows); each named graph is also there
under its own IRI (store.GRAPH_IRI) for those who want to see what was asserted and inferred.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

from pmk_cli.errors import UsageError
from pmk_cli.results import Result, Table
from pmk_cli.storage.protocol import GRAPH_IRI, PRECEDENCE, SITUATION_PARTS, Backend, G
from pmk_cli.storage.reader import KB, opened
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


def _graph(store: Backend):
    """The knowledge base as an Oxigraph store: the persistent index beside the file when it
    is current or can be built, else loaded into memory for this process (the same quads)."""
    import pyoxigraph as ox

    index = _index(store)
    if index is not None:
        return index
    graph = ox.Store()
    with tempfile.TemporaryFile("w+b") as dump:
        _dump(store, dump)
        graph.bulk_load(dump, format=ox.RdfFormat.N_QUADS)
    return graph


def _index(store: Backend):
    """The on-disk SPARQL index of the knowledge base's current state, ``<kb>.sparql/<token>``.

    Built once per committed write (by the first query after it, not by the write: asserts
    stay as fast as before), then opened read-only by every later query, in any process, in
    milliseconds (a 10,000-object KB otherwise reloads millions of quads per query). Crash-safe
    by construction: built in a temporary folder and renamed to the write's token, so a
    half-built index is never seen and a stale one never matches. None when the folder cannot
    be written (a read-only KB): the caller loads into memory as before."""
    import pyoxigraph as ox

    token = store.generation()
    where = getattr(store, "path", None)
    if token is None or where is None:
        return None
    root = Path(where).with_name(Path(where).name + ".sparql")
    current = root / token
    if not current.is_dir():
        try:
            root.mkdir(exist_ok=True)
            with tempfile.TemporaryFile("w+b", dir=root) as dump:
                with store.snapshot():  # one state, read at once: a writer waits only for the dump
                    token = store.generation() or token  # a write may have landed since: name what is dumped
                    _dump(store, dump)
                current = root / token
                building = Path(tempfile.mkdtemp(prefix=f"{token}.", suffix=".building", dir=root))
                index = ox.Store(str(building))
                index.bulk_load(dump, format=ox.RdfFormat.N_QUADS)
                index.flush()
                del index
            try:
                os.rename(building, current)
            except OSError:  # another process built it first: theirs serves
                shutil.rmtree(building, ignore_errors=True)
        except OSError:
            return None
        _sweep(root, token)
    try:
        return ox.Store.read_only(str(current))
    except OSError:
        return None


def _sweep(root: Path, token: str) -> None:
    """Remove the indexes of earlier states, and builds a crash left an hour ago (best effort:
    another process may be sweeping too)."""
    try:
        for old in root.iterdir():
            if old.name != token and (not old.name.endswith(".building") or time.time() - old.stat().st_mtime > 3600):
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


# The default graph a query sees is the union of these graphs: the rows, resolved to one value
# per single-valued property, and the packed situation (spatial facts are never single-valued,
# so they need no resolution and are written once, not twice).
SPATIAL_EXTRA = "https://w3id.org/pmk/graph/union-situation"
DEFAULT = (UNION, GRAPH_IRI[G.SITUATION], SPATIAL_EXTRA)


def _dump(store: Backend, out) -> None:
    """Every quad the index holds, as N-Quads, into the binary file ``out`` (rewound): the
    resolved rows in the union graph, every named graph, the packed situation streamed a
    chunk of terms at a time (a 10,000-object KB holds over two million spatial facts)."""
    rows = [(g, s, p, o) for g, s, p, o, _src in store.quads(tuple(G))]
    rows += [(int(G.TEMPORAL), s, p, o) for s, p, o in store.episode_triples()]
    rows = _with_implied_types(rows)
    write = out.write
    union = f"<{UNION}> .\n"
    for s, p, o in _union(store, rows):
        write(f"{s} {p} {o} {union}".encode())
    iris = {int(g): f"<{GRAPH_IRI[g]}> .\n" for g in G}
    for g, s, p, o in rows:
        write(f"{s} {p} {o} {iris[g]}".encode())
    for g in SITUATION_PARTS:
        terms, flat = store.situation_ids(g)
        tails = [iris[int(g)]] if g == G.SITUATION else [iris[int(g)], f"<{SPATIAL_EXTRA}> .\n"]
        for tail in tails:
            step = 3 * 65536
            for at in range(0, len(flat), step):
                part = flat[at:at + step]
                write("".join(f"{terms[a]} {terms[b]} {terms[c]} {tail}" for a, b, c in zip(part[0::3], part[1::3], part[2::3])).encode())
    out.seek(0)


def query_sparql(path: KB, query: str) -> Result:
    import pyoxigraph as ox

    with opened(path) as reader:
        graph = reader.memo("oxigraph", lambda: _graph(reader.store))  # opened once per open KB
    try:
        answer = graph.query(query, default_graph=[ox.NamedNode(g) for g in DEFAULT],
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
