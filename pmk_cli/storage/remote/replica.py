"""A local copy of a server KB's private state, kept between commands in the cache
(``~/.cache/pmk/servers/<digest of the URL>.kb``), so that a command fetches only the parts
that changed since the copy was made (:mod:`parts`: a piece's IRI names its content).

A command reads one listing (the piece IRIs and the generation, a few kB), copies the cache
into memory, fetches the pieces it lacks, and puts them in place; it never trusts the copy
beyond the listing: parts are replaced by what the listing names, and the meta's generation
must be the listing's. The cache holds only states the server committed (saved after a
verified read or a successful write); a damaged or unreadable cache is rebuilt from the server.
"""

from __future__ import annotations

import hashlib
import os
import sqlite3
from pathlib import Path
from typing import NamedTuple

from pmk_cli.storage.remote import parts
from pmk_cli.storage.remote.http import Endpoint

PIECES = "CREATE TABLE IF NOT EXISTS replica_pieces (key TEXT PRIMARY KEY, iris TEXT NOT NULL)"
FETCH = 100  # pieces per request (each up to 256 kB)
FLUSH_S = 2.0  # a process writes its copy to the cache file at most this often, and when it exits


# plain classes, not dataclasses: making the two was 1 ms of every read's start
class _Kept:
    """A process's own copy of the last state it verified, ahead of the cache file: a stream
    of writes (`assert --follow`, `pmk serve`) reopens the KB for each write, and reading the
    file back and saving it each time was 50-60 ms of a 300 ms write at 1,000 objects."""

    def __init__(self, conn: sqlite3.Connection, base: str | None, pending: set[str], flushed: float) -> None:
        self.conn = conn
        self.base = base  # the generation the cache file held when the pending keys began
        self.pending = pending  # parts changed since the file was last written (base None: write it whole)
        self.flushed = flushed  # time.monotonic() of the last write of the file


_kept: dict[Path, _Kept] = {}


class Listing(NamedTuple):
    generation: str | None
    pieces: dict[str, list[str]]  # part key -> its pieces' IRIs, in order, as the server holds them
    # part key -> its pieces' IRIs as the writer of this generation committed them; None when
    # the KB has no manifest of this generation (written by a pmk before manifests)
    manifest: dict[str, list[str]] | None = None

    def lost(self) -> dict[str, list[str]]:
        """The parts whose pieces the manifest names and the server no longer holds."""
        if self.manifest is None:
            return {}
        return {k: iris for k, iris in self.manifest.items() if self.pieces.get(k) != iris}

    def state(self) -> dict[str, list[str]]:
        """The pieces of the committed state: the manifest's, else what is listed."""
        return self.manifest if self.manifest is not None else self.pieces


def listing(endpoint: Endpoint, private: str, data: str, kb: str, generation: str, manifest: str) -> Listing:
    rows = endpoint.rows(f"SELECT ?x ?gen ?man WHERE {{ GRAPH <{private}> {{ {{ ?x {data} ?d }} UNION {{ {kb} {generation} ?gen }} "
                         f"UNION {{ {kb} {manifest} ?man }} }} }}")
    found = next((r["gen"] for r in rows if "gen" in r), None)
    grouped: dict[str, list[tuple[int, str]]] = {}
    for r in rows:
        if "x" in r and r["x"].startswith(parts.PART):
            key, index = parts.key_of_piece(r["x"])
            grouped.setdefault(key, []).append((index, r["x"]))
    written = [r["man"] for r in rows if "man" in r]
    return Listing(found, {k: [x for _, x in sorted(v)] for k, v in grouped.items()},
                   parts.read_manifest(written, found, endpoint.url) if found is not None else None)


def cache_file(url: str) -> Path | None:
    """Where the copy of ``url``'s KB is kept; None when PMK_KB_REPLICA=off (every command then
    loads the whole state)."""
    if os.environ.get("PMK_KB_REPLICA", "").lower() in ("off", "0", "no"):
        return None
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "pmk" / "servers"
    return root / f"{hashlib.sha1(str(url).encode()).hexdigest()[:20]}.kb"


def prepare(conn: sqlite3.Connection) -> None:
    parts.register(conn)
    conn.execute(PIECES)


def held(conn: sqlite3.Connection) -> dict[str, list[str]]:
    import json

    return {k: json.loads(v) for k, v in conn.execute("SELECT key, iris FROM replica_pieces")}


def restore(conn: sqlite3.Connection, url: str) -> None:
    """Fill the in-memory ``conn`` with the cached copy, if there is a readable one (this
    process's own, else the cache file)."""
    where = cache_file(url)
    if where is not None and where in _kept:
        _kept[where].conn.backup(conn)
        prepare(conn)
        return
    if where is None or not where.is_file():
        return
    try:
        cached = sqlite3.connect(f"file:{where}?mode=ro", uri=True, timeout=2)
        try:
            cached.backup(conn)
        finally:
            cached.close()
        prepare(conn)
        conn.execute("SELECT COUNT(*) FROM replica_pieces").fetchone()
    except sqlite3.Error:  # damaged, or written by something else: start from nothing
        _forget(where)
        for table in parts.TABLES:
            conn.execute(f"DELETE FROM {table}")
        conn.execute("DELETE FROM replica_pieces")


def restore_kept(conn: sqlite3.Connection, url: str, generation: str) -> bool:
    """Fill ``conn`` with this process's own copy if it is of ``generation``."""
    where = cache_file(url)
    kept = _kept.get(where) if where is not None else None
    if kept is None or _generation(kept.conn) != generation:
        return False
    kept.conn.backup(conn)
    prepare(conn)
    return True


def bring_up_to(conn: sqlite3.Connection, endpoint: Endpoint, private: str, data: str,
                listed: Listing) -> tuple[set[str], dict[str, str]]:
    """Make ``conn`` hold the listed state: fetch the pieces of every part whose IRIs changed,
    replace those parts, drop the parts the state no longer has. The keys changed, and the
    parts that could not be had, each with why (a piece gone: a write replaced it meanwhile,
    or another client deleted it; a piece whose text is not its IRI's digest): then ``conn``
    is left as it was."""
    import json

    state = listed.state()
    have = held(conn)
    changed = {k for k, iris in state.items() if have.get(k) != iris}
    gone = set(have) - set(state)
    wanted = [x for k in sorted(changed) for x in state[k]]
    texts: dict[str, str] = {}
    for at in range(0, len(wanted), FETCH):
        batch = wanted[at:at + FETCH]
        values = " ".join(f"<{x}>" for x in batch)
        for r in endpoint.rows(f"SELECT ?x ?d WHERE {{ VALUES ?x {{ {values} }} GRAPH <{private}> {{ ?x {data} ?d }} }}"):
            texts[r["x"]] = r["d"]
    bad: dict[str, str] = {}
    for k in sorted(changed):
        for x in state[k]:
            if x not in texts:
                bad.setdefault(k, "missing")
            elif parts.digest(texts[x]) != x.rsplit("/", 1)[1]:
                bad.setdefault(k, "altered (its text is not the one its name's digest gives)")
    if bad:
        return set(), bad
    new: dict[str, str | None] = {k: "".join(texts[x] for x in state[k]) for k in changed}
    new |= {k: None for k in gone}
    if new:
        conn.execute("BEGIN")
        try:
            parts.replace(conn, new)
        except parts.Undecodable as exc:
            conn.execute("ROLLBACK")
            return set(), {exc.key: f"undecodable ({exc.detail})"}
        conn.executemany("INSERT OR REPLACE INTO replica_pieces VALUES (?, ?)", [(k, json.dumps(state[k])) for k in changed])
        conn.executemany("DELETE FROM replica_pieces WHERE key = ?", [(k,) for k in gone])
        conn.execute("COMMIT")
    return changed | gone, {}


def record(conn: sqlite3.Connection, pieces: dict[str, list[str]], keys: set[str]) -> None:
    """After a write: the pieces ``keys`` have now (absent: gone)."""
    import json

    conn.executemany("INSERT OR REPLACE INTO replica_pieces VALUES (?, ?)", [(k, json.dumps(pieces[k])) for k in keys if k in pieces])
    conn.executemany("DELETE FROM replica_pieces WHERE key = ?", [(k,) for k in keys if k not in pieces])


def save(conn: sqlite3.Connection, url: str, base: str | None, keys: set[str]) -> None:
    """Keep ``conn``'s (committed) state: in this process at once, and in the cache file at
    most every FLUSH_S seconds and at exit (:func:`flush`). ``keys``: the parts changed from
    the state ``base``."""
    where = cache_file(url)
    if where is None or not keys:
        return
    import atexit
    import time

    kept = _kept.get(where)
    if kept is None:
        kept = _kept[where] = _Kept(sqlite3.connect(":memory:", isolation_level=None), base, set(keys), 0.0)
        if not _kept_flushed_at_exit:
            atexit.register(flush)
            _kept_flushed_at_exit.append(True)
    else:
        if base is None or base != _generation(kept.conn):  # not a change of the copy kept: the file is written whole
            kept.base = None
        kept.pending |= keys
    conn.backup(kept.conn)
    if time.monotonic() - kept.flushed >= FLUSH_S:
        _flush(where, kept)


_kept_flushed_at_exit: list[bool] = []


def flush() -> None:
    """Write every pending copy to its cache file (at exit; best effort)."""
    for where, kept in list(_kept.items()):
        if kept.pending:
            _flush(where, kept)


def _flush(where: Path, kept: _Kept) -> None:
    import time

    _write(kept.conn, where, kept.base, kept.pending)
    kept.base, kept.pending, kept.flushed = _generation(kept.conn), set(), time.monotonic()


def _generation(conn: sqlite3.Connection) -> str | None:
    import json

    row = conn.execute("SELECT value FROM meta WHERE key = 'generation'").fetchone()
    return None if row is None else str(json.loads(row[0]))


def _write(conn: sqlite3.Connection, where: Path, base: str | None, keys: set[str]) -> None:
    """``conn``'s state into the cache file: only the parts ``keys`` when the file holds the
    state ``base`` they were changed from, else the whole copy. Best effort: a cache that
    cannot be written (a read-only home, another process saving) is skipped."""
    try:
        where.parent.mkdir(parents=True, exist_ok=True)
        if base is not None and where.is_file() and _update(conn, where, base, keys):
            return
        tmp = where.with_name(f".{where.name}.{os.getpid()}.tmp")
        out = sqlite3.connect(tmp)
        try:
            out.execute("PRAGMA synchronous=OFF")
            conn.backup(out)
        finally:
            out.close()
        os.replace(tmp, where)
    except (OSError, sqlite3.Error):
        pass


def _copy(conn: sqlite3.Connection, keys: set[str]) -> None:
    for table, (columns, _keys) in parts.TABLES.items():
        mine = sorted(k for k in keys if k.startswith(f"{table}/"))
        if not mine:
            continue
        condition, params = parts.where(conn, table, mine, ("main", "rep"))
        conn.execute(f"DELETE FROM rep.{table} WHERE {condition}", params)
        cols = ", ".join(columns)
        conn.execute(f"INSERT INTO rep.{table} ({cols}) SELECT {cols} FROM main.{table} WHERE {condition}", params)
    marks = ",".join("?" * len(keys))
    conn.execute(f"DELETE FROM rep.replica_pieces WHERE key IN ({marks})", sorted(keys))
    conn.execute(f"INSERT INTO rep.replica_pieces SELECT * FROM main.replica_pieces WHERE key IN ({marks})", sorted(keys))


def _forget(where: Path) -> None:
    try:
        where.unlink()
    except OSError:
        pass


def _update(conn: sqlite3.Connection, where: Path, base: str, keys: set[str]) -> bool:
    """Replace the parts ``keys`` of the cache in place, if it still holds ``base``."""
    import json

    conn.execute("ATTACH DATABASE ? AS rep", (str(where),))
    try:
        conn.execute("BEGIN IMMEDIATE")
        try:
            row = conn.execute("SELECT value FROM rep.meta WHERE key = 'generation'").fetchone()
            if row is None or str(json.loads(row[0])) != base:  # another process saved a newer state meanwhile
                conn.execute("ROLLBACK")
                return False
            _copy(conn, keys)
            conn.execute("COMMIT")
            return True
        except BaseException:
            conn.execute("ROLLBACK")
            raise
    finally:
        conn.execute("DETACH DATABASE rep")
