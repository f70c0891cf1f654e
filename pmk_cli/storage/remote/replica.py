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
from dataclasses import dataclass
from pathlib import Path

from pmk_cli.storage.remote import parts
from pmk_cli.storage.remote.http import Endpoint

PIECES = "CREATE TABLE IF NOT EXISTS replica_pieces (key TEXT PRIMARY KEY, iris TEXT NOT NULL)"
FETCH = 100  # pieces per request (each up to 256 kB)


@dataclass(frozen=True)
class Listing:
    generation: str | None
    pieces: dict[str, list[str]]  # part key -> its pieces' IRIs, in order


def listing(endpoint: Endpoint, private: str, data: str, kb: str, generation: str) -> Listing:
    rows = endpoint.rows(f"SELECT ?x ?gen WHERE {{ GRAPH <{private}> {{ {{ ?x {data} ?d }} UNION {{ {kb} {generation} ?gen }} }} }}")
    found = next((r["gen"] for r in rows if "gen" in r), None)
    grouped: dict[str, list[tuple[int, str]]] = {}
    for r in rows:
        if "x" in r and r["x"].startswith(parts.PART):
            key, index = parts.key_of_piece(r["x"])
            grouped.setdefault(key, []).append((index, r["x"]))
    return Listing(found, {k: [x for _, x in sorted(v)] for k, v in grouped.items()})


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
    """Fill the in-memory ``conn`` with the cached copy, if there is a readable one."""
    where = cache_file(url)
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


def bring_up_to(conn: sqlite3.Connection, endpoint: Endpoint, private: str, data: str, listed: Listing) -> set[str] | None:
    """Make ``conn`` hold the listed state: fetch the pieces of every part whose IRIs changed,
    replace those parts, drop the parts the listing no longer has. The keys changed; None when
    a listed piece is gone (a write replaced it meanwhile: list again)."""
    import json

    have = held(conn)
    changed = {k for k, iris in listed.pieces.items() if have.get(k) != iris}
    gone = set(have) - set(listed.pieces)
    wanted = [x for k in sorted(changed) for x in listed.pieces[k]]
    texts: dict[str, str] = {}
    for at in range(0, len(wanted), FETCH):
        batch = wanted[at:at + FETCH]
        values = " ".join(f"<{x}>" for x in batch)
        for r in endpoint.rows(f"SELECT ?x ?d WHERE {{ VALUES ?x {{ {values} }} GRAPH <{private}> {{ ?x {data} ?d }} }}"):
            texts[r["x"]] = r["d"]
    if any(x not in texts for x in wanted):
        return None
    new: dict[str, str | None] = {k: "".join(texts[x] for x in listed.pieces[k]) for k in changed}
    new |= {k: None for k in gone}
    if new:
        conn.execute("BEGIN")
        parts.replace(conn, new)
        conn.executemany("INSERT OR REPLACE INTO replica_pieces VALUES (?, ?)", [(k, json.dumps(listed.pieces[k])) for k in changed])
        conn.executemany("DELETE FROM replica_pieces WHERE key = ?", [(k,) for k in gone])
        conn.execute("COMMIT")
    return changed | gone


def record(conn: sqlite3.Connection, pieces: dict[str, list[str]], keys: set[str]) -> None:
    """After a write: the pieces ``keys`` have now (absent: gone)."""
    import json

    conn.executemany("INSERT OR REPLACE INTO replica_pieces VALUES (?, ?)", [(k, json.dumps(pieces[k])) for k in keys if k in pieces])
    conn.executemany("DELETE FROM replica_pieces WHERE key = ?", [(k,) for k in keys if k not in pieces])


def save(conn: sqlite3.Connection, url: str, base: str | None, keys: set[str]) -> None:
    """Keep ``conn``'s (committed) state in the cache: only the parts ``keys`` when the cache
    holds the state ``base`` they were changed from, else the whole copy. Best effort: a cache
    that cannot be written (a read-only home, another process saving) is skipped."""
    where = cache_file(url)
    if where is None or not keys:
        return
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
    for table, (columns, key_columns) in parts.TABLES.items():
        mine = sorted(k for k in keys if k.startswith(f"{table}/"))
        if not mine:
            continue
        marks = ",".join("?" * len(mine))
        part = f"pmk_part('{table}', {', '.join(key_columns)})"
        conn.execute(f"DELETE FROM rep.{table} WHERE {part} IN ({marks})", mine)
        cols = ", ".join(columns)
        conn.execute(f"INSERT INTO rep.{table} ({cols}) SELECT {cols} FROM main.{table} WHERE {part} IN ({marks})", mine)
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
