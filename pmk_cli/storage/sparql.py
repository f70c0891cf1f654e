"""SPARQL over the knowledge base (SELECT and ASK), with pyoxigraph.

The stored rows are N-Triples terms, so they load into an Oxigraph store as N-Quads with no
conversion: a persistent index beside the knowledge base, built by the first query after each
write. The default graph is the union of the named graphs, with one value per
single-valued property (the one every other pmk answer shows); each named graph is also there
under its own IRI (store.GRAPH_IRI) for those who want to see what was asserted and inferred.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import time
from pathlib import Path

from pmk_cli.errors import UsageError
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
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


def query_sparql(path: KB, query: str, full_iris: bool = False) -> Result:
    """A SELECT or ASK over the knowledge base, with :data:`terms.PREFIXES` predeclared; the
    table shows IRIs as prefix:name unless ``full_iris`` (JSON always has them in full)."""
    import pyoxigraph as ox

    from pmk_cli.storage import backends

    if not isinstance(path, Reader) and backends.is_remote(path):
        return _on_server(path, query, full_iris)
    with opened(path) as reader:
        graph = reader.memo("oxigraph", lambda: _graph(reader.store))  # opened once per open KB
    try:
        answer = graph.query(query, prefixes=t.PREFIXES, default_graph=[ox.NamedNode(g) for g in DEFAULT],
                             named_graphs=[ox.NamedNode(GRAPH_IRI[g]) for g in G])
    except SyntaxError as exc:
        raise _syntax_error(query, str(exc)) from None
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
                row[name] = (term.value, isinstance(term, ox.NamedNode))
        out.append(row)
    return _selected(names, out, full_iris)


def _syntax_error(query: str, message: str) -> UsageError:
    """One short line for a parser's message: where, what is there, what went wrong (the
    parser's list of expected characters is Unicode ranges nobody can read)."""
    found = re.match(r"error at (\d+):(\d+): (.*)", message, re.S)
    if not found:
        return UsageError(f"SPARQL syntax error: {message.splitlines()[0][:200]}", hint=_SPARQL_HINT)
    line, col, detail = int(found[1]), int(found[2]), found[3]
    text = (query.splitlines() or [""])[min(line, len(query.splitlines() or [""])) - 1]
    before = text[:max(col - 1, 0)]
    if "Prefix not found" in detail:
        prefix = re.search(r"([A-Za-z][\w.-]*)?:[\w.-]*$", before)
        what = f"undeclared prefix '{prefix[1] or ''}:'" if prefix else "undeclared prefix"
        hint = f"declare it (PREFIX ex: <...>); predeclared: {', '.join(t.PREFIXES)}"
    else:
        what = detail if len(detail) <= 60 and "\n" not in detail else "unexpected text"
        hint = _SPARQL_HINT
    near = (before[-20:] + text[max(col - 1, 0):][:20]).strip()
    return UsageError(f"SPARQL syntax error at line {line}, column {col}, near '{near}': {what}", hint=hint)


_SPARQL_HINT = "check the query (SELECT or ASK; `pmk query sparql --help` has an example)"


def _asked(value: bool) -> Result:
    """An ASK's answer (exit 1 when false), from the embedded index or a server."""
    return Result(value, [Table(["answer"], [["true" if value else "false"]])], answer=value)


def _selected(names: list[str], rows: list[dict[str, tuple[str, bool]]], full_iris: bool) -> Result:
    """A SELECT's solutions as every backend shows them: each variable bound to its value
    (IRIs in full) in JSON, IRIs as prefix:name in the table (``full_iris``: in full)."""
    shown = (lambda v, is_iri: v) if full_iris else (lambda v, is_iri: t.compact(v) if is_iri else v)
    table = Table(names, [[shown(*r[n]) if n in r else "" for n in names] for r in rows])
    return Result([{n: v[0] for n, v in r.items()} for r in rows], [table])


def _on_server(path: KB, query: str, full_iris: bool) -> Result:
    """The query answered by the server the knowledge base lives on, over the same dataset as
    the embedded index: the union graphs as the default graph, the named graphs by IRI."""
    from pmk_cli.storage.backends import kb_path
    from pmk_cli.storage.remote.http import Endpoint, ServerError

    endpoint = Endpoint.at(kb_path(path))  # type: ignore[arg-type]
    try:
        answer = endpoint.select(_declared(query), DEFAULT, tuple(GRAPH_IRI[g] for g in G))
    except ServerError as exc:
        if exc.status != 400:
            raise
        raise UsageError(f"SPARQL query refused by {endpoint.url}: {exc.detail}", hint="check the query; prefixes must be declared") from None
    names = answer.get("head", {}).get("vars", [])
    bindings = answer.get("results", {}).get("bindings", [])
    if "boolean" in answer or names == ["__ASK_RETVAL"]:  # Virtuoso answers ASK as a one-row SELECT
        return _asked(bool(answer["boolean"]) if "boolean" in answer else bool(bindings) and bindings[0]["__ASK_RETVAL"]["value"] == "1")
    return _selected(names, [{k: (v["value"], v.get("type") == "uri") for k, v in b.items() if k in names} for b in bindings], full_iris)


def _declared(query: str) -> str:
    """The query with the predeclared prefixes it uses and does not declare, for a server
    (which knows none of them): declared on the query's first line, so that line numbers in
    the server's errors stay the query's own."""
    own = {m.lower() for m in re.findall(r"PREFIX\s+([\w.-]*):", query, re.I)}
    used = [p for p in t.PREFIXES if p not in own and re.search(rf"(?<![\w<]){re.escape(p)}:", query)]
    return "".join(f"PREFIX {p}: <{t.PREFIXES[p]}> " for p in used) + query
