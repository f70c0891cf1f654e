"""The embedded backend: the knowledge base as one SQLite file (the default; :mod:`backends`).

SQLite gives what a knowledge base shared by perception and planners on one machine needs
without a server: atomic transactions, a bounded wait for the write lock, readers that never
see half a write, and a standard-library import of a few milliseconds. Terms are N-Triples
strings (:mod:`terms`), the graphs those of :mod:`protocol`. Episodes are a table (:mod:`episodes`).

The situation is the bulk of a big scene (n objects give O(n^2) directional facts: 290,000
for 1,000 objects), so it is not stored as rows but packed (:mod:`packed`, whose methods the
store has). The whole-graph reads (graph_rows, all_rows, count) see it as ordinary quads; the
per-node look-ups do not, as nothing per node needs the situation.
"""

from __future__ import annotations

import json
import os
import sqlite3
import uuid
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager, nullcontext
from pathlib import Path

from pmk_cli import commits
from pmk_cli.errors import Busy, EnvironmentProblem, KBDamaged, KBError, PmkError
from pmk_cli.storage.delta import log as changes
from pmk_cli.storage.episodes import EpisodeRows
from pmk_cli.storage.lock import LOCK_TIMEOUT_S, write_lock
from pmk_cli.storage.packed import PackedParts
from pmk_cli.storage.protocol import SITUATION_PARTS, SITUATION_SRC, G, KBAppeared, Row
from pmk_cli.storage.terms import SUBCLASS, TYPE

SCHEMA_VERSION = 5
READABLE_SCHEMAS = (4, 5)  # 5 adds the parts' delta rows: a schema-4 file is a schema-5 file without them


_DDL = """
CREATE TABLE quads (g INTEGER NOT NULL, s TEXT NOT NULL, p TEXT NOT NULL, o TEXT NOT NULL,
                    src TEXT NOT NULL DEFAULT '');
CREATE INDEX quads_sp ON quads (s, p);
CREATE INDEX quads_po ON quads (p, o);
CREATE INDEX quads_gsrc ON quads (g, src);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE situation (g INTEGER NOT NULL, chunk INTEGER NOT NULL, first INTEGER NOT NULL,
                        terms TEXT NOT NULL, triples BLOB NOT NULL, PRIMARY KEY (g, chunk));
CREATE TABLE episodes (id INTEGER PRIMARY KEY AUTOINCREMENT, s TEXT NOT NULL, p TEXT NOT NULL, o TEXT NOT NULL,
                       start REAL NOT NULL, "end" REAL);
CREATE INDEX episodes_open ON episodes ("end");
CREATE TABLE names (name TEXT NOT NULL, iri TEXT NOT NULL, src TEXT NOT NULL DEFAULT '',
                    PRIMARY KEY (name, iri, src));
""" + changes.DDL + ";\n"  # what each write changed (delta/log.py); older files get it at their next write


def explain(exc: Exception, path: object) -> PmkError:
    """What an SQLite error on the knowledge base at ``path`` means for the user."""
    text = str(exc).lower()
    if "readonly" in text or "read-only" in text:
        return EnvironmentProblem(f"cannot write {path}: it is read-only ({exc})",
                                  hint=f"make it and its directory writable, or write to a copy: cp {path} new.kb; --kb new.kb")
    if "disk is full" in text or "disk i/o error" in text:
        return EnvironmentProblem(f"cannot write {path}: the disk is full or failed ({exc})",
                                  hint="free space on its file system and run the command again; the knowledge base is unchanged")
    if "unable to open" in text:
        return EnvironmentProblem(f"cannot open {path} ({exc})", hint="check that it and its directory can be read and written")
    if "locked" in text or "busy" in text:
        return Busy(f"{path} is locked by another process ({exc})", hint="wait for it to finish and try again")
    try:
        with open(path, "rb") as f:  # type: ignore[arg-type]
            sqlite = f.read(16) == b"SQLite format 3\x00"
    except (OSError, TypeError):
        sqlite = False
    if sqlite and ("malformed" in text or "corrupt" in text or "not a database" in text):
        return KBDamaged(path, str(exc))
    return KBError(f"{path} is not a pmk knowledge base ({exc})", hint="pass --kb with the path of a knowledge base made by pmk")


def _check_writable(path: Path) -> None:
    """Refuse before any work when the file or its directory (where SQLite writes its journal)
    cannot be written: a clear message, not SQLite's "attempt to write a readonly database"."""
    for target, what in ((path, "it is read-only"), (path.parent, f"its directory {path.parent} is read-only")):
        if not os.access(target, os.W_OK):
            raise EnvironmentProblem(f"cannot write {path}: {what}",
                                     hint=f"make it writable (chmod u+w), or write to a copy: cp {path} new.kb; --kb new.kb")


class SQLiteStore(PackedParts, EpisodeRows):
    """One open knowledge base file (a :class:`protocol.Backend`)."""

    def __init__(self, conn: sqlite3.Connection, path: Path, writable: bool, lock: bool = True) -> None:
        self.conn = conn
        self.path = path
        self.writable = writable
        self.lock = lock  # False while it is a private temporary file being created
        self.target = path  # what messages call it (the place a new KB is being created for)
        self._touched: changes.Touched | None = None  # what the open write transaction changed
        self.last_touched: tuple[frozenset[str], frozenset[str]] | None = None
        self.last_write: changes.Touched | None = None  # the last committed write's changes, as logged
        """What the last committed write transaction changed: (subjects whose rows changed,
        terms at an end of a packed situation triple that changed), or None for everything (or
        before any write). Every dataset quad (:func:`dataset.touched_quads` of these) that
        differs between the states before and after is among them; a server backend's plain
        RDF can follow the write by ``touched_quads(before, ...)`` and ``touched_quads(after, ...)``."""
    # ---- opening ----------------------------------------------------------------------
    @classmethod
    def open_read(cls, path: Path, any_schema: bool = False) -> SQLiteStore:
        """Open for reading; ``any_schema`` (export) accepts knowledge bases of older pmk
        versions too, whose quads and meta tables have the same layout."""
        if path.is_dir():
            raise KBError(f"{path} is a directory, not a knowledge base file", hint=f"give the file: --kb {path / 'pmk.kb'}")
        if not path.is_file():
            raise KBError(f"no knowledge base at {path}",
                          hint="create it with `pmk assert SCENE.yaml` (or `pmk kb init`), "
                               "or point --kb / PMK_KB at an existing one")
        if Path(f"{path}-journal").exists():
            cls._recover(path)
        try:
            conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=LOCK_TIMEOUT_S,
                                   isolation_level=None)
            store = cls(conn, path, writable=False)
            if not any_schema:
                store._check_version()
            elif store.meta("schema_version") is None:
                raise sqlite3.DatabaseError("no schema version")
        except sqlite3.DatabaseError as exc:
            raise explain(exc, path) from None
        return store

    @staticmethod
    def _recover(path: Path) -> None:
        """A writer was killed mid-transaction and left a hot journal: a read-only connection
        cannot roll it back, so roll it back here (under the write lock), restoring the state
        before that write."""
        try:
            with write_lock(path):
                conn = sqlite3.connect(str(path), timeout=LOCK_TIMEOUT_S, isolation_level=None)
                conn.execute("SELECT COUNT(*) FROM meta").fetchone()  # any read rolls a hot journal back
                conn.close()
        except (sqlite3.DatabaseError, KBError):
            pass  # not ours to mend (or a read-only place): the open below says what is wrong

    @classmethod
    def open_write(cls, path: Path) -> SQLiteStore:
        """Open an existing knowledge base for writing."""
        store = cls.open_read(path)
        store.conn.close()
        _check_writable(path)
        conn = sqlite3.connect(str(path), timeout=LOCK_TIMEOUT_S, isolation_level=None)
        conn.execute("PRAGMA synchronous=FULL")
        return cls(conn, path, writable=True)

    @classmethod
    @contextmanager
    def create(cls, path: Path) -> Iterator[SQLiteStore]:
        """Build a new knowledge base beside ``path`` and move it into place only when the
        block succeeds: a failed first assert leaves no file behind."""
        import tempfile

        if path.is_dir():
            raise KBError(f"{path} is a directory, not a knowledge base file", hint=f"give the file: --kb {path / 'pmk.kb'}")
        try:  # its directory exists: backends.prepare_new refused a missing one before any work
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        except OSError as exc:
            raise EnvironmentProblem(f"cannot create {path}: its directory {path.parent} cannot be written ({exc.strerror})",
                                     hint="choose a writable place with --kb or PMK_KB, or make the directory writable") from None
        os.close(fd)
        conn = sqlite3.connect(tmp, isolation_level=None)
        try:
            # Nobody sees the file until it is fsynced and renamed into place below, and a failed
            # first write discards it: its commits need no syncing and its journal no file (one
            # fsync in all, not one per statement: the schema's nine were a tenth of an assert).
            conn.execute("PRAGMA synchronous=OFF")
            conn.execute("PRAGMA journal_mode=MEMORY")
            conn.executescript(f"BEGIN;{_DDL}COMMIT;")
            store = cls(conn, Path(tmp), writable=True, lock=False)
            store.target = path
            store.set_meta("schema_version", SCHEMA_VERSION)
            yield store
            conn.close()
            with open(tmp, "rb+") as handle:
                os.fsync(handle.fileno())
            if path.exists():
                raise KBAppeared(f"{path} appeared while it was being created; nothing was changed")
            with commits.committing(path):
                os.replace(tmp, path)
            store.path = path
        finally:
            try:
                conn.close()
            except sqlite3.Error:
                pass
            if os.path.exists(tmp):
                os.unlink(tmp)

    def close(self) -> None:
        self.conn.close()

    def generation(self) -> str | None:
        """The last commit's token (None before the first)."""
        value = self.meta("generation")
        return None if value is None else str(value)

    def _log(self, previous: str | None, generation: str) -> None:
        """What the committing write changed, for the SPARQL index to follow (delta/log.py)."""
        self.conn.execute(changes.DDL)
        self.conn.execute("INSERT OR REPLACE INTO changes VALUES (?, ?, ?, ?)", (generation, previous, *changes.entry(self._touched)))
        self.conn.execute("DELETE FROM changes WHERE rowid <= (SELECT MAX(rowid) FROM changes) - ?", (changes.KEEP,))

    def changes_since(self, have: set[str], generation: str) -> tuple[str, changes.Change] | None:
        """(the newest of the generations ``have`` the log leads back to from ``generation``,
        what the writes since changed), or None (see delta/log.py's ``since``)."""
        try:
            heads = self.conn.execute("SELECT generation, previous, head FROM changes").fetchall()
        except sqlite3.OperationalError:  # no log: no write of this pmk yet
            return None
        row = lambda g: self.conn.execute("SELECT head, triples FROM changes WHERE generation = ?", (g,)).fetchone()  # noqa: E731
        return changes.since(heads, row, have, generation)

    def version(self) -> object:
        """SQLite's data_version: it changes when another connection commits."""
        return self.conn.execute("PRAGMA data_version").fetchone()[0]

    def integrity(self) -> str:
        """SQLite's integrity check: 'ok' or what is damaged; KBError when it cannot even run."""
        try:
            return str(self.conn.execute("PRAGMA integrity_check").fetchone()[0])
        except sqlite3.DatabaseError as exc:
            raise KBDamaged(self.path, str(exc)) from None

    def mark_current_schema(self) -> None:
        """This file now holds what only this schema's readers understand (a packed part's delta)."""
        self.set_meta("schema_version", SCHEMA_VERSION)

    def _check_version(self) -> None:
        version = self.meta("schema_version")
        if version not in READABLE_SCHEMAS:
            raise KBError(f"{self.path} has knowledge-base schema {version!r}; this pmk reads {SCHEMA_VERSION}",
                          hint="move it to this version: `pmk kb export --kb OLD --out kb.nq && pmk kb import kb.nq --kb NEW`")

    # ---- transactions ---------------------------------------------------------------
    @contextmanager
    def transaction(self) -> Iterator[None]:
        """All or nothing: BEGIN IMMEDIATE takes the write lock up front (waiting at most
        LOCK_TIMEOUT_S), so two writers never interleave."""
        with write_lock(self.path) if self.lock else nullcontext():
            try:
                self.conn.execute("BEGIN IMMEDIATE")
            except sqlite3.OperationalError as exc:
                raise Busy(f"{self.path} is locked by another process ({exc})",
                              hint="wait for it to finish and try again") from None
            self.last_touched = self.last_write = None
            try:
                previous, self._touched = self.generation(), changes.Touched()
                if previous is None:  # the first write: everything is new, no earlier state to follow from
                    self._touched.all()
                yield
                # a token no other commit has: what was built from this state (the SPARQL
                # index) knows whether it is still current, in any process, after any restart
                generation = uuid.uuid4().hex
                self.set_meta("generation", generation)
                self._log(previous, generation)
                # an in-memory copy (a server KB's) or a file not yet in place commits nothing
                # the user sees: the commit that counts is elsewhere (RemoteStore, create)
                with commits.committing(self.target) if self.lock else nullcontext():
                    self.conn.execute("COMMIT")
                self.last_touched, self.last_write = self._touched.result(), self._touched
            except BaseException as exc:
                try:
                    self.conn.execute("ROLLBACK")
                except sqlite3.Error:
                    pass  # SQLite has rolled back already (a full disk ends the transaction)
                if isinstance(exc, sqlite3.Error):
                    self._restore_now()
                    raise explain(exc, self.target) from None
                raise
            finally:
                self._touched = None

    def _restore_now(self) -> None:
        """After a failed write (a full disk) SQLite leaves its pager in an error state and the
        file half-written beside a hot journal, for the next opener to roll back: roll it back
        now, while this writer still holds the lock, so the file is byte for byte as before."""
        if not Path(f"{self.path}-journal").exists():
            return
        self.conn.close()
        try:
            conn = sqlite3.connect(str(self.path), isolation_level=None)
            conn.execute("SELECT COUNT(*) FROM meta").fetchone()  # any read rolls a hot journal back
            conn.close()
        except sqlite3.Error:
            pass  # the next opener rolls it back (open_read's recovery)
        self.conn = sqlite3.connect(str(self.path), timeout=LOCK_TIMEOUT_S, isolation_level=None)

    @contextmanager
    def snapshot(self) -> Iterator[None]:
        """Reads that see one committed state: a deferred transaction, ended without writing.
        Inside a write transaction it is that transaction."""
        if self.conn.in_transaction:
            yield
            return
        self.conn.execute("BEGIN DEFERRED")
        try:
            yield
        finally:
            self.conn.execute("ROLLBACK")

    # ---- meta -------------------------------------------------------------------------
    def meta(self, key: str, default: object = None) -> object:
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return default if row is None else json.loads(row[0])

    def set_meta(self, key: str, value: object) -> None:
        if key == "single_valued" and self._touched is not None and value != self.meta(key):
            self._touched.all()  # which value the union graph shows may change for every subject
        self.conn.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)",
                          (key, json.dumps(value, sort_keys=True)))

    # ---- triples ----------------------------------------------------------------------
    def insert(self, rows: Iterable[Row]) -> None:
        if self._touched is not None and not self._touched.everything:
            rows = rows if isinstance(rows, list) else list(rows)
            self._touched.inserted(rows)
        self.conn.executemany("INSERT INTO quads (g, s, p, o, src) VALUES (?, ?, ?, ?, ?)", rows)

    def rows_of_sources(self, graph: G, sources: Sequence[str]) -> dict[str, set[tuple[str, str, str]]]:
        """src -> the (s, p, o) of the rows of ``graph`` it wrote, for those of ``sources`` that have any."""
        out: dict[str, set[tuple[str, str, str]]] = {}
        for chunk in _chunks(list(sources), 500):
            marks = ",".join("?" * len(chunk))
            for s, p, o, src in self.conn.execute(f"SELECT s, p, o, src FROM quads WHERE g = ? AND src IN ({marks})", (int(graph), *chunk)):
                out.setdefault(src, set()).add((s, p, o))
        return out

    def delete_src(self, graph: G, sources: Sequence[str]) -> None:
        for chunk in _chunks(list(sources), 500):
            marks = ",".join("?" * len(chunk))
            if self._touched is not None and not self._touched.everything:
                gone = self.conn.execute(f"SELECT s, p, o FROM quads WHERE g = ? AND src IN ({marks})",
                                         (int(graph), *chunk)).fetchall()
                if any(p == SUBCLASS for _s, p, _o in gone):
                    self._touched.all()
                self._touched.keys(graph, gone)
            self.conn.execute(f"DELETE FROM quads WHERE g = ? AND src IN ({marks})", (int(graph), *chunk))

    def clear(self, graph: G) -> None:
        if self._touched is not None:
            self._touched.all()
        self.conn.execute("DELETE FROM quads WHERE g = ?", (int(graph),))

    def rows_for_subjects(self, subjects: Sequence[str], graphs: Sequence[G] | None = None) -> list[tuple[int, str, str, str]]:
        """Every (g, s, p, o) whose subject is one of ``subjects`` (in one of ``graphs``, if given)."""
        return [(g, s, p, o) for g, s, p, o, _src in self.quads_for_subjects(subjects, graphs)]

    def quads_for_subjects(self, subjects: Sequence[str], graphs: Sequence[G] | None = None) -> list[tuple[int, str, str, str, str]]:
        """Every (g, s, p, o, src) whose subject is one of ``subjects`` (in one of ``graphs``, if
        given: the rows of the others are never made into tuples): one query per 500."""
        out: list[tuple[int, str, str, str, str]] = []
        only = f" AND g IN ({','.join(str(int(g)) for g in graphs)})" if graphs is not None else ""
        for chunk in _chunks(list(subjects), 500):
            marks = ",".join("?" * len(chunk))
            out.extend(self.conn.execute(
                f"SELECT g, s, p, o, src FROM quads WHERE s IN ({marks}){only}", chunk).fetchall())
        return out

    def objects_src(self, s: str, p: str) -> list[tuple[int, str, str]]:
        return self.conn.execute("SELECT g, src, o FROM quads WHERE s = ? AND p = ?", (s, p)).fetchall()

    def subjects_src(self, p: str, o: str) -> list[tuple[int, str, str]]:
        return self.conn.execute("SELECT g, src, s FROM quads WHERE p = ? AND o = ?", (p, o)).fetchall()

    def predicate_rows(self, predicates: Sequence[str], pairs: Mapping[str, Collection[str]] | None = None, count: bool = False):
        """(g, s, p, o) of the rows whose predicate is one of ``predicates``, or a key of ``pairs`` and their object one
        of its values (index searches); with ``count``, how many, counted in the (p, o) index."""
        wheres = [(f"p IN ({','.join('?' * len(predicates))})", list(predicates))] if predicates else []
        wheres += [(f"p = ? AND o IN ({','.join('?' * len(c))})", [p, *c])
                   for p, objects in sorted((pairs or {}).items()) for c in _chunks(sorted(objects), 500)]
        found = [self.conn.execute(f"SELECT {'COUNT(*)' if count else 'g, s, p, o'} FROM quads WHERE {w}", a).fetchall() for w, a in wheres]
        return sum(f[0][0] for f in found) if count else [r for f in found for r in f]

    def quads(self, graphs: Sequence[G], skip_src: str | None = None) -> Iterator[Row]:
        marks = ",".join("?" * len(graphs))
        skip = "" if skip_src is None else " AND src != ?"
        yield from self.conn.execute(f"SELECT g, s, p, o, src FROM quads WHERE g IN ({marks}){skip} ORDER BY g, src, s, p, o",
                                     [*(int(g) for g in graphs), *([] if skip_src is None else [skip_src])])

    def subjects_with(self, p: str) -> list[tuple[int, str]]:
        return self.conn.execute("SELECT g, s FROM quads WHERE p = ?", (p,)).fetchall()

    def objects(self, s: str, p: str) -> list[tuple[int, str]]:
        return self.conn.execute("SELECT g, o FROM quads WHERE s = ? AND p = ?", (s, p)).fetchall()

    def objects_many(self, subjects: Sequence[str], p: str) -> dict[str, list[tuple[int, str]]]:
        """:meth:`objects` of many subjects, one query per 500: s -> [(g, o)] (only those with any)."""
        out: dict[str, list[tuple[int, str]]] = {}
        for chunk in _chunks(sorted(set(subjects)), 500):
            marks = ",".join("?" * len(chunk))
            for s, g, o in self.conn.execute(f"SELECT s, g, o FROM quads WHERE p = ? AND s IN ({marks})", (p, *chunk)):
                out.setdefault(s, []).append((g, o))
        return out

    def subjects(self, p: str, o: str) -> list[tuple[int, str]]:
        """(g, s) of the rows s p o. For rdf:type, the members of o's subclasses too: a scene
        individual's implied types are not stored, only its most specific ones."""
        if p == TYPE:
            return self.conn.execute(  # two index searches, not a scan of every type row
                "SELECT g, s FROM quads WHERE p = ? AND o = ? UNION ALL "
                "SELECT q.g, q.s FROM (SELECT s AS c FROM quads WHERE p = ? AND o = ?) AS sub "
                "JOIN quads AS q ON q.p = ? AND q.o = sub.c WHERE sub.c != ?",
                (p, o, SUBCLASS, o, p, o)).fetchall()
        return self.conn.execute("SELECT g, s FROM quads WHERE p = ? AND o = ?", (p, o)).fetchall()

    def supers(self, classes: Iterable[str]) -> set[str]:
        """Every superclass of ``classes`` (the closure is transitive)."""
        out: set[str] = set()
        for chunk in _chunks(sorted(set(classes)), 500):
            marks = ",".join("?" * len(chunk))
            out.update(r[0] for r in self.conn.execute(f"SELECT o FROM quads WHERE p = ? AND s IN ({marks})", (SUBCLASS, *chunk)))
        return out

    def graph_rows(self, graph: G) -> list[tuple[str, str, str, str]]:
        rows = self.conn.execute("SELECT s, p, o, src FROM quads WHERE g = ?", (int(graph),)).fetchall()
        if graph in SITUATION_PARTS:
            rows.extend((s, p, o, SITUATION_SRC) for s, p, o in self.situation_triples(graph))
        return rows

    def all_rows(self) -> Iterator[tuple[int, str, str, str]]:
        yield from self.conn.execute("SELECT g, s, p, o FROM quads")
        for g in SITUATION_PARTS:
            yield from ((int(g), s, p, o) for s, p, o in self.situation_triples(g))
        yield from ((int(G.TEMPORAL), s, p, o) for s, p, o in self.episode_triples())

    def add_names(self, rows: Iterable[tuple[str, str, str]]) -> None:
        self.conn.executemany("INSERT OR IGNORE INTO names (name, iri, src) VALUES (?, ?, ?)", rows)

    def delete_names(self, sources: Sequence[str]) -> None:
        for chunk in _chunks(list(sources), 500):
            self.conn.execute(f"DELETE FROM names WHERE src IN ({','.join('?' * len(chunk))})", chunk)

    def lookup(self, name: str) -> list[str]:
        return sorted({r[0] for r in self.conn.execute("SELECT iri FROM names WHERE name = ?", (name,))})

    def lookup_nocase(self, name: str) -> list[str]:
        # a scan of the names, on a miss only: cheaper than a second index every write maintains
        return sorted({r[0] for r in self.conn.execute("SELECT iri FROM names WHERE lower(name) = lower(?)", (name,))})

    def lookup_many(self, names: Sequence[str]) -> dict[str, list[str]]:
        """:meth:`lookup` for many names in a few queries; names nothing is known by are absent."""
        found: dict[str, set[str]] = {}
        for chunk in _chunks(sorted(set(names)), 500):
            marks = ",".join("?" * len(chunk))
            for name, iri in self.conn.execute(f"SELECT name, iri FROM names WHERE name IN ({marks})", chunk):
                found.setdefault(name, set()).add(iri)
        return {name: sorted(iris) for name, iris in found.items()}

    def count(self, graph: G | None = None) -> int:
        if graph is None:
            rows = self.conn.execute("SELECT COUNT(*) FROM quads").fetchone()[0]
        else:
            rows = self.conn.execute("SELECT COUNT(*) FROM quads WHERE g = ?", (int(graph),)).fetchone()[0]
        packed = sum(self.part_count(g) for g in SITUATION_PARTS if graph in (None, g))
        episodes = 0
        if graph in (None, G.TEMPORAL):
            episodes = sum(5 + (e is not None) for e in (r[0] for r in self.conn.execute('SELECT "end" FROM episodes')))
        return rows + packed + episodes

    def sources(self, graph: G) -> list[str]:
        return [r[0] for r in self.conn.execute(
            "SELECT DISTINCT src FROM quads WHERE g = ? ORDER BY src", (int(graph),))]


def _chunks(items: list[str], size: int) -> Iterator[list[str]]:
    for start in range(0, len(items), size):
        yield items[start:start + size]
