"""The situation's packed parts, as the knowledge base file stores them (a mixin of
:class:`sqlite.SQLiteStore`, which gives it ``conn``).

A big scene's situation is millions of facts, so it is not stored as quads: each part (the
computed facts, SITUATION; their entailments, which belong to INFERRED) is little-endian uint32
(s, p, o) indexes into a term list, sorted by subject and cut into chunks of CHUNK triples
(each row knows its first subject), so a question about one subject reads one chunk and no
blob nears SQLite's 1 GB limit. Readers expand it without numpy (:mod:`array`).

A re-assert of a few objects writes each part's delta (schema 5) instead of the whole part:
the indexes of the whole write's triples that no longer hold, ascending, and the triples that
hold now, sorted by subject. Readers merge the two; the next whole write (situation/stored.py, once
the delta outgrows a share of its part) folds it in. The same table keeps the boxes' AABBs the
situation was computed from (BOXES_ROW), so that a re-assert recomputes only what moved.
"""

from __future__ import annotations

import bisect
import json
import sys
from array import array
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import sqlite3

    from pmk_cli.storage.delta.log import Touched
    from pmk_cli.storage.protocol import G

BOXES_ROW = -1  # the situation table's row of the boxes' AABBs (terms: their IRIs; blob: float64 lo, hi)
CHUNK = 1 << 20  # triples per stored chunk of a packed part (12 MB)
DELTA_CHUNK = -1  # a part's delta row: what re-asserts changed since the part was written whole


class PackedParts:
    conn: sqlite3.Connection
    mark_current_schema: Callable[[], None]
    _touched: Touched | None  # the open write transaction's changes (delta/log.py), None outside one

    def _note_change(self, graph: G, terms: Sequence[str], removed: bytes | None, added: bytes) -> None:
        """Note in the open write transaction which of the part's triples this write changes
        (before it: the part as it was is read)."""
        if self._touched is None or self._touched.everything:
            return
        from pmk_cli.storage.delta.log import part_change

        change = part_change(self, graph, terms, removed, added)  # type: ignore[arg-type]
        if change is None:  # the first situation: every fact is new
            self._touched.all()
        else:
            self._touched.part(change)

    def set_situation(self, graph: G, terms: Sequence[str], triples: bytes) -> None:
        """Replace one packed part: ``triples`` is little-endian uint32 (s, p, o) indexes
        into ``terms``, sorted by subject."""
        self._note_change(graph, terms, None, triples)
        self.conn.execute("DELETE FROM situation WHERE g = ?", (int(graph),))
        size = CHUNK * 12
        rows = [(int(graph), k, int.from_bytes(triples[at:at + 4], "little"), json.dumps(list(terms)) if k == 0 else "",
                 triples[at:at + size]) for k, at in enumerate(range(0, len(triples), size))]
        self.conn.executemany("INSERT INTO situation (g, chunk, first, terms, triples) VALUES (?, ?, ?, ?, ?)",
                              rows or [(int(graph), 0, 0, json.dumps(list(terms)), b"")])

    def set_boxes(self, terms: Sequence[str], aabbs: bytes) -> None:
        """The AABBs the situation was computed from (little-endian float64 lo x y z, hi x y z
        per box), so that re-asserting a few objects recomputes only their relations."""
        self.conn.execute("INSERT OR REPLACE INTO situation (g, chunk, first, terms, triples) VALUES (?, 0, 0, ?, ?)",
                          (BOXES_ROW, json.dumps(list(terms)), aabbs))

    def boxes(self) -> tuple[list[str], bytes] | None:
        row = self.conn.execute("SELECT terms, triples FROM situation WHERE g = ? AND chunk = 0", (BOXES_ROW,)).fetchone()
        return (json.loads(row[0]), row[1]) if row else None

    def situation_terms(self, graph: G) -> list[str] | None:
        """The part's term list: the whole write's, then the terms its delta added."""
        row = self.conn.execute("SELECT terms FROM situation WHERE g = ? AND chunk = 0", (int(graph),)).fetchone()
        if row is None:
            return None
        delta = self._delta_head(graph)
        return json.loads(row[0]) + (delta["terms"] if delta else [])

    def _delta_head(self, graph: G) -> dict | None:
        row = self.conn.execute("SELECT terms FROM situation WHERE g = ? AND chunk = ?", (int(graph), DELTA_CHUNK)).fetchone()
        return json.loads(row[0]) if row else None

    def situation_delta(self, graph: G) -> tuple[list[str], array, array] | None:
        """(terms added, removed triple indexes, added flat s, p, o) of the part's delta; None if none."""
        row = self.conn.execute("SELECT terms, triples FROM situation WHERE g = ? AND chunk = ?",
                                (int(graph), DELTA_CHUNK)).fetchone()
        if row is None:
            return None
        head, flat = json.loads(row[0]), self.flat_ids([row[1]])
        n = head["removed"]
        return head["terms"], flat[:n], flat[n:]

    def set_situation_delta(self, graph: G, terms: Sequence[str], removed: bytes, added: bytes) -> None:
        """Replace the part's delta: ``terms`` appended to its term list, ``removed`` uint32
        indexes of its whole write's triples, ascending, ``added`` packed triples by subject."""
        self._note_change(graph, terms, removed, added)
        self.conn.execute("DELETE FROM situation WHERE g = ? AND chunk = ?", (int(graph), DELTA_CHUNK))
        head = json.dumps({"terms": list(terms), "removed": len(removed) // 4, "added": len(added) // 12})
        self.conn.execute("INSERT INTO situation (g, chunk, first, terms, triples) VALUES (?, ?, 0, ?, ?)",
                          (int(graph), DELTA_CHUNK, head, removed + added))
        self.mark_current_schema()  # pmk for schema 4 would not see the delta

    def part_count(self, graph: G) -> int:
        """Triples of one packed part, its delta applied."""
        whole = self.conn.execute("SELECT COALESCE(SUM(LENGTH(triples)), 0) FROM situation WHERE g = ? AND chunk >= 0",
                                  (int(graph),)).fetchone()[0] // 12
        delta = self._delta_head(graph)
        return whole - delta["removed"] + delta["added"] if delta else whole

    @staticmethod
    def flat_ids(blobs: Iterable[bytes]) -> array:
        flat = array("I")
        if flat.itemsize != 4:  # pragma: no cover - every platform CPython supports has 4-byte unsigned int
            flat = array("L")
        for blob in blobs:
            flat.frombytes(blob)
        if sys.byteorder == "big":  # pragma: no cover
            flat.byteswap()
        return flat

    def _whole_blobs(self, graph: G) -> Iterator[bytes]:
        for (blob,) in self.conn.execute("SELECT triples FROM situation WHERE g = ? AND chunk >= 0 ORDER BY chunk", (int(graph),)):
            yield blob

    def whole_chunks(self, graph: G) -> Iterator[tuple[int, array]]:
        """(number of its first triple, flat indexes) of each chunk of the part's whole write."""
        offset = 0
        for blob in self._whole_blobs(graph):
            flat = self.flat_ids([blob])
            yield offset, flat
            offset += len(flat) // 3

    def whole_ids(self, graph: G) -> array:
        """The flat indexes of the part's last whole write, without its delta."""
        return self.flat_ids(self._whole_blobs(graph))

    def situation_ids(self, graph: G) -> tuple[list[str], array]:
        """(terms, flat index array s0, p0, o0, s1, ...) of one packed part, its delta applied
        (the delta's triples last: sorted by subject within each of the two runs)."""
        terms = self.situation_terms(graph)
        if terms is None:
            return [], self.flat_ids([])
        flat = self.whole_ids(graph)
        delta = self.situation_delta(graph)
        if delta:
            _terms, removed, added = delta
            flat = _without(flat, removed, 0, len(flat) // 3)
            flat.extend(added)
        return terms, flat

    def situation_where(self, graph: G, test: Callable):
        """(terms, the triples of one packed part that ``test`` keeps, its delta applied) in
        numpy: ``test`` maps an (n, 3) uint32 array of triples to a mask of them, and is given
        each chunk where SQLite returned it and the delta's added triples; only what it keeps is
        copied (the facts of one relation among 2.2 million at 10,000 objects: 20 ms, where
        :meth:`situation_ids` takes 130)."""
        import numpy as np

        terms = self.situation_terms(graph)
        out = [np.zeros((0, 3), np.uint32)]
        if terms is None:
            return [], out[0]
        delta = self.situation_delta(graph)
        removed = np.frombuffer(delta[1], dtype=delta[1].typecode).astype(np.int64) if delta else None
        offset = 0
        for blob in self._whole_blobs(graph):
            chunk = np.frombuffer(blob, dtype="<u4").reshape(-1, 3)
            at = np.flatnonzero(test(chunk))
            if removed is not None and len(removed):
                at = at[~np.isin(at + offset, removed)]
            out.append(chunk[at].astype(np.uint32))
            offset += len(chunk)
        if delta:
            added = np.frombuffer(delta[2], dtype=delta[2].typecode).reshape(-1, 3)
            out.append(added[test(added)].astype(np.uint32))
        return terms, np.concatenate(out)

    def subject_ids(self, graph: G, subject: str) -> tuple[list[str], array]:
        """(terms, flat indexes) of one subject's triples in a packed part: the part is sorted
        by subject, so only the chunks that can hold them are read (the last one starting
        before it and those starting with it), then cut by binary search; so is the delta."""
        terms = self.situation_terms(graph) or []
        sid = {term: k for k, term in enumerate(terms)}.get(subject)
        if sid is None:
            return terms, self.flat_ids([])
        start = self.conn.execute("SELECT COALESCE(MAX(chunk), 0) FROM situation WHERE g = ? AND chunk >= 0 AND first < ?",
                                  (int(graph), sid)).fetchone()[0]
        flat = self.flat_ids(r[0] for r in self.conn.execute(
            "SELECT triples FROM situation WHERE g = ? AND chunk >= ? AND first <= ? ORDER BY chunk", (int(graph), start, sid)))
        lo, hi = _run(flat, sid)
        delta = self.situation_delta(graph)
        if not delta:
            return terms, flat[3 * lo:3 * hi]
        _terms, removed, added = delta
        per_chunk = self.conn.execute("SELECT LENGTH(triples) FROM situation WHERE g = ? AND chunk = 0",
                                      (int(graph),)).fetchone()[0] // 12  # as written, whatever CHUNK is now
        out = _without(flat, removed, start * per_chunk, hi, lo)
        a, b = _run(added, sid)
        out.extend(added[3 * a:3 * b])
        return terms, out

    def situation_triples(self, graph: G) -> list[tuple[str, str, str]]:
        terms, flat = self.situation_ids(graph)
        return [(terms[s], terms[p], terms[o]) for s, p, o in zip(flat[0::3], flat[1::3], flat[2::3])]


def _run(flat: array, sid: int) -> tuple[int, int]:
    """The triples [lo, hi) of subject ``sid`` in a flat array sorted by subject."""
    n = len(flat) // 3
    lo = bisect.bisect_left(range(n), sid, key=lambda k: flat[3 * k])
    return lo, bisect.bisect_right(range(n), sid, lo=lo, key=lambda k: flat[3 * k])


def _without(flat: array, removed: array, offset: int, stop: int, start: int = 0) -> array:
    """Triples [start, stop) of ``flat`` (whose first triple is number ``offset`` of its part),
    but those whose numbers are in ``removed`` (ascending): slices between them, copied in C."""
    out = flat[:0]
    lo, hi = bisect.bisect_left(removed, offset + start), bisect.bisect_left(removed, offset + stop)
    if hi - lo > 64:  # a delta that grew over many writes: one mask in numpy, not a slice per triple
        import numpy as np

        keep = np.ones(stop - start, dtype=bool)
        keep[np.frombuffer(removed, dtype=removed.typecode)[lo:hi].astype(np.int64) - offset - start] = False
        triples = np.frombuffer(flat, dtype=flat.typecode).reshape(-1, 3)[start:stop]
        out.frombytes(triples[keep].tobytes())
        return out
    at = start
    for k in range(lo, hi):
        r = removed[k] - offset
        out.extend(flat[3 * at:3 * r])
        at = r + 1
    out.extend(flat[3 * at:3 * stop])
    return out
