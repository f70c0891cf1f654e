"""pmk's own state on a server, cut into parts: the rows of one table that share a key (a
bucket of sources, one meta key, one situation chunk...), each a compressed JSON literal in
pieces whose IRIs end with a digest of their text. A piece never changes: a part that changed
gets new pieces, so a copy of the state (:mod:`replica`) knows by the IRIs alone which parts
it must fetch, and a write re-sends only the parts it changed.

The key of a row is computed by one function, :func:`key_of`, registered in SQLite as
``pmk_part(table, column...)``: triggers record the keys every write touches (:func:`track`),
and a replica deletes a changed part's rows by it.
"""

from __future__ import annotations

import base64
import hashlib
import json
import sqlite3
import urllib.parse
import zlib
from collections.abc import Iterable

from pmk_cli.errors import KBDamaged

PART = "https://w3id.org/pmk/store/part/"
PIECE = 256 * 1024  # characters of one literal (a few to a request: Virtuoso's web server refuses one of tens of MB)

# table -> (its columns, the columns its part key is computed from)
TABLES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "quads": (("g", "s", "p", "o", "src"), ("src",)),
    "names": (("name", "iri", "src"), ("src",)),
    "meta": (("key", "value"), ("key",)),
    "situation": (("g", "chunk", "first", "terms", "triples"), ("g", "chunk")),
    "episodes": (("id", "s", "p", "o", "start", '"end"'), ("id",)),
}


def key_of(table: str, *values: object) -> str:
    """The part a row of ``table`` belongs to, from its key columns' values."""
    if table == "quads":
        return f"quads/{zlib.crc32(str(values[0]).encode()) % 128}"
    if table == "names":
        return f"names/{zlib.crc32(str(values[0]).encode()) % 32}"
    if table == "meta":
        return f"meta/{urllib.parse.quote(str(values[0]), safe='')}"
    if table == "situation":
        return f"situation/{values[0]}.{values[1]}"
    return f"episodes/{int(values[0]) // 1024}"  # type: ignore[call-overload]


def where(conn: sqlite3.Connection, table: str, keys: Iterable[str], schemas: Iterable[str] = ("main",)) -> tuple[str, list]:
    """A condition on ``table``'s own columns that holds for the rows of the parts ``keys``
    (in any of ``schemas``), and its parameters. Said with the columns, not ``pmk_part()``, so
    SQLite neither calls Python per row nor scans what an index can find: a write at 1,000
    objects encoded its parts by 65,000 calls of key_of."""
    mine = sorted({k for k in keys if k.startswith(f"{table}/")})
    if table in ("quads", "names"):
        distinct = "DISTINCT g, src" if table == "quads" else "DISTINCT '', src"  # (g, src): quads' covering index, no temporary B-tree
        found = {s for schema in schemas for _g, s in conn.execute(f"SELECT {distinct} FROM {schema}.{table}")}
        wanted = set(mine)
        values = sorted(s for s in found if key_of(table, s) in wanted)
        return f"src IN ({','.join('?' * len(values))})", values
    if table == "meta":
        values = [urllib.parse.unquote(k[len("meta/"):]) for k in mine]
        return f"key IN ({','.join('?' * len(values))})", values
    if table == "situation":
        pairs = [k[len("situation/"):].split(".") for k in mine]
        return (" OR ".join(["(g = ? AND chunk = ?)"] * len(pairs)) or "0"), [int(x) for pair in pairs for x in pair]
    bounds = [int(k[len("episodes/"):]) for k in mine]
    return (" OR ".join(["id BETWEEN ? AND ?"] * len(bounds)) or "0"), [x for b in bounds for x in (b * 1024, b * 1024 + 1023)]


def register(conn: sqlite3.Connection) -> None:
    conn.create_function("pmk_part", -1, key_of, deterministic=True)


def track(conn: sqlite3.Connection) -> None:
    """Record in ``temp.dirty`` the key of every row a statement inserts, deletes or updates."""
    register(conn)
    statements = ["CREATE TEMP TABLE IF NOT EXISTS dirty (key TEXT PRIMARY KEY)"]
    for table, (_columns, keys) in TABLES.items():
        for event, rows in (("INSERT", ("NEW",)), ("DELETE", ("OLD",)), ("UPDATE", ("OLD", "NEW"))):
            body = " ".join(f"INSERT OR IGNORE INTO dirty VALUES (pmk_part('{table}', {', '.join(f'{r}.{k}' for k in keys)}));"
                            for r in rows)
            statements.append(f"CREATE TEMP TRIGGER IF NOT EXISTS dirty_{table}_{event.lower()} AFTER {event} ON main.{table} "
                              f"BEGIN {body} END")
    conn.executescript(";\n".join(statements) + ";")


def dirty(conn: sqlite3.Connection) -> set[str]:
    return {k for (k,) in conn.execute("SELECT key FROM dirty")}


def clean(conn: sqlite3.Connection) -> None:
    conn.execute("DELETE FROM dirty")


def encoded(conn: sqlite3.Connection, keys: Iterable[str], schema: str = "main") -> dict[str, str]:
    """The encoded data of the parts ``keys`` as ``conn`` holds them now (a key with no rows
    is absent: the part is gone)."""
    wanted = set(keys)
    grouped: dict[str, list] = {}
    for table, (columns, key_columns) in TABLES.items():
        if not any(k.startswith(f"{table}/") for k in wanted):
            continue
        at = [columns.index(c) for c in key_columns]
        condition, params = where(conn, table, wanted, (schema,))
        # sorted by SQLite, in C: the same rows always make the same text (and piece IRIs)
        order = ", ".join(columns)
        for row in conn.execute(f"SELECT {order} FROM {schema}.{table} WHERE {condition} ORDER BY {order}", params):
            grouped.setdefault(key_of(table, *(row[i] for i in at)), []).append(row)
    return {k: encode(rows) for k, rows in grouped.items()}


def all_keys(conn: sqlite3.Connection) -> set[str]:
    found: set[str] = set()
    for table, (_columns, key_columns) in TABLES.items():
        found |= {key_of(table, *row) for row in conn.execute(f"SELECT DISTINCT {', '.join(key_columns)} FROM {table}")}
    return found


def replace(conn: sqlite3.Connection, parts: dict[str, str | None], schema: str = "main") -> None:
    """Put each part's rows in place of what ``conn`` held under its key (None: the part is gone)."""
    for table, (columns, _keys) in TABLES.items():
        mine = [k for k in parts if k.startswith(f"{table}/")]
        if not mine:
            continue
        condition, params = where(conn, table, mine, (schema,))
        conn.execute(f"DELETE FROM {schema}.{table} WHERE {condition}", params)
        marks = ",".join("?" * len(columns))
        for key in mine:
            data = parts[key]
            if data:
                try:
                    rows = decode(data)
                    conn.executemany(f"INSERT INTO {schema}.{table} ({', '.join(columns)}) VALUES ({marks})", rows)
                except (ValueError, TypeError, KeyError, zlib.error, sqlite3.Error) as exc:
                    raise Undecodable(key, str(exc)) from None


class Undecodable(Exception):
    """A part whose text does not decode to rows of its table (written by something else)."""

    def __init__(self, key: str, detail: str) -> None:
        super().__init__(key, detail)
        self.key, self.detail = key, detail


def encode(rows: list[tuple]) -> str:
    plain = [[{"b": base64.b64encode(v).decode()} if isinstance(v, bytes) else v for v in row] for row in rows]
    return base64.b64encode(zlib.compress(json.dumps(plain, separators=(",", ":")).encode(), 1)).decode()


def decode(data: str) -> list[tuple]:
    rows = json.loads(zlib.decompress(base64.b64decode(data)))
    return [tuple(base64.b64decode(v["b"]) if isinstance(v, dict) else v for v in row) for row in rows]


def digest(piece: str) -> str:
    return hashlib.sha1(piece.encode()).hexdigest()[:16]


def pieces(key: str, data: str) -> list[tuple[str, str]]:
    """(IRI, text) of each piece of a part: ``PART<key>/<i>.<n>/<digest>``."""
    n = max(1, -(-len(data) // PIECE))
    cut = [data[i * PIECE:(i + 1) * PIECE] for i in range(n)]
    return [(f"{PART}{key}/{i}.{n}/{digest(piece)}", piece) for i, piece in enumerate(cut)]


def manifest(generation: str, state: dict[str, list[str]]) -> str:
    """The text of a generation's manifest: every part's pieces, as the commit that made the
    generation left them, so that a reader tells a part lost on the server (deleted by another
    client) from a part that does not exist: ``"<generation> <compressed JSON>"``."""
    digests = {k: [x.rsplit("/", 1)[1] for x in iris] for k, iris in sorted(state.items())}
    packed = base64.b64encode(zlib.compress(json.dumps(digests, separators=(",", ":")).encode(), 6)).decode()
    return f"{generation} {packed}"


def read_manifest(texts: list[str], generation: str, where: object) -> dict[str, list[str]] | None:
    """The parts' piece IRIs that the manifest of ``generation`` names; None if none of
    ``texts`` is of that generation (a KB written by a pmk before manifests)."""
    mine = [t for t in texts if t.split(" ", 1)[0] == generation]
    if not mine:
        return None
    try:
        digests = json.loads(zlib.decompress(base64.b64decode(mine[0].split(" ", 1)[1], validate=True)))
        return {k: [f"{PART}{k}/{i}.{len(ds)}/{d}" for i, d in enumerate(ds)] for k, ds in digests.items()}
    except (ValueError, IndexError, TypeError, AttributeError, zlib.error) as exc:
        raise KBDamaged(where, f"its manifest of generation {generation} does not decode: {exc}") from None


def key_of_piece(iri: str) -> tuple[str, int]:
    """The part a piece's IRI belongs to, and the piece's place in it."""
    key, index, _digest = iri[len(PART):].rsplit("/", 2)
    return key, int(index.split(".")[0])
