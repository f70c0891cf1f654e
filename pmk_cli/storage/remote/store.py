"""A knowledge base on a SPARQL 1.1 server (Oxigraph, Virtuoso, Fuseki, GraphDB...), shared by
robots on different machines: ``--kb http://host:port/query``.

The server holds two things:

- **the knowledge, as plain RDF**: the quads of the embedded SPARQL index (:mod:`sparql`) — the
  union graph (one value per single-valued property, implied types), each named graph
  (ontology, closure, asserted, inferred, situation, temporal) — so any SPARQL client sees
  ``?a pmk:inside ?b``, and ``pmk query sparql`` is answered by the server itself. Blank nodes
  are skolemised (``GENID``) so that later writes can delete exactly what they wrote.
- **pmk's own state** in one private graph (PRIVATE): the embedded file's tables, cut into
  parts (the quads of one bucket of sources, one meta key, one situation chunk...), each a
  compressed JSON literal in pieces. A command loads them into an in-memory SQLite database
  and runs the embedded backend's code on it, so every answer is exactly the embedded KB's.

**Writes** (:meth:`RemoteStore.transaction`) never lose another writer's work. The body runs on
the in-memory copy; at commit, what changed (parts, and the difference of the plain RDF) is
uploaded into staging graphs in batches a server accepts, then one update request applies it,
guarded by the generation triple: the request swaps the generation this write read for a new
one, and every later operation of the request applies only where the new one holds. If another
writer committed first, nothing is applied, the staging is dropped and :class:`WriteConflict`
asks the caller to re-read and redo the write (:func:`backends.retrying`). A failed or
interrupted write leaves the server's KB as it was (staging left by a crash is swept after an hour).
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import random
import socket
import sqlite3
import time
import urllib.parse
import zlib
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

from pmk_cli import commits
from pmk_cli.errors import Busy, KBError
from pmk_cli.storage.lock import LOCK_TIMEOUT_S
from pmk_cli.storage.protocol import KBAppeared, WriteConflict
from pmk_cli.storage.remote.http import Endpoint
from pmk_cli.storage.sqlite import _DDL, SQLiteStore

STORE = "https://w3id.org/pmk/store#"
PRIVATE = "https://w3id.org/pmk/graph/pmk-private"
STAGING = "https://w3id.org/pmk/graph/staging/"
GENID = "https://w3id.org/pmk/.well-known/genid/"
PART = "https://w3id.org/pmk/store/part/"
KB_NODE, GENERATION, DATA, STAGED, LEASE = (f"<{STORE}{x}>" for x in ("kb", "generation", "data", "staging", "lease"))
LEASE_S = float(os.environ.get("PMK_KB_LEASE", "300"))  # a writer that holds the lease longer is taken as dead
PIECE = 256 * 1024  # characters of one literal (Virtuoso refuses requests over 10 MB)
STALE_S = 3600

# What a part is: the rows of one table that share a key (a bucket of sources, one meta key...),
# so that a write re-sends only the parts it changed.
_TABLES = {
    "quads": ("SELECT g, s, p, o, src FROM quads", lambda r: str(zlib.crc32(r[4].encode()) % 128)),
    "names": ("SELECT name, iri, src FROM names", lambda r: str(zlib.crc32(r[2].encode()) % 32)),
    "meta": ("SELECT key, value FROM meta", lambda r: urllib.parse.quote(r[0], safe="")),
    "situation": ("SELECT g, chunk, first, terms, triples FROM situation", lambda r: f"{r[0]}.{r[1]}"),
    "episodes": ('SELECT id, s, p, o, start, "end" FROM episodes', lambda r: str(r[0] // 1024)),
}


class RemoteStore(SQLiteStore):
    """The knowledge base on a server, as an in-memory copy of its private graph."""

    def __init__(self, endpoint: Endpoint, writable: bool) -> None:
        conn = sqlite3.connect(":memory:", isolation_level=None)
        conn.executescript(_DDL)
        super().__init__(conn, endpoint.url, writable, lock=False)  # type: ignore[arg-type]
        self.endpoint = endpoint
        self.read_generation: str | None = None  # the server's generation this copy is of
        self.parts: dict[str, str] = {}  # part key -> its encoded data, as loaded
        self.pieces: dict[str, list[str]] = {}  # part key -> its pieces' IRIs on the server
        self.batch = 20000  # triples per staging request, halved while the server refuses

    # ---- opening -------------------------------------------------------------------------
    @classmethod
    def open_read(cls, path, any_schema: bool = False) -> RemoteStore:  # type: ignore[override]
        store = cls(Endpoint.at(path), writable=False)
        if not store.load():
            raise KBError(f"no pmk knowledge base on the SPARQL server at {store.path}",
                          hint=f"create it with `pmk assert SCENE.yaml --kb {store.path}` (or `pmk kb init --kb {store.path}`)")
        if not any_schema:
            store._check_version()
        return store

    @classmethod
    def open_write(cls, path) -> RemoteStore:  # type: ignore[override]
        store = cls.open_read(path)
        store.writable = True
        return store

    @classmethod
    @contextmanager
    def create(cls, path) -> Iterator[RemoteStore]:  # type: ignore[override]
        """A new knowledge base on the server: written by the block's transaction, guarded so
        that one made meanwhile by another process is not overwritten (KBAppeared)."""
        from pmk_cli.storage.sqlite import SCHEMA_VERSION

        store = cls(Endpoint.at(path), writable=True)
        if store.load():
            raise KBAppeared(f"a knowledge base appeared on {store.path} while it was being created; nothing was changed")
        store.set_meta("schema_version", SCHEMA_VERSION)
        try:
            yield store
        except WriteConflict:
            raise KBAppeared(f"a knowledge base appeared on {store.path} while it was being created; nothing was changed") from None

    def exists(self) -> bool:
        return self._generation_on_server() is not None

    # ---- reading the server --------------------------------------------------------------
    def load(self, attempts: int = 5) -> bool:
        """Fill the in-memory copy from the private graph; False if the server has no KB. A
        read that straddles a commit is seen (the meta's generation is not the triple's) and
        read again."""
        for _ in range(attempts):
            rows = self.endpoint.rows(f"SELECT ?x ?d ?gen WHERE {{ GRAPH <{PRIVATE}> {{ "
                                      f"{{ ?x {DATA} ?d }} UNION {{ {KB_NODE} {GENERATION} ?gen }} }} }}")
            generation = next((r["gen"] for r in rows if "gen" in r), None)
            if generation is None:
                return False
            pieces: dict[str, list[tuple[int, str, str]]] = {}
            for r in rows:
                if "x" in r and r["x"].startswith(PART):
                    key, index, _digest = r["x"][len(PART):].rsplit("/", 2)
                    k, n = index.split(".")
                    pieces.setdefault(key, []).append((int(k), r["x"], r["d"]))
            parts = {key: "".join(d for _, _, d in sorted(got)) for key, got in pieces.items()}
            self.conn.executescript("".join(f"DELETE FROM {t};" for t in _TABLES))
            for key, data in parts.items():
                table = key.split("/", 1)[0]
                rows_of = _decode(data)
                if rows_of:
                    marks = ",".join("?" * len(rows_of[0]))
                    self.conn.executemany(f"INSERT INTO {table} VALUES ({marks})", rows_of)
            if self.generation() == generation:
                self.read_generation = generation
                self.parts = parts
                self.pieces = {key: [x for _, x, _ in got] for key, got in pieces.items()}
                return True
            time.sleep(0.05)
        raise KBError(f"the knowledge base on {self.path} changed during every read", hint="try again when writers pause")

    def _generation_on_server(self) -> str | None:
        rows = self.endpoint.rows(f"SELECT ?gen WHERE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} ?gen }} }}")
        return rows[0]["gen"] if rows else None

    def version(self) -> object:
        """The server's generation: changes when any process anywhere commits."""
        return self._generation_on_server()

    def integrity(self) -> str:
        return "ok"  # the copy was loaded whole and checked against the generation triple

    # ---- writing -------------------------------------------------------------------------
    @contextmanager
    def transaction(self) -> Iterator[None]:
        before = sqlite3.connect(":memory:", isolation_level=None)
        self.conn.backup(before)
        try:
            with super().transaction():
                yield
            self._push(SQLiteStore(before, self.path, writable=False, lock=False))
        finally:
            before.close()

    def _push(self, before: SQLiteStore) -> None:
        from pmk_cli.storage.dataset import row_quads, situation_quads

        token = self.generation()
        parts = _parts(self.conn)
        changed = {k for k, v in parts.items() if self.parts.get(k) != v}
        gone = set(self.parts) - set(parts)
        adds: dict[str, list[str]] = {}
        dels: dict[str, list[str]] = {}
        # pmk's own state: the pieces of every changed part
        dead = [x for k in changed | gone for x in self.pieces.get(k, [])]
        fresh = [(_piece_iri(k, i, n, piece), piece) for k in sorted(changed) for i, n, piece in _pieces(parts[k])]
        adds[PRIVATE] = [f"<{x}> {DATA} \"{piece}\" ." for x, piece in fresh]
        # the plain RDF: what the index's quads gained and lost
        diffs = [row_quads]
        if any(k.startswith("situation/") for k in changed | gone):
            diffs.append(situation_quads)
        for quads in diffs:
            old = {q for batch in quads(before) for q in batch}
            new = {q for batch in quads(self) for q in batch}
            for graph, s, p, o in sorted(old - new):
                dels.setdefault(graph, []).append(f"{_skolem(s)} {p} {_skolem(o)} .")
            for graph, s, p, o in sorted(new - old):
                adds.setdefault(graph, []).append(f"{_skolem(s)} {p} {_skolem(o)} .")
        stage = f"{STAGING}{token}/"
        targets = sorted(set(adds) | set(dels))
        slot = {g: i for i, g in enumerate(targets)}
        staged = {f"{stage}add/{slot[g]}": lines for g, lines in adds.items() if lines}
        staged |= {f"{stage}del/{slot[g]}": lines for g, lines in dels.items() if lines}
        if dead:
            staged[f"{stage}dead"] = [f"<{x}> {DATA} \"\" ." for x in dead]
        with self._lease(token):
            if self._generation_on_server() != self.read_generation:
                raise WriteConflict(f"another process wrote to {self.path} first", hint="the write is redone on its state")
            self._sweep()
            self.endpoint.update(f"INSERT DATA {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} \"{token} {time.time():.0f}\" }} }}")
            try:
                self._upload(staged)
                won = self._apply(self._commit(token, stage, targets, adds, dels, bool(dead)), token)
            finally:
                self._drop_staging(token, list(staged))
        if not won:
            raise WriteConflict(f"another process wrote to {self.path} first", hint="the write is redone on its state")
        self.read_generation, self.parts = token, parts
        self.pieces = {k: v for k, v in self.pieces.items() if k not in changed | gone}
        for key in changed:
            self.pieces[key] = [x for x, p in fresh if x.startswith(f"{PART}{key}/")]

    def _apply(self, request: str, token: str) -> bool:
        """Send the one request that commits; True when this write's generation is the
        server's after it. From the moment it is sent until the server's generation is read
        back, the outcome is unknown to this process (:mod:`commits`); a request cut off on
        the way (the connection dropped, a timeout) is settled by reading the generation, so
        an error is never reported for a write that was applied, nor success for one that was not."""
        commits.record(self.path, commits.Outcome.unknown)
        try:
            self.endpoint.update(request)
        except KBError as exc:
            try:
                now = self._generation_on_server()
            except KBError:
                raise KBError(f"{exc.message}; the write was being committed, and whether the server applied it is unknown",
                              hint=f"when the server answers again, `pmk list objects --kb {self.path}` shows whether it did; "
                                   "asserting the same input again is safe either way") from None
            if now != token:
                commits.record(self.path, None)
                raise
        won = self._generation_on_server() == token
        commits.record(self.path, commits.Outcome.committed if won else None)
        return won

    @contextmanager
    def _lease(self, token: str) -> Iterator[None]:
        """One writer at a time, by a lease triple. A conditional DELETE/INSERT alone does not
        serialise writers: servers such as Oxigraph run concurrent updates on snapshots, and
        both see, delete and replace the same generation. Inserts are never lost, though, and
        a read after a commit sees it: each writer inserts its claim, then reads every claim;
        one that sees another's withdraws and retries after a random pause, so at most one
        holds the lease. Claims older than LEASE_S are of writers that died and are ignored."""
        claim = f"{token} {time.time():.3f} {socket.gethostname()}:{os.getpid()}"
        mine = f"GRAPH <{PRIVATE}> {{ {KB_NODE} {LEASE} {_literal(claim)} }}"
        deadline, pause = time.monotonic() + LOCK_TIMEOUT_S, 0.02
        while True:
            self.endpoint.update(f"INSERT DATA {{ {mine} }}")
            held = self.endpoint.rows(f"SELECT ?c WHERE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {LEASE} ?c }} }}")
            others = [r["c"] for r in held if r["c"] != claim]
            live = [c for c in others if time.time() - float(c.split(" ")[1]) < LEASE_S]
            dead = [c for c in others if c not in live]
            if dead:
                self.endpoint.update(f"DELETE DATA {{ GRAPH <{PRIVATE}> {{ {' '.join(f'{KB_NODE} {LEASE} {_literal(c)} .' for c in dead)} }} }}")
            if not live:
                break
            self.endpoint.update(f"DELETE DATA {{ {mine} }}")
            if time.monotonic() > deadline:
                holder = live[0].split(" ", 2)[2]
                raise Busy(f"{self.path} is being written by {holder} (waited {LOCK_TIMEOUT_S:g} s)",
                              hint="wait for it to finish and try again (PMK_LOCK_TIMEOUT sets the wait)")
            time.sleep(random.uniform(0, pause))
            pause = min(pause * 2, 1.0)
        try:
            yield
        finally:
            try:
                self.endpoint.update(f"DELETE DATA {{ {mine} }}")
            except KBError:
                pass  # it expires

    def _commit(self, token: str, stage: str, targets: list[str], adds: dict, dels: dict, dead: bool) -> str:
        """The one request that applies a staged write, or nothing if another writer's
        generation replaced the one this write read."""
        ours = f"GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} \"{token}\" }}"
        if self.read_generation is None:
            ops = [f"INSERT {{ {ours} }} WHERE {{ FILTER NOT EXISTS {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} ?any }} }} }}"]
        else:
            read = f"GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} \"{self.read_generation}\" }}"
            ops = [f"DELETE {{ {read} }} INSERT {{ {ours} }} WHERE {{ {read} }}"]
        if dead:
            ops.append(f"DELETE {{ GRAPH <{PRIVATE}> {{ ?x ?p ?o }} }} WHERE {{ {ours} GRAPH <{stage}dead> {{ ?x {DATA} ?d }} "
                       f"GRAPH <{PRIVATE}> {{ ?x ?p ?o }} }}")
        for i, graph in enumerate(targets):
            if dels.get(graph):
                ops.append(f"DELETE {{ GRAPH <{graph}> {{ ?s ?p ?o }} }} WHERE {{ {ours} GRAPH <{stage}del/{i}> {{ ?s ?p ?o }} }}")
        for i, graph in enumerate(targets):
            if adds.get(graph):
                ops.append(f"INSERT {{ GRAPH <{graph}> {{ ?s ?p ?o }} }} WHERE {{ {ours} GRAPH <{stage}add/{i}> {{ ?s ?p ?o }} }}")
        return " ;\n".join(ops)

    def _upload(self, staged: dict[str, list[str]]) -> None:
        """INSERT DATA into the staging graphs, in requests the server accepts: the batch is
        halved while the server refuses one as too big (Virtuoso: ~1,200 triples, 10 MB)."""
        queue = [(graph, lines[at:at + 1000]) for graph, lines in staged.items() for at in range(0, len(lines), 1000)]
        at = 0
        while at < len(queue):
            size, request, count = 0, [], 0
            while at < len(queue) and (not request or (count + len(queue[at][1]) <= self.batch and size < 2_000_000)):
                graph, lines = queue[at]
                text = "\n".join(lines)
                request.append(f"GRAPH <{graph}> {{ {text} }}")
                size += len(text)
                count += len(lines)
                at += 1
            try:
                self.endpoint.update("INSERT DATA { " + "\n".join(request) + " }")
            except KBError:
                if self.batch <= 1000:
                    raise
                self.batch //= 4
                at -= len(request)

    def _drop_staging(self, token: str, graphs: list[str]) -> None:
        ops = [f"DROP SILENT GRAPH <{g}>" for g in graphs]
        ops.append(f"DELETE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} ?t }} }} WHERE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} ?t "
               f"FILTER(STRSTARTS(?t, \"{token} \")) }} }}")
        try:
            self.endpoint.update(" ;\n".join(ops))
        except KBError:
            pass  # swept by a later write

    def _sweep(self) -> None:
        """Drop the staging a crashed writer left more than an hour ago."""
        rows = self.endpoint.rows(f"SELECT ?t WHERE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} ?t }} }}")
        for r in rows:
            token, _, stamp = r["t"].partition(" ")
            if stamp.isdigit() and time.time() - int(stamp) > STALE_S:
                graphs = [r2["g"] for r2 in self.endpoint.rows(
                    f"SELECT DISTINCT ?g WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(STRSTARTS(STR(?g), \"{STAGING}{token}/\")) }}")]
                self._drop_staging(token, graphs)


# ---- parts: the tables as compressed JSON -------------------------------------------------
def _parts(conn: sqlite3.Connection) -> dict[str, str]:
    grouped: dict[str, list] = {}
    for table, (select, key) in _TABLES.items():
        for row in conn.execute(select):
            grouped.setdefault(f"{table}/{key(row)}", []).append(row)
    return {k: _encode(sorted(rows, key=_order)) for k, rows in grouped.items()}


def _order(row: tuple) -> tuple:
    return tuple("" if v is None else v for v in row)


def _encode(rows: list[tuple]) -> str:
    plain = [[{"b": base64.b64encode(v).decode()} if isinstance(v, bytes) else v for v in row] for row in rows]
    return base64.b64encode(zlib.compress(json.dumps(plain, separators=(",", ":")).encode(), 1)).decode()


def _decode(data: str) -> list[tuple]:
    rows = json.loads(zlib.decompress(base64.b64decode(data)))
    return [tuple(base64.b64decode(v["b"]) if isinstance(v, dict) else v for v in row) for row in rows]


def _pieces(data: str) -> Iterable[tuple[int, int, str]]:
    n = max(1, -(-len(data) // PIECE))
    return [(i, n, data[i * PIECE:(i + 1) * PIECE]) for i in range(n)]


def _piece_iri(key: str, i: int, n: int, piece: str) -> str:
    return f"{PART}{key}/{i}.{n}/{hashlib.sha1(piece.encode()).hexdigest()[:16]}"


def _skolem(term: str) -> str:
    """A blank node as an IRI (RDF 1.1's skolem IRIs): written in several requests, it stays
    one node, and a later write can delete it."""
    return f"<{GENID}{term[2:]}>" if term.startswith("_:") else term


def _literal(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
