"""What each write changed, kept in the knowledge base so that what is derived from it (the
SPARQL index beside the file, :mod:`pmk_cli.storage.delta.index`) can follow a write by its delta instead of
being rebuilt from every quad.

A write transaction (:meth:`SQLiteStore.transaction`, which writes the log) collects a :class:`Touched` as its
rows and packed parts change:

- per graph, the rows inserted or deleted, as keys (s, p, o), and (node, None, None) for the
  episodes opened or closed (under TEMPORAL): a subject's quads in the union graph and in the
  named graphs depend only on its own rows and on the class hierarchy (:mod:`dataset`), and
  the keys say which of them can differ (an ontology class that every can is a component of
  has a row per can: a moved can changes one of them);
- per packed part, exactly the triples that stopped holding and those that started, computed
  from the part before and after (with numpy: the write path has it loaded);
- or everything: a graph cleared, a subclass row changed, the single-valued properties changed,
  a packed part written where there was none, or a change too big to be worth a delta.

At commit it becomes one row of the ``changes`` table, keyed by the generation the write made
and the one it came from (``previous``): ``head`` is JSON, ``{"everything": true}`` or
``{"rows": {"<g>": [[s, p, o], ...]}, "terms": [term, ...], "parts": [[g, removed, added], ...]}``,
and ``triples`` the packed parts' changes as little-endian uint32 (s, p, o) indexes into
``terms``: for each of ``parts`` in turn (one per part written, in the order written), the
``removed`` triples that stopped holding, then the ``added`` ones that started.
The last KEEP rows are kept. A file written by a pmk that does not keep the log (or a row lost
to pruning) breaks the chain of generations, and the reader rebuilds: never a wrong delta.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from pmk_cli.storage.protocol import G
from pmk_cli.storage.terms import SUBCLASS

if TYPE_CHECKING:
    from pmk_cli.storage.protocol import Backend

Triple = tuple[str, str, str]
Key = tuple[str, "str | None", "str | None"]  # a row's (s, p, o); None: any (an episode's node: all of it)

DDL = ("CREATE TABLE IF NOT EXISTS changes (generation TEXT PRIMARY KEY, previous TEXT, "
       "head TEXT NOT NULL, triples BLOB NOT NULL)")
KEEP = 64  # writes a derived index may lag behind and still follow by deltas (10 s of a 10 Hz stream)
MAX_ROWS = 50000  # past these, a write is 'everything': a rebuild is as cheap, and the row stays small
MAX_TRIPLES = 500000


@dataclass
class Touched:
    """What one write transaction changed so far (see the module's docstring)."""

    everything: bool = False
    rows: dict[int, set[Key]] = field(default_factory=dict)  # graph -> keys of the rows inserted or deleted
    packed: list[PartChange] = field(default_factory=list)  # in the order they were written

    def all(self) -> None:
        self.everything = True
        self.rows.clear()
        self.packed.clear()

    def keys(self, g: int, keys: Iterable[Key]) -> None:
        if not self.everything:
            self.rows.setdefault(int(g), set()).update(keys)
            self._bound()

    def _bound(self) -> None:
        if sum(map(len, self.rows.values())) > MAX_ROWS:
            self.all()

    def inserted(self, rows: Sequence[tuple]) -> None:
        """Note the subjects of ``rows`` (g, s, p, o, src) a write inserts (a subclass row:
        everything, as every member's implied types may change). One pass per graph over the
        list, not a generator step per row: a 1,000-object assert inserts 21,000 rows."""
        if self.everything:
            return
        if any(row[2] == SUBCLASS for row in rows):
            self.all()
            return
        for g in {row[0] for row in rows}:
            self.rows.setdefault(int(g), set()).update((row[1], row[2], row[3]) for row in rows if row[0] == g)
        self._bound()

    def part(self, change: PartChange) -> None:
        if not self.everything:
            self.packed.append(change)
            if sum(len(c.stopped) + len(c.started) for c in self.packed) > MAX_TRIPLES:
                self.all()

    def result(self) -> tuple[frozenset[str], frozenset[str]] | None:
        """(subjects whose rows changed, terms at an end of a changed packed triple), or None
        for everything: what :attr:`sqlite.SQLiteStore.last_touched` gives."""
        if self.everything:
            return None
        subjects = frozenset(k[0] for group in self.rows.values() for k in group)
        if not self.packed:  # no situation written (an unchanged re-assert): numpy need not load
            return subjects, frozenset()
        import numpy as np

        terms = frozenset(c.names[k] for c in self.packed for k in _unique(np.concatenate(
            [c.stopped[:, [0, 2]].ravel(), c.started[:, [0, 2]].ravel()])).tolist())
        return subjects, terms


@dataclass
class Change:
    """What a run of writes changed: the union of their row keys per graph, and per packed
    part each changed triple with whether it holds at the end."""

    rows: dict[int, set[Key]] = field(default_factory=dict)
    packed: dict[int, dict[Triple, bool]] = field(default_factory=dict)

    @classmethod
    def of(cls, touched: Touched) -> Change | None:
        """One write's change, as its log row says it (None: everything)."""
        if touched.everything:
            return None
        head, blob = entry(touched)
        change = cls()
        change.then(json.loads(head), blob)
        return change

    def then(self, head: dict, blob: bytes) -> None:
        """Add one logged write, later than those already in (its changes win)."""
        from array import array

        for g, group in head["rows"].items():
            self.rows.setdefault(int(g), set()).update(tuple(k) for k in group)
        terms, flat = head["terms"], array("I")
        flat.frombytes(blob)
        at = 0
        for g, removed, added in head["parts"]:
            ops = self.packed.setdefault(int(g), {})
            for k in range(at, at + 3 * (removed + added), 3):
                ops[(terms[flat[k]], terms[flat[k + 1]], terms[flat[k + 2]])] = k >= at + 3 * removed
            at += 3 * (removed + added)


def entry(touched: Touched) -> tuple[str, bytes]:
    """The log row's head and triples of a committing write's :class:`Touched`."""
    head: dict = {"everything": True}
    blob = b""
    if not touched.everything:
        terms: list[str] = []
        flat, parts = [], []
        for c in touched.packed:  # each change's term ids renumbered into one short list of the used terms
            import numpy as np  # (only where a part changed: the write path has it loaded)

            both = np.concatenate([c.stopped, c.started])
            used = _unique(both.ravel())
            flat.append((np.searchsorted(used, both) + len(terms)).astype("<u4").tobytes())
            terms += [c.names[k] for k in used.tolist()]
            parts.append([c.graph, len(c.stopped), len(c.started)])
        head = {"rows": {str(g): sorted(keys, key=str) for g, keys in sorted(touched.rows.items()) if keys},
                "terms": terms, "parts": parts}
        blob = b"".join(flat)
    return json.dumps(head), blob


def since(rows: Iterable[tuple[str, str | None, str]], row: Callable[[str], tuple[str, bytes]], have: set[str],
          generation: str) -> tuple[str, Change] | None:
    """(the newest generation in ``have`` the log leads back to from ``generation``, what the
    writes since changed); None when the chain breaks first or one of them was everything.
    ``rows``: the log's (generation, previous, head); ``row``: a generation's (head, triples)."""
    heads = {g: (p, h) for g, p, h in rows}
    chain: list[str] = []
    at = generation
    while at not in have:
        if at not in heads or len(chain) >= KEEP:
            return None
        previous, head = heads[at]
        if json.loads(head).get("everything"):
            return None
        chain.append(at)
        at = previous
    change = Change()
    for g in reversed(chain):  # the oldest first: a later change of a triple wins
        head, blob = row(g)
        change.then(json.loads(head), blob)
    return at, change


# ---- a packed part's exact change ---------------------------------------------------------

@dataclass
class PartChange:
    """Triples of one packed part that stop holding and that start, as (n, 3) int64 numpy
    arrays of indexes into ``names`` (kept in numpy: a write changes thousands)."""

    graph: int
    names: list[str]
    stopped: object
    started: object


def part_change(store: Backend, graph: G, terms: Sequence[str], removed: bytes | None,
                added: bytes) -> PartChange | None:
    """What writing the packed part ``graph`` changes: whole (``removed`` None: ``added`` is
    the part, over ``terms``) or as a new delta of its whole write (``terms`` appended to its
    term list). None when there is no part yet. Read before the write. A delta costs in
    proportion to the deltas (and one pass over the whole write's ids): only what either
    delta names can differ; a whole write compares the parts."""
    import numpy as np

    old_terms = store.situation_terms(graph)
    if old_terms is None:
        return None
    delta = store.situation_delta(graph)
    whole_terms = old_terms[:len(old_terms) - len(delta[0])] if delta else old_terms
    W = _triples(store.whole_ids(graph))  # type: ignore[attr-defined] - the packed parts' (packed.py)
    r_old = np.asarray(delta[1], dtype=np.int64) if delta else np.zeros(0, np.int64)
    a_old = _triples(delta[2]) if delta else np.zeros((0, 3), np.int64)
    new_terms = list(terms) if removed is None else whole_terms + list(terms)
    names, old_id = _common(old_terms, new_terms)
    n = np.int64(max(len(names), 1))
    key = lambda a: (a[:, 0] * n + a[:, 1]) * n + a[:, 2]  # noqa: E731 - (s, p, o) as one int64, in (s, p, o) order
    new = _triples(np.frombuffer(added, dtype="<u4"))
    if removed is None:  # a whole write: the part as it was against the new one
        kept = np.ones(len(W), dtype=bool)
        kept[r_old] = False
        before = _unique(key(old_id[np.concatenate([W[kept], a_old])]))
        after = _unique(key(new))
        stopped, started = before[~_member(before, after)], after[~_member(after, before)]
    else:  # only the whole write's triples either delta removes, and either delta's own, can differ
        r_new = _unique(np.frombuffer(removed, dtype="<u4").astype(np.int64))
        r_old = _unique(r_old)
        w_keys = key(old_id[W])  # the whole write's term ids are a prefix of both term lists
        order = np.argsort(w_keys, kind="stable") if np.any(w_keys[1:] < w_keys[:-1]) else None
        sorted_keys = w_keys if order is None else w_keys[order]
        a_old_keys, a_new_keys = _unique(key(old_id[a_old])), _unique(key(new))
        either = np.concatenate([r_old[~_member(r_old, r_new)], r_new[~_member(r_new, r_old)]])
        cand = _unique(np.concatenate([w_keys[either], a_old_keys, a_new_keys]))
        pos = np.searchsorted(sorted_keys, cand)
        in_whole = pos < len(sorted_keys)
        in_whole[in_whole] = sorted_keys[pos[in_whole]] == cand[in_whole]
        at = pos if order is None else order[np.minimum(pos, max(len(order) - 1, 0))]
        held = (in_whole & ~_member(at, r_old)) | _member(cand, a_old_keys)
        holds = (in_whole & ~_member(at, r_new)) | _member(cand, a_new_keys)
        stopped, started = cand[held & ~holds], cand[holds & ~held]
    triples = lambda keys: np.stack([keys // (n * n), keys // n % n, keys % n], axis=1)  # noqa: E731
    return PartChange(int(graph), names, triples(stopped), triples(started))


def _triples(flat):  # a flat (s, p, o, ...) array -> an int64 (n, 3) numpy array
    import numpy as np

    return np.asarray(flat, dtype=np.int64).reshape(-1, 3)


def _unique(a):  # sorted, each once (sorting: numpy's hashing unique is several times slower here)
    import numpy as np

    a = np.sort(a)
    return a[np.concatenate(([True], a[1:] != a[:-1]))] if len(a) else a


def _member(x, sorted_y):  # x's elements that are in the ascending array sorted_y
    import numpy as np

    if not len(sorted_y):
        return np.zeros(len(x), dtype=bool)
    pos = np.minimum(np.searchsorted(sorted_y, x), len(sorted_y) - 1)
    return sorted_y[pos] == x


def _common(old_terms: Sequence[str], new_terms: Sequence[str]):
    """(one term list for both: the new one, then the old terms it lacks; old id -> its id)."""
    import numpy as np

    names = list(new_terms)
    at = {x: k for k, x in enumerate(names)}
    for x in old_terms:
        if x not in at:
            at[x] = len(names)
            names.append(x)
    return names, np.array([at[x] for x in old_terms] or [0], dtype=np.int64)
