"""Episodes as the knowledge base file stores them (a mixin of :class:`sqlite.SQLiteStore`,
which gives it ``conn``): a table with one row per interval a fact held (``end`` NULL while it
still holds), seen by every reader as pmk:Episode nodes' triples."""

from __future__ import annotations

import sqlite3
from collections.abc import Collection, Iterable, Iterator
from typing import TYPE_CHECKING

from pmk_cli.storage.protocol import G

if TYPE_CHECKING:
    from pmk_cli.storage.delta.log import Touched


class EpisodeRows:
    conn: sqlite3.Connection
    _touched: Touched | None  # the open write transaction's changes (delta/log.py), None outside one

    def episodes(self, open_only: bool = False) -> list[tuple[int, str, str, str, float, float | None]]:
        where = ' WHERE "end" IS NULL' if open_only else ""
        return self.conn.execute(f'SELECT id, s, p, o, start, "end" FROM episodes{where} ORDER BY id').fetchall()

    def open_episodes(self, rows: Iterable[tuple[str, str, str, float]]) -> None:
        last = self._last_episode()
        self.conn.executemany("INSERT INTO episodes (s, p, o, start) VALUES (?, ?, ?, ?)", rows)
        self._touch_episodes(r[0] for r in self.conn.execute("SELECT id FROM episodes WHERE id > ?", (last,)))

    def close_episodes(self, ids: Iterable[int], end: float) -> None:
        ids = list(ids)
        self.conn.executemany('UPDATE episodes SET "end" = ? WHERE id = ?', [(end, i) for i in ids])
        self._touch_episodes(ids)

    def add_episodes(self, rows: Iterable[tuple[str, str, str, float, float | None]]) -> None:
        last = self._last_episode()
        self.conn.executemany('INSERT INTO episodes (s, p, o, start, "end") VALUES (?, ?, ?, ?, ?)', rows)
        self._touch_episodes(r[0] for r in self.conn.execute("SELECT id FROM episodes WHERE id > ?", (last,)))

    def _last_episode(self) -> int:
        return self.conn.execute("SELECT COALESCE(MAX(id), 0) FROM episodes").fetchone()[0]

    def _touch_episodes(self, ids: Iterable[int]) -> None:
        """An episode's triples are its node's (episode_triples): the node is what changed."""
        if self._touched is not None:
            from pmk_cli.storage import terms as t

            self._touched.keys(G.TEMPORAL, ((t.kb(f"episode-{i}"), None, None) for i in ids))

    def last_stamp(self) -> float | None:
        row = self.conn.execute('SELECT MAX(MAX(start, COALESCE("end", start))) FROM episodes').fetchone()
        return row[0] if row else None

    def episode_triples(self, ids: Collection[int] | None = None) -> Iterator[tuple[str, str, str]]:
        """The episodes as pmk:Episode nodes' triples (only those of ``ids``, if given)."""
        from pmk_cli.storage import terms as t

        try:
            rows = self.episodes()
        except sqlite3.OperationalError:  # a knowledge base from before episodes (schema < 3)
            rows = []
        if ids is not None:
            wanted = set(ids)
            rows = [r for r in rows if r[0] in wanted]
        for i, s, p, o, start, end in rows:
            node = t.kb(f"episode-{i}")
            yield node, t.TYPE, t.pmk("Episode")
            yield node, t.pmk("episodeSubject"), s
            yield node, t.pmk("episodeRelation"), p
            yield node, t.pmk("episodeObject"), o
            yield node, t.pmk("start"), t.double(start)
            if end is not None:
                yield node, t.pmk("end"), t.double(end)
