"""A knowledge base on a SPARQL 1.1 server (Oxigraph, Virtuoso, Fuseki, GraphDB...), shared by
robots on different machines: ``--kb http://host:port/query``.

The server holds two things:

- **the knowledge, as plain RDF**: the quads of the embedded SPARQL index (:mod:`dataset`) — the
  union graph (one value per single-valued property, implied types), each named graph
  (ontology, closure, asserted, inferred, situation, temporal) — so any SPARQL client sees
  ``?a pmk:inside ?b``, and ``pmk query sparql`` is answered by the server itself. Blank nodes
  are skolemised (``terms.GENID``) so that later writes can delete exactly what they wrote.
- **pmk's own state** in one private graph (PRIVATE): the embedded file's tables, cut into
  parts (:mod:`parts`). A command runs the embedded backend's code on an in-memory copy of
  them, so every answer is exactly the embedded KB's; the copy is kept between commands
  (:mod:`replica`), and a command fetches only the parts that changed since.

**Writes** (:meth:`RemoteStore.transaction`) never lose another writer's work. A writer takes
the lease (:mod:`lease`) before it reads, so no other writer commits under it and nothing is
redone; the body runs on the in-memory copy; at commit, what changed (the parts the write's
rows touched, and the difference of the plain RDF) goes to the server in **one** update
request, guarded by the generation triple and the writer's claim (:mod:`commit`). A write too
big for one request is staged first, under predicates of its own (STAGED_P), so that no client
ever reads a staged fact as a fact (Virtuoso's default graph is every graph).

A failed or interrupted write leaves the server's KB as it was — a commit Virtuoso applied in
part is taken back (:meth:`commit.Commit._undo`) — and nothing of pmk's own behind it (claim,
staging) unless the server refused to take that back too, which the error then says
(:meth:`RemoteStore._abandon`); the next writer drops what a crashed one staged.
"""

from __future__ import annotations

import os
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager

from pmk_cli.errors import KBDamaged, KBError
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import KBAppeared, WriteConflict
from pmk_cli.storage.remote import parts, replica
from pmk_cli.storage.remote.commit import (  # noqa: F401 (the names of the server's graphs, used from here)
    DATA,
    GENERATION,
    KB_NODE,
    LEASE,
    MANIFEST,
    PENDING,
    PRIVATE,
    STAGED,
    STAGED_P,
    STAGING,
    STATEMENT,
    STORE,
    Commit,
)
from pmk_cli.storage.remote.http import Endpoint, ServerError
from pmk_cli.storage.remote.lease import Lease, Seen, left_behind, literal
from pmk_cli.storage.sqlite import _DDL, SQLiteStore

# Triples a commit request may carry itself; a refusal lowers it for the process (Virtuoso with
# Debian's ini: ~1,400 triples per operation, SP031; docs/shared-kb.md). Staging costs the server
# two more passes over the triples (copy, drop): a first assert of 1,000 objects (377,000 quads)
# on Oxigraph took 64 s staged, 27 s in one request.
INLINE = int(os.environ.get("PMK_KB_INLINE", "500000"))
INLINE_CHARS = 64 * 1024 * 1024  # and characters
_inline_limit: dict[str, int] = {}  # server URL -> the limit learned from a refusal


class RemoteStore(Commit, SQLiteStore):
    """The knowledge base on a server, as an in-memory copy of its private graph."""

    def __init__(self, endpoint: Endpoint, writable: bool) -> None:
        conn = sqlite3.connect(":memory:", isolation_level=None)
        conn.executescript(_DDL)
        replica.prepare(conn)
        super().__init__(conn, endpoint.url, writable, lock=False)  # type: ignore[arg-type]
        self.endpoint = endpoint
        self.read_generation: str | None = None  # the server's generation this copy is of
        self.pieces: dict[str, list[str]] = {}  # part key -> its pieces' IRIs on the server
        self.lease: Lease | None = None  # held by a writer from before it reads until it closes
        self.seen = Seen()  # what the read that granted the lease saw
        self.restored = False  # the cached copy has been put in memory
        self.batch = 20000  # triples per staging request, cut while the server refuses
        self.lost: set[str] = set()  # parts the server lost that this copy holds: the next write sends them
        self.left: list[str] = []  # what of this write the server would not take back (for the error)
        self.refusal: KBError | None = None  # why
        self.refused: ServerError | None = None  # the commit request the server refused as too big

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
        """Open for writing: the lease first, then the state read under it, so that no other
        writer commits between this write's read and its commit."""
        store = cls(Endpoint.at(path), writable=True)
        try:
            store.begin_write()
            if store.read_generation is None:
                raise KBError(f"no pmk knowledge base on the SPARQL server at {store.path}",
                              hint=f"create it with `pmk assert SCENE.yaml --kb {store.path}` (or `pmk kb init --kb {store.path}`)")
            store._check_version()
        except BaseException as exc:
            store._abandon(exc)
            store.close()
            raise
        return store

    @classmethod
    @contextmanager
    def create(cls, path) -> Iterator[RemoteStore]:  # type: ignore[override]
        """A new knowledge base on the server: written by the block's transaction, guarded so
        that one made meanwhile by another process is not overwritten (KBAppeared)."""
        from pmk_cli.storage.sqlite import SCHEMA_VERSION

        store = cls(Endpoint.at(path), writable=True)
        try:
            store.begin_write()
            if store.read_generation is not None:
                raise KBAppeared(f"a knowledge base appeared on {store.path} while it was being created; nothing was changed")
            store.set_meta("schema_version", SCHEMA_VERSION)
            try:
                yield store
            except WriteConflict:
                raise KBAppeared(f"a knowledge base appeared on {store.path} while it was being created; nothing was changed") from None
        except BaseException as exc:
            store._abandon(exc)
            raise
        finally:
            store.end_write()

    def _check_version(self) -> None:
        if self.meta("schema_version") is None and self.generation() is not None:
            # made by a pmk whose first write did not send the schema version (before
            # 2026-12-23; server KBs began at schema 5): read as 5, and the next write sends it
            self.lost.add("meta/schema_version")
            return
        super()._check_version()

    def begin_write(self) -> None:
        """Take the lease and bring the copy up to the server's state (a stream of writes
        calls it before each one, :meth:`end_write` after: other writers go between)."""
        if self.lease is None:
            self.lease = Lease(self.endpoint, PRIVATE, KB_NODE, LEASE, STAGED, GENERATION)
            self.seen = self.lease.acquire()
        self._whole(self.seen.generation)
        if self.seen.generation is None:
            self.read_generation = None
            return
        if self.seen.generation == self.read_generation:
            return
        if not self.restored and replica.restore_kept(self.conn, self.endpoint.url, self.seen.generation):
            # this process's copy is of the generation the lease read: no listing needed
            self.restored, self.read_generation, self.pieces = True, self.seen.generation, replica.held(self.conn)
        elif not self.load():
            self.read_generation = None

    def end_write(self) -> None:
        if self.lease is not None:
            self.lease.release()  # a claim it could not delete expires (PMK_KB_LEASE): the next writer deletes it
            self.lease = None

    def _abandon(self, exc: BaseException) -> None:
        """A write failed: give the lease back now, and add to its error what of it the
        server kept (the claim, staging it would not let pmk delete)."""
        failed = self.lease.release() if self.lease is not None else None
        self.lease = None
        left_behind(exc, self.left + (["its lease claim"] if failed else []), self.refusal or failed)
        self.left, self.refusal = [], None

    def _whole(self, generation: str | None) -> None:
        """Refuse a KB whose last write failed part-way and could not be undone (:meth:`_undo`)."""
        if generation is not None and generation.startswith(PENDING):
            raise KBError(f"the knowledge base on {self.path} was left half-written: a write failed part-way on the server, "
                          "which kept what it had applied, and undoing it failed too",
                          hint="clear pmk's graphs on the server and import the last export (`pmk kb import BACKUP.nq "
                               f"--kb {self.path}`; docs/shared-kb.md, \"Writes lose nothing\")")

    def close(self) -> None:
        self.end_write()
        super().close()

    def exists(self) -> bool:
        return self._generation_on_server() is not None

    # ---- reading the server --------------------------------------------------------------
    def load(self, attempts: int = 5) -> bool:
        """Bring the in-memory copy to the server's state: the cached copy, then the parts
        that changed since (:mod:`replica`); False if the server has no KB. A read that
        straddles a commit is seen (a listed piece gone, or the meta's generation not the
        listing's) and read again. A part the generation's manifest names that the server
        no longer holds, or holds altered, is damage (KBDamaged), never answered around,
        unless this copy holds it as the manifest names it: then the answer is whole, and the
        next write (or `pmk kb repair`) puts it back."""
        base, changed = None, set()
        suspect: tuple[str, dict[str, str]] | None = None
        for _ in range(attempts):
            listed = replica.listing(self.endpoint, PRIVATE, DATA, KB_NODE, GENERATION, MANIFEST)
            if listed.generation is None:
                return False
            self._whole(listed.generation)
            if not self.restored:
                replica.restore(self.conn, self.endpoint.url)
                self.restored = True
                base = self.generation()
            got, bad = replica.bring_up_to(self.conn, self.endpoint, PRIVATE, DATA, listed)
            if bad:
                if listed.manifest is not None and suspect == (listed.generation, bad):
                    raise self._damaged(listed.generation, bad)  # twice the same, of one generation: not a write going on
                suspect = (listed.generation, bad)
            else:
                changed |= got
                if self.generation() == listed.generation:
                    self.read_generation = listed.generation
                    self.pieces = dict(listed.state())
                    self.lost = set(listed.lost())  # held here (else bad): sent again by the next write
                    replica.save(self.conn, self.endpoint.url, base, changed)
                    return True
            time.sleep(0.05)
        raise KBError(f"the knowledge base on {self.path} changed during every read", hint="try again when writers pause")

    def _damaged(self, generation: str, bad: dict[str, str]) -> KBDamaged:
        named = "; ".join(f"part {k} {why}" for k, why in sorted(bad.items())[:5]) + (f"; {len(bad) - 5} more" if len(bad) > 5 else "")
        detail = f"{named} in pmk's private graph (generation {generation})"
        return KBDamaged(self.path, f"damaged: {detail}", message=f"{self.path} is damaged: {detail}", hint=(
            f"nothing was read or changed. On a machine whose copy holds it (the last writer's), `pmk kb repair --kb {self.path}` "
            "puts it back; else restore a backup into an empty dataset (`pmk kb import BACKUP.nq --kb URL`). "
            "Do not export and re-import this KB: that would make the loss permanent"))

    def version(self) -> object:
        """The server's generation: changes when any process anywhere commits."""
        return self._generation_on_server()

    def integrity(self) -> str:
        return "ok"  # the copy was checked against the listing and the generation triple

    def outside(self):
        """What other clients added to or deleted from pmk's public graphs with plain SPARQL
        Update, fact by fact, at one generation (:mod:`audit`, `pmk kb check`)."""
        from pmk_cli.storage.remote.audit import audit

        return audit(self)

    def repair(self) -> tuple[list[str], dict[str, int], dict[str, int]]:
        """Put back what pmk wrote that the server lost, holding the lease: the parts of pmk's
        state that this copy holds as the generation's manifest names them (so their content
        is the committed one, by digest), by a write that changes nothing else; then the facts
        of the public graphs that another client deleted. Facts another client added are
        never deleted (they are its own). The parts put back, the facts written back per
        graph, and the facts left that pmk did not write, per graph."""
        from pmk_cli.storage.remote.audit import audit

        lost = sorted(self.lost)
        if lost:
            with self.transaction():
                pass
        found = audit(self)  # exact: no writer commits while this one holds the lease
        assert self.lease is not None and self.lease.claim is not None
        where = f"GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} \"{self.read_generation}\" }} GRAPH <{PRIVATE}> {{ {self.lease.triple()} }}"
        for g, triples in sorted(found.missing.items()):
            for at in range(0, len(triples), 20000):
                lines = " ".join(f"{s} {p} {o} ." for s, p, o in triples[at:at + 20000])
                self.endpoint.update(f"INSERT {{ GRAPH <{g}> {{ {lines} }} }} WHERE {{ {where} }}")
        return lost, {g: len(x) for g, x in found.missing.items()}, {g: len(x) for g, x in found.foreign.items()}

    # ---- writing -------------------------------------------------------------------------
    @contextmanager
    def transaction(self) -> Iterator[None]:
        try:
            self.begin_write()
        except BaseException as exc:
            self._abandon(exc)
            raise
        before = sqlite3.connect(":memory:", isolation_level=None)
        self.conn.backup(before)
        parts.track(self.conn)
        parts.clean(self.conn)
        try:
            with super().transaction():
                if "meta/schema_version" in self.lost:
                    from pmk_cli.storage.sqlite import SCHEMA_VERSION

                    self.set_meta("schema_version", SCHEMA_VERSION)
                yield
            self._push(SQLiteStore(before, self.path, writable=False, lock=False))
        except BaseException as exc:
            before.backup(self.conn)  # the copy stays the server's state (a stream writes on)
            replica.prepare(self.conn)
            self._abandon(exc)  # the next write of a stream takes the lease again
            raise
        finally:
            before.close()

    def _push(self, before: SQLiteStore) -> None:
        from pmk_cli.storage.dataset import row_quads, situation_quads, touched_difference
        from pmk_cli.storage.delta.index import difference
        from pmk_cli.storage.delta.log import Change

        token = str(self.generation())
        keys = parts.dirty(self.conn)
        if self.read_generation is None:
            # a new KB: every part is new to the server, the rows written before this
            # transaction began among them (create()'s schema version: without it, a machine
            # with another cache, or none, read "schema None")
            keys |= parts.all_keys(self.conn)
        keys |= self.lost  # parts the server lost that this copy holds: sent again
        data = parts.encoded(self.conn, keys)
        new = {k: parts.pieces(k, d) for k, d in data.items()}
        changed = {k for k in keys if [x for x, _ in new.get(k, [])] != self.pieces.get(k, [])} | (self.lost & set(new))
        state = {k: v for k, v in self.pieces.items() if k not in changed} | {k: [x for x, _ in new[k]] for k in changed if k in new}
        manifest = literal(parts.manifest(token, state))
        kept = {x for k in changed for x in state.get(k, [])}  # a piece's IRI names its content: one sent again stays
        dead = [x for k in sorted(changed) for x in self.pieces.get(k, []) if x not in kept]
        fresh = [(x, text) for k in sorted(changed) for x, text in new.get(k, [])]
        adds: dict[str, list[str]] = {PRIVATE: [f"<{x}> {DATA} \"{text}\" ." for x, text in fresh]} if fresh else {}
        dels: dict[str, list[str]] = {}
        # the plain RDF: what the dataset's quads gained and lost; from the write's logged change
        # (the file index's delta), else from what it touched (SQLiteStore.last_touched), unless
        # it touched everything (an ontology change)
        change = Change.of(self.last_write) if self.last_write is not None else None
        found = difference(before, self, change) if change is not None else None
        if found is not None:
            gone, added = found
        elif self.last_touched is not None:
            gone, added = touched_difference(before, self, *self.last_touched)
        else:
            wholes = [row_quads, *([situation_quads] if any(k.startswith("situation/") for k in changed) else [])]
            old = {q for quads in wholes for batch in quads(before) for q in batch}
            now = {q for quads in wholes for batch in quads(self) for q in batch}
            gone, added = old - now, now - old
        for graph, s, p, o in sorted(gone):
            dels.setdefault(graph, []).append(f"{t.skolem(s)} {p} {t.skolem(o)} .")
        for graph, s, p, o in sorted(added):
            adds.setdefault(graph, []).append(f"{t.skolem(s)} {p} {t.skolem(o)} .")
        assert self.lease is not None and self.lease.claim is not None
        self._sweep()
        size = sum(len(v) for v in adds.values()) + sum(len(v) for v in dels.values())
        limit = _inline_limit.get(str(self.endpoint.url), INLINE)
        won = None
        if size <= limit and sum(len(x) for v in adds.values() for x in v) < INLINE_CHARS:
            won = self._apply(lambda: self._commit_inline(token, adds, dels, dead, manifest), token,
                              lambda: self._undo_inline(adds, dels), self._finish(token, dead, manifest)[1], refused_ok=True)
            if won is None:  # refused as too big, and not applied: stage it
                assert self.refused is not None
                _inline_limit[str(self.endpoint.url)] = STATEMENT if self.refused.statement_limit else max(size // 2, 500)
        if won is None:
            won = self._staged(token, adds, dels, dead, manifest)
        if not won:
            raise WriteConflict(f"another process wrote to {self.path} first", hint="the write is redone on its state")
        self.read_generation, self.pieces, self.lost = token, state, set()
        replica.record(self.conn, self.pieces, changed)
        replica.save(self.conn, self.endpoint.url, before.generation(), changed)
