"""SPARQL over the knowledge base (SELECT and ASK), with pyoxigraph.

The stored rows are N-Triples terms, so they load into an Oxigraph store as N-Quads with no
conversion. The default graph is the union of the named graphs, with one value per
single-valued property (the one every other pmk answer shows); each named graph is also there
under its own IRI (store.GRAPH_IRI) for those who want to see what was asserted and inferred.

What a query runs on, cheapest first (:func:`_index`): the persistent index of the KB's state
beside the file; that index followed from an earlier state's by the writes' log (milliseconds
after a small write); a partial index of only the quads the query can read, when its patterns
name their predicates (:mod:`.keys`, :func:`dataset.key_quads`): a COUNT of pmk:on right after
a 10,000-object assert reads 10,000 of the 3.1 million quads, half a second where the whole
index takes ten, and after a small write it too is followed by the log; else the whole index,
made once per state. The same answers on each, rows in the same order (on-disk stores list
quads in key order, whatever else they hold; tests/test_sparql_partial.py).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from pathlib import Path

from pmk_cli.errors import UsageError
from pmk_cli.results import Result, Table
from pmk_cli.storage import terms as t
from pmk_cli.storage.dataset import DEFAULT, Key, key_quads, row_quads, situation_quads
from pmk_cli.storage.protocol import GRAPH_IRI, Backend, G
from pmk_cli.storage.reader import KB, Reader, opened
from pmk_cli.storage.sparql import keys as query_keys

# A partial index holds at most a quarter of the KB's quads (and at least PART_MIN may go in
# one), and all of a state's partial indexes together at most as many as the whole index: a
# partial index costs what the whole one does per quad, so past that the whole one, built
# once for every later query, is the cheaper wait.
PART_MIN = 100_000
PARTS_MAX = 8  # partial indexes of one state, at most: then the whole one
PART_FORMAT = 1  # of a partial index's keys.json: another is not used


def _graph(reader: Reader, keys: frozenset[Key] | None):
    """The Oxigraph store a query with ``keys`` (:func:`keys.keys`; None: any quad) runs
    on: the persistent index of the KB's state or a partial one (:func:`_index`), else, where
    no folder can be written beside the KB, the same quads loaded into memory. Kept by the
    reader (a server's until the next write): each store opened once, and once the whole
    dataset is open it answers every query."""
    import pyoxigraph as ox

    kept: dict = reader.memo("oxigraph", dict)
    if "whole" in kept:
        return kept["whole"]
    if keys in kept:
        return kept[keys]
    store = reader.store
    if not keys and keys is not None:  # no pattern (SELECT (1 AS ?x) {}): no quad is read
        return ox.Store()
    where = _index(store, keys)
    if where is not None:
        if where not in kept:
            try:
                kept[where] = ox.Store.read_only(str(where))
            except OSError:
                where = None
        if where is not None:
            if where.name == store.generation():
                kept["whole"] = kept[where]
            elif keys is not None:
                kept[keys] = kept[where]
            return kept[where]
    if keys is not None and len(kept) < PARTS_MAX:
        quads = key_quads(store, keys, _budget(store))
        if quads is not None:
            graph = ox.Store()
            _load(graph, quads)
            kept[keys] = graph
            return graph
    graph = ox.Store()
    with tempfile.TemporaryFile("w+b") as dump:
        _dump(store, dump)
        graph.bulk_load(dump, format=ox.RdfFormat.N_QUADS)
    kept["whole"] = graph
    return graph


def _index(store: Backend, keys: frozenset[Key] | None = None) -> Path | None:
    """The on-disk SPARQL index a query with ``keys`` (None: any quad) runs on, for the
    knowledge base's current state: ``<kb>.sparql/<generation token>``, or a partial index of
    that state holding every quad the keys match, ``<kb>.sparql/<token>-<digest>/store``.

    In this order: the whole index of the state, when a query made it; a partial index of the
    state that covers the keys; the whole index made from the index of an earlier state and
    the writes' log of what they changed (:mod:`pmk_cli.storage.delta.index`: milliseconds after
    a write of a few objects); a partial index of the quads the keys match made the same way
    from an earlier state's that covers them (:func:`_follow_part`), else from the knowledge
    base when they are few (:func:`_part`; a 10,000-object KB's whole index is 3.1 million
    quads, ten seconds to make); else the whole index, made from every quad (:func:`_build`),
    which then serves every query (the partial ones are swept). Made by the first query that
    needs it (asserts stay as fast as before), then opened read-only by every later query, in
    any process, in milliseconds. Crash-safe by construction: made in a temporary folder and
    renamed to the write's token, so a half-made index is never seen and a stale one never
    matches. None when the folder cannot be written (a read-only KB): the caller loads into
    memory as before."""
    from pmk_cli.storage.delta import index as index_delta

    token = store.generation()
    where = getattr(store, "path", None)
    if token is None or where is None:
        return None
    root = Path(where).with_name(Path(where).name + ".sparql")
    current = root / token
    if current.is_dir():
        return current
    if keys is not None:
        part = _covering(root, token, keys)
        if part is not None:
            return part
    try:
        root.mkdir(exist_ok=True)
        token = index_delta.follow(store, root) or ""
        if not token and keys is not None:
            part = _follow_part(store, root, keys) or _part(store, root, keys)
            if part is not None:
                _sweep(root, part.parent.name.split("-")[0], parts=True)
                return part
        token = token or _build(store, root)
    except OSError:
        return None
    _sweep(root, token)
    return root / token


def _build(store: Backend, root: Path) -> str:
    """Make the index of the store's state whole, from every quad; its token."""
    import pyoxigraph as ox

    from pmk_cli.storage.delta.index import FORMAT_LINE

    with tempfile.TemporaryFile("w+b", dir=root) as dump:
        with store.snapshot():  # one state, read at once: a writer waits only for the dump
            token = str(store.generation())  # a write may have landed since: name what is dumped
            _dump(store, dump)
        dump.seek(0, os.SEEK_END)
        dump.write(FORMAT_LINE.encode())
        dump.seek(0)
        building = Path(tempfile.mkdtemp(prefix=f"{token}.", suffix=".building", dir=root))
        try:
            index = ox.Store(str(building))
            # parsed, then added: the loader would rename blank nodes, and a later delta must
            # name them as the knowledge base does (delta/index.py's FORMAT)
            index.bulk_extend(ox.parse(dump, format=ox.RdfFormat.N_QUADS))
            index.flush()
            del index
            os.rename(building, root / token)
        except OSError:  # another process built it first: theirs serves
            shutil.rmtree(building, ignore_errors=True)
            if not (root / token).is_dir():
                raise
    return token


def _budget(store: Backend, used: int = 0) -> int:
    """How many quads a partial index of the store's state may hold when its partial indexes
    hold ``used``: a quarter of the whole index's (about: the rows twice, in their graph and
    the union graph, SITUATION's packed facts once, INFERRED's twice), at least PART_MIN, and
    what is left of the whole index's size (or of PART_MIN, for a small KB)."""
    size = 2 * store.count() - store.part_count(G.SITUATION)
    return min(max(PART_MIN, size // 4), max(PART_MIN, size) - used)


def _parts(root: Path, token: str) -> list[tuple[Path, dict]]:
    """The partial indexes of the state ``token``: (folder, its keys.json)."""
    out = []
    try:
        for folder in root.iterdir():
            if folder.name.startswith(f"{token}-") and not folder.name.endswith(".building"):
                try:
                    about = json.loads((folder / "keys.json").read_text())
                except (OSError, ValueError):
                    continue
                if about.get("format") == PART_FORMAT:
                    out.append((folder, about))
    except OSError:
        pass
    return out


def _covering(root: Path, token: str, keys: frozenset[Key]) -> Path | None:
    """A partial index of the state ``token`` that holds every quad ``keys`` match: each key
    one of its own, or its predicate with any object."""
    for folder, about in _parts(root, token):
        have = {tuple(k) for k in about.get("keys", [])}
        if all(k in have or (k[0], None) in have for k in keys):
            return folder / "store"
    return None


def _follow_part(store: Backend, root: Path, keys: frozenset[Key]) -> Path | None:
    """A partial index of the store's state made from a partial index of an earlier state
    that covers ``keys`` and the writes' log (:func:`delta.index.follow_part`: after a write of
    a few objects, cheaper than reading the quads again); None when there is none to follow."""
    from pmk_cli.storage.delta import index as index_delta

    token = store.generation()
    bases: dict[str, tuple[Path, dict]] = {}
    try:
        names = sorted(p.name.split("-")[0] for p in root.iterdir() if re.fullmatch(r"[0-9a-f]{32}-[0-9a-f]{16}", p.name))
    except OSError:
        return None
    for earlier in sorted(set(names) - {str(token)}):
        for folder, about in _parts(root, earlier):
            have = {tuple(k) for k in about.get("keys", [])}
            if all(k in have or (k[0], None) in have for k in keys):
                bases.setdefault(earlier, (folder, about))
    found = index_delta.follow_part(store, root, bases)
    return found / "store" if found is not None else None


def _part(store: Backend, root: Path, keys: frozenset[Key]) -> Path | None:
    """Make a partial index of the store's state: the dataset's quads that ``keys`` match
    (:func:`dataset.key_quads`), exactly as the whole index holds them, so a query whose
    patterns only match those answers the same, rows in the same order (an on-disk store
    lists quads in its keys' order, whatever else it holds; an in-memory one in the order
    they were added). None when there would be too many (the budget, counted before any quad
    is made; past the state's share for partial indexes; PARTS_MAX of them already)."""
    import pyoxigraph as ox

    with store.snapshot():
        token = str(store.generation())
        made = _parts(root, token)
        budget = _budget(store, sum(int(about.get("count", 0)) for _f, about in made))
        if len(made) >= PARTS_MAX or budget <= 0:
            return None
        quads = key_quads(store, keys, budget)
    if quads is None:
        return None
    import hashlib

    ordered = sorted([list(k) for k in keys], key=lambda k: (k[0], k[1] or ""))
    name = f"{token}-{hashlib.sha256(json.dumps(ordered).encode()).hexdigest()[:16]}"
    building = Path(tempfile.mkdtemp(prefix=f"{name}.", suffix=".building", dir=root))
    try:
        index = ox.Store(str(building / "store"))
        _load(index, quads)
        index.flush()
        del index
        about = {"format": PART_FORMAT, "keys": ordered, "count": sum(map(len, quads))}
        (building / "keys.json").write_text(json.dumps(about))
        os.rename(building, root / name)
    except OSError:  # another process made it first: theirs serves
        shutil.rmtree(building, ignore_errors=True)
        if not (root / name).is_dir():
            raise
    return root / name / "store"


def _load(index, batches: list[list[tuple[str, str, str, str]]], step: int = 50_000) -> None:
    """Add the quads to an Oxigraph store, parsed (as the whole index's are: the store's
    loader would rename blank nodes) and added ``step`` at a time: the bulk loader holds what
    it is given in memory (462,000 rdf:type quads at once: 250 MB more; 50,000: 20 MB)."""
    import pyoxigraph as ox

    quads = [q for batch in batches for q in batch]
    for at in range(0, len(quads), step):
        text = "".join(f"{s} {p} {o} <{g}> .\n" for g, s, p, o in quads[at:at + step]).encode()
        index.bulk_extend(ox.parse(text, format=ox.RdfFormat.N_QUADS))


def _sweep(root: Path, token: str, parts: bool = False) -> None:
    """Remove the indexes of earlier states (and, unless ``parts``, the partial indexes of
    this one: its whole index answers every query), and builds a crash left an hour ago (best
    effort: another process may be sweeping too)."""
    try:
        for old in root.iterdir():
            kept = old.name == token or (parts and old.name.startswith(f"{token}-"))
            if not kept and (not old.name.endswith(".building") or time.time() - old.stat().st_mtime > 3600):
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

    _read_only(query)
    if not isinstance(path, Reader) and backends.is_remote(path):
        return _on_server(path, query, full_iris)
    with opened(path) as reader:
        theirs = reader.memo("prefixes", lambda: ontology_prefixes(reader.store))
        prefixes = {**theirs, **t.PREFIXES}
        graph = _graph(reader, query_keys.keys(query, prefixes))
    try:
        answer = graph.query(query, prefixes=prefixes, default_graph=[ox.NamedNode(g) for g in DEFAULT],
                             named_graphs=[ox.NamedNode(GRAPH_IRI[g]) for g in G])
    except SyntaxError as exc:
        raise _syntax_error(query, str(exc), prefixes) from None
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
                datatype = term.datatype.value if isinstance(term, ox.Literal) else None
                row[name] = (term.value, isinstance(term, ox.NamedNode), datatype)
        out.append(row)
    return _selected(names, out, full_iris, {**theirs, **_declared_in(query)})


def ontology_prefixes(store: Backend) -> dict[str, str]:
    """The prefixes the knowledge base's ontology files declare (kit: of a kitchen's file),
    never one of pmk's own names: predeclared in queries and used in tables."""
    found: dict[str, str] = {}
    for entry in store.meta("ontologies", []) or []:  # type: ignore[union-attr]
        for name, ns in sorted(dict(entry.get("prefixes") or {}).items()):
            if name not in t.PREFIXES and ns not in t.PREFIXES.values():
                found.setdefault(name, ns)
    return found


def _declared_in(query: str) -> dict[str, str]:
    return {m[0]: m[1] for m in re.findall(r"PREFIX\s+([A-Za-z][\w.-]*):\s*<([^>\s]*)>", query, re.IGNORECASE)}


_UPDATE = re.compile(r"^\s*(?:(?:PREFIX\s+[\w.-]*:\s*<[^>]*>|BASE\s*<[^>]*>|#[^\n]*)\s*)*"
                     r"(INSERT|DELETE|LOAD|CLEAR|DROP|CREATE|ADD|MOVE|COPY|WITH)\b", re.IGNORECASE)


def _read_only(query: str) -> None:
    """An update is refused by name: pmk's SPARQL answers questions, and knowledge changes
    through the commands that keep the reasoning and the situation right."""
    found = _UPDATE.match(query)
    if found:
        raise UsageError(f"pmk query sparql is read-only: it answers SELECT and ASK, not {found[1].upper()}",
                         hint="change the knowledge base with `pmk assert SCENE.yaml` (what perception saw), "
                              "`pmk retract ID`, or `pmk assert --ontology FILE` (classes, robots, regions); "
                              "docs/cli.md says how (and docs/shared-kb.md what plain SPARQL Update to a server KB does)")


def _syntax_error(query: str, message: str, prefixes: dict[str, str]) -> UsageError:
    """One short line: where the query goes wrong, the text at that place, what is wrong.
    Oxigraph's parser reports where its longest attempt stopped, often tokens before the
    mistake, and lists expected characters as Unicode ranges; rdflib's SPARQL grammar (only
    imported for a query that failed) names the first token it cannot take, so its place is used."""
    found = re.match(r"error at (\d+):(\d+): (.*)", message, re.DOTALL)
    lines = query.splitlines() or [""]
    if found and "Prefix not found" in found[3]:
        for number, text in enumerate(lines, 1):
            for used in re.finditer(r"(?<![\w<?$\"'])([A-Za-z][\w.-]*)?:[A-Za-z_]", text):
                if (used[1] or "") not in prefixes and (used[1] or "") not in _declared_in(query):
                    return UsageError(f"SPARQL syntax error at line {number}, column {used.start() + 1}: "
                                      f"undeclared prefix '{used[1] or ''}:' (at '{_token(text, used.start())}')",
                                      hint=f"declare it (PREFIX {used[1] or 'ex'}: <...>); predeclared: {', '.join(prefixes)}")
    place = _first_bad_token(query)
    if place is None and found:
        place = int(found[1]), int(found[2])
    if place is None:
        return UsageError(f"SPARQL syntax error: {message.splitlines()[0][:200]}", hint=_SPARQL_HINT)
    line, col = place
    text = lines[min(line, len(lines)) - 1]
    token = _token(text, col - 1)
    at = f"at '{token}'" if token else "at the end of the line"
    return UsageError(f"SPARQL syntax error at line {line}, column {col} ({at}): "
                      f"'{text[max(col - 31, 0):col - 1].lstrip()}' cannot go on with it", hint=_SPARQL_HINT)


def _first_bad_token(query: str) -> tuple[int, int] | None:
    try:
        from rdflib.plugins.sparql.parser import parseQuery
    except ImportError:
        return None
    try:
        parseQuery(query)
    except Exception as exc:  # noqa: BLE001 - pyparsing's ParseException, whatever it is called in this version
        line, col = getattr(exc, "lineno", None), getattr(exc, "col", None)
        return (line, col) if isinstance(line, int) and isinstance(col, int) else None
    return None


def _token(text: str, at: int) -> str:
    """The word or symbol of ``text`` that starts at ``at``."""
    rest = text[at:]
    found = re.match(r"[?$]?[\w:.-]+|<[^>\s]*>?|\S", rest)
    return found[0] if found else ""


_SPARQL_HINT = "check the query (SELECT or ASK; `pmk query sparql --help` has an example)"


def _asked(value: bool) -> Result:
    """An ASK's answer (exit 1 when false), from the embedded index or a server."""
    return Result(value, [Table(["answer"], [["true" if value else "false"]])], answer=value)


def _selected(names: list[str], rows: list[dict[str, tuple[str, bool, str | None]]], full_iris: bool,
              prefixes: dict[str, str] | None = None) -> Result:
    """A SELECT's solutions as every backend shows them: each variable bound to its value in
    JSON (IRIs in full, typed numbers and booleans as JSON's), IRIs as prefix:name in the
    table (the ontologies' and the query's own prefixes too; ``full_iris``: in full)."""
    def shown(value: str, is_iri: bool, datatype: str | None) -> str:
        return t.compact(value, prefixes) if is_iri and not full_iris else value

    table = Table(names, [[shown(*r[n]) if n in r else None for n in names] for r in rows])
    data = [{n: v[0] if v[1] else t.json_value(v[0], v[2]) for n, v in r.items()} for r in rows]
    return Result(data, [table])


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
        asked = answer["boolean"] if "boolean" in answer else bool(bindings) and bindings[0].get("__ASK_RETVAL", {}).get("value") == "1"
        return _asked(bool(asked))
    rows = [{k: (v["value"], v.get("type") == "uri", v.get("datatype")) for k, v in b.items() if k in names} for b in bindings]
    return _selected(names, rows, full_iris, _declared_in(query))


def _declared(query: str) -> str:
    """The query with the predeclared prefixes it uses and does not declare, for a server
    (which knows none of them): declared on the query's first line, so that line numbers in
    the server's errors stay the query's own."""
    own = {m.lower() for m in re.findall(r"PREFIX\s+([\w.-]*):", query, re.IGNORECASE)}
    used = [p for p in t.PREFIXES if p not in own and re.search(rf"(?<![\w<]){re.escape(p)}:", query)]
    return "".join(f"PREFIX {p}: <{t.PREFIXES[p]}> " for p in used) + query
