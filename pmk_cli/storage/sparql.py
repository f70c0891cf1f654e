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
from pmk_cli.storage.dataset import DEFAULT, row_quads, situation_quads
from pmk_cli.storage.protocol import GRAPH_IRI, Backend, G
from pmk_cli.storage.reader import KB, Reader, opened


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


def _dump(store: Backend, out) -> None:
    """Every quad the index holds, as N-Quads, into the binary file ``out`` (rewound)."""
    write = out.write
    for lines in (row_quads(store), situation_quads(store)):
        for batch in lines:
            write("".join(f"{s} {p} {o} <{g}> .\n" for g, s, p, o in batch).encode())
    out.seek(0)


def query_sparql(path: KB, query: str) -> Result:
    import pyoxigraph as ox

    from pmk_cli.storage import backends

    if not isinstance(path, Reader) and backends.is_remote(path):
        return _on_server(path, query)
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
        return _asked(bool(answer))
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
    return _selected(names, out)


def _asked(value: bool) -> Result:
    """An ASK's answer (exit 1 when false), from the embedded index or a server."""
    return Result(value, [Table(["answer"], [["true" if value else "false"]])], answer=value)


def _selected(names: list[str], rows: list[dict[str, str]]) -> Result:
    """A SELECT's solutions, each variable bound to its value, as every backend shows them."""
    return Result(rows, [Table(names, [[r.get(n, "") for n in names] for r in rows])])


def _on_server(path: KB, query: str) -> Result:
    """The query answered by the server the knowledge base lives on, over the same dataset as
    the embedded index: the union graphs as the default graph, the named graphs by IRI."""
    from pmk_cli.storage.backends import kb_path
    from pmk_cli.storage.remote.http import Endpoint, ServerError

    endpoint = Endpoint.at(kb_path(path))  # type: ignore[arg-type]
    try:
        answer = endpoint.select(query, DEFAULT, tuple(GRAPH_IRI[g] for g in G))
    except ServerError as exc:
        if exc.status != 400:
            raise
        raise UsageError(f"SPARQL query refused by {endpoint.url}: {exc.detail}", hint="check the query; prefixes must be declared") from None
    names = answer.get("head", {}).get("vars", [])
    bindings = answer.get("results", {}).get("bindings", [])
    if "boolean" in answer or names == ["__ASK_RETVAL"]:  # Virtuoso answers ASK as a one-row SELECT
        return _asked(bool(answer["boolean"]) if "boolean" in answer else bool(bindings) and bindings[0]["__ASK_RETVAL"]["value"] == "1")
    return _selected(names, [{k: v["value"] for k, v in b.items() if k in names} for b in bindings])
