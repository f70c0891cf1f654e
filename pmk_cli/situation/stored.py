"""The write side of the situation: the spatial facts between the boxes (:mod:`layout`),
computed with their entailments at assertion time and stored in the SITUATION graph's packed
parts, so that `pmk query spatial` is a read (:mod:`query`).

A re-assert or retract of a few objects recomputes only their relations and stores them as the
packed parts' deltas (:mod:`pmk_cli.storage.packed`), or, past DELTA_SHARE of a part or under
rules that read the spatial properties, writes the parts whole again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pmk_cli.situation.layout import boxes, equal_individuals, rects
from pmk_cli.situation.relations import (
    DEFAULT_EPS,
    RELATIONS,
    aabbs,
    contents,
    occupancy,
    pairs_against,
    pairs_of,
)
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G

if TYPE_CHECKING:  # the reasoner is the write path's: not imported by a read
    from pmk_cli.reasoning.tbox import TBox

INCREMENTAL_SHARE = 0.25  # recompute only the changed boxes when they are at most this share of all


def read_by_rules(tb: TBox) -> bool:
    """Whether a rule beyond sub-property, inverse and symmetry reads a spatial property (a
    chain over pmk:on, OnBox = on some Box, a functional pmk:on...): then the situation's facts
    join the individuals' closure (the complete path), not only their packed expansion."""
    from pmk_cli.reasoning.engine import property_expansion

    return any(property_expansion(tb, t.pmk(name)) is None for name in (*RELATIONS, "occupies"))


def store_situation(store: Backend, tb: TBox, eps: float = DEFAULT_EPS,
                    changed: set[str] | None = None, max_distance: float | None = None) -> int:
    """Compute the situation from every box and region, with its entailments, and store both
    packed (see :mod:`pmk_cli.storage.packed`). With ``changed`` (the IRIs just asserted or retracted), and the
    boxes of the last computation stored, only the changed boxes' relations are recomputed and
    stored as the parts' deltas: re-asserting a few moved objects costs in proportion to them.
    Returns the number of computed spatial facts. ``max_distance`` keeps only pairs at most
    that far apart (the knowledge base's setting, `pmk assert --max-distance`)."""
    iris: dict[str, str] = {}
    known = store.boxes()
    meta = store.meta("situation", {}) or {}
    same = meta.get("eps") == eps and meta.get("max_distance") == max_distance
    # A box borrowed through equality (docs/reasoning.md, "The box of an equality class") moves
    # when the equality comes or goes, though that individual was not written: its box is
    # recomputed whenever it was or is in an equality class.
    equal = sorted(equal_individuals(store))
    before = list(store.meta("equal", []) or [])  # type: ignore[call-overload]
    if changed is not None:
        changed = set(changed) | set(equal) | set(before)
    if changed is not None and known is not None and same and len(changed) <= INCREMENTAL_SHARE * len(known[0]):
        moved = _moved(store, known, changed, eps, iris, max_distance)
        facts = _store_delta(store, tb, moved, changed, eps, iris, max_distance)
        if facts is None:
            facts = _store_whole(store, tb, *_with_kept(store, moved), eps, iris, max_distance)
    else:
        box_terms, lo, hi = _boxes_now(store, iris)
        pairs = pairs_of(lo, hi, eps, max_distance)
        facts = _store_whole(store, tb, box_terms, lo, hi, pairs, eps, iris, max_distance)
    if equal != before:
        store.set_meta("equal", equal)
    return facts


def stale_boxes(store: Backend, subjects: set[str]) -> set[str]:
    """Those of ``subjects`` whose box, as their pose and size rows give it now, is not the one
    the stored situation was computed with (moved, appeared or gone): a closure that made or
    unmade an equality moves the boxes borrowed through it."""
    if not subjects:
        return set()
    known = store.boxes()
    if known is None:
        return set(subjects)
    terms, lo, hi = _boxes_now(store, {}, subjects)
    return _moved_boxes(known, terms, lo, hi, subjects)


def _boxes_now(store: Backend, iris: dict[str, str], subjects: set[str] | None = None):
    """(IRIs, AABB lows, AABB highs) of the boxes as the pose and size rows give them now."""
    import numpy as np

    objs = boxes(store, iris, subjects=subjects)
    lo, hi = aabbs(objs) if objs else (np.zeros((0, 3)), np.zeros((0, 3)))
    return [iris[b.id] for b in objs], lo, hi


def _moved_boxes(known: tuple[list[str], bytes], terms: list[str], lo, hi, among: set[str] | None = None) -> set[str]:
    """The IRIs (of ``among``, else all) whose stored box (``known``) is not the computed one,
    or that have only one of the two."""
    import numpy as np

    old = np.frombuffer(known[1], dtype="<f8").reshape(-1, 6)
    held = {x: old[k] for k, x in enumerate(known[0]) if among is None or x in among}
    now = dict(zip(terms, np.concatenate([lo, hi], axis=1).astype("<f8")))
    return {x for x in held.keys() | now.keys() if x not in held or x not in now or not np.array_equal(held[x], now[x])}


def differences(store: Backend) -> list[str]:
    """How the stored situation differs from the one its stored facts imply (every box from its
    pose and size rows, the relations and occupancy computed whole with the stored settings):
    empty when they agree. For `pmk kb check`: an incremental update that missed a box leaves
    facts no later read would question."""
    known = store.boxes()
    if known is None:  # none computed yet: `pmk kb init` leaves it to the first assert
        return []
    meta = store.meta("situation", {}) or {}
    eps, max_distance = meta.get("eps", DEFAULT_EPS), meta.get("max_distance")  # type: ignore[union-attr]
    iris: dict[str, str] = {}
    terms, lo, hi = _boxes_now(store, iris)
    pairs = pairs_of(lo, hi, eps, max_distance)
    ids = [t.local_name(x) for x in terms]
    on = pairs["on"]
    occupied = occupancy(rects(store, iris), ids, lo, hi, zip(on[0].tolist(), on[1].tolist()), eps)
    implied = {(terms[i], t.pmk(name), terms[j]) for name, (a, b) in pairs.items() for i, j in zip(a.tolist(), b.tolist())}
    implied |= {(iris[o], t.pmk("occupies"), iris[r]) for o, r in occupied}
    out: list[str] = []
    wrong = sorted(t.local_name(x) for x in _moved_boxes(known, terms, lo, hi))
    if wrong:
        out.append(f"the boxes of {_some(wrong)} are not those their poses and sizes give")
    stored = set(store.situation_triples(G.SITUATION))
    gone, missing = (sorted(f"{t.local_name(s)} {t.local_name(p)} {t.local_name(o)}" for s, p, o in facts)
                     for facts in (stored - implied, implied - stored))
    if gone:
        out.append(f"{_count(gone, 'stored spatial fact')} {'no longer follow' if len(gone) > 1 else 'no longer follows'} "
                   f"from the boxes ({_some(gone)})")
    if missing:
        out.append(f"{_count(missing, 'spatial fact')} the boxes give {'are' if len(missing) > 1 else 'is'} not stored ({_some(missing)})")
    return out


def _count(items: list[str], noun: str) -> str:
    return f"{len(items)} {noun}{'s' if len(items) != 1 else ''}"


def _some(items: list[str], shown: int = 5) -> str:
    return ", ".join(items[:shown]) + (f" and {len(items) - shown} more" if len(items) > shown else "")


def _store_whole(store: Backend, tb: TBox, box_terms: list[str], lo, hi, pairs, eps: float,
                 iris: dict[str, str], max_distance: float | None) -> int:
    """Write both parts whole (no delta): the relation ``pairs`` of the boxes, their occupancy
    and their entailments by property expansion (none when rules read the spatial properties:
    the write path's complete closure then has them, see :func:`read_by_rules`)."""
    import numpy as np

    store.set_boxes(box_terms, np.concatenate([lo, hi], axis=1).astype("<f8").tobytes())
    ids = [t.local_name(x) for x in box_terms]
    on = pairs["on"]
    occupied = occupancy(rects(store, iris), ids, lo, hi, zip(on[0].tolist(), on[1].tolist()), eps)
    terms = _Terms(box_terms)  # a box's term id is its index
    blocks = {terms.id(t.pmk(name)): (i, j) for name, (i, j) in pairs.items()}
    _add_occupancy(blocks, terms, occupied, ids, np.arange(len(box_terms)), iris)
    derived = _expanded(tb, terms, blocks) or []
    computed, entailed = _computed_and_entailed(terms, blocks, derived)
    store.set_situation(G.SITUATION, terms, _pack(terms, computed))
    store.set_situation(G.INFERRED, terms, _pack(terms, entailed))
    facts = sum(len(i) for name, (i, _) in pairs.items())
    _set_meta(store, eps, max_distance, len(box_terms), facts, occupied, iris)
    return facts


def _set_meta(store: Backend, eps: float, max_distance: float | None, objects: int, facts: int,
              occupied: list[tuple[str, str]], iris: dict[str, str]) -> None:
    store.set_meta("situation", {"eps": eps, "max_distance": max_distance, "objects": objects, "facts": facts})
    store.set_meta("occupancy", sorted([iris[o], iris[r]] for o, r in occupied))  # small, read without the blob


def _moved(store: Backend, known: tuple[list[str], bytes], changed: set[str], eps: float, iris: dict[str, str],
           max_distance: float | None = None):
    """(boxes after ``changed`` moved, appeared or went: the others first, in their stored
    order; their AABBs; the changed boxes' relation pairs with every box; how many were kept)."""
    import numpy as np

    old_terms, blob = known
    old = np.frombuffer(blob, dtype="<f8").reshape(-1, 6)
    keep = np.array([k for k, x in enumerate(old_terms) if x not in changed], dtype=np.int64)
    fresh = boxes(store, iris, subjects=changed)
    for k in keep.tolist():  # iris of the kept boxes, for the regions' surfaces
        iris.setdefault(t.local_name(old_terms[k]), old_terms[k])
    if fresh:
        f_lo, f_hi = aabbs(fresh)
    else:
        f_lo = f_hi = np.zeros((0, 3))
    # What was or is inside a changed box is recomputed too, though it did not move: whether it
    # is on what the container stands on depends on the container (relations._resting).
    went = np.array([k for k, x in enumerate(old_terms) if x in changed], dtype=np.int64)
    held = contents(old[:, :3], old[:, 3:], np.concatenate([old[went, :3], f_lo]), np.concatenate([old[went, 3:], f_hi]), keep, eps)
    if len(held):
        changed.update(old_terms[k] for k in held.tolist())
        keep = np.setdiff1d(keep, held)
    lo = np.concatenate([old[keep, :3], old[held, :3], f_lo])
    hi = np.concatenate([old[keep, 3:], old[held, 3:], f_hi])
    box_terms = [old_terms[k] for k in keep] + [old_terms[k] for k in held.tolist()] + [iris[b.id] for b in fresh]
    pairs = pairs_against(lo, hi, np.arange(len(keep), len(box_terms)), eps, max_distance)
    return box_terms, lo, hi, pairs, len(keep)


def _triples(flat):  # a flat uint32 array (s, p, o, ...) -> an int64 (n, 3) numpy array
    import numpy as np

    return np.frombuffer(flat.tobytes(), dtype=np.uint32).reshape(-1, 3).astype(np.int64) if len(flat) else np.zeros((0, 3), np.int64)


def _with_kept(store: Backend, moved):
    """All relation pairs: the stored ones among the kept boxes (both ends kept, renumbered
    to their box index), and the changed boxes' new ones."""
    import numpy as np

    box_terms, lo, hi, pairs, n_kept = moved
    terms, flat = store.situation_ids(G.SITUATION)
    at = {term: k for k, term in enumerate(terms)}
    box_of = np.full(len(terms) + 1, -1, dtype=np.int64)  # term id -> kept box index
    for k, term in enumerate(box_terms[:n_kept]):
        box_of[at.get(term, len(terms))] = k
    triples = _triples(flat)
    s, o = box_of[triples[:, 0]], box_of[triples[:, 2]]
    ok = (s >= 0) & (o >= 0)
    p, s, o = triples[ok, 1], s[ok], o[ok]
    for name in pairs:
        mine = p == at.get(t.pmk(name), -1)
        pairs[name] = (np.concatenate([s[mine], pairs[name][0]]), np.concatenate([o[mine], pairs[name][1]]))
    return box_terms, lo, hi, pairs


DELTA_SHARE = 0.2  # a delta past this share of its part's whole write is folded into a new one


def _store_delta(store: Backend, tb: TBox, moved, changed: set[str], eps: float, iris: dict[str, str],
                 max_distance: float | None) -> int | None:
    """Store the changed boxes' facts as the parts' deltas (see Backend.situation_delta): the
    stored facts that involve a changed box or a placement region go, the changed boxes' new
    relations and every occupancy (cheap, and a region's can change when its surface moves)
    come. None when a whole write is needed instead: no parts yet, rules beyond property
    expansion on the spatial properties, a region that is also a box, or a delta grown past
    DELTA_SHARE of its part."""
    import numpy as np

    box_terms, lo, hi, new_pairs, n_kept = moved
    terms = store.situation_terms(G.SITUATION)
    if terms is None or store.situation_terms(G.INFERRED) != terms:
        return None
    region_list = rects(store, iris)
    region_terms = {iris[r.id] for r in region_list}
    if region_terms & set(box_terms):
        return None
    deltas = {g: store.situation_delta(g) for g in (G.SITUATION, G.INFERRED)}
    n_whole = len(terms) - (len(deltas[G.SITUATION][0]) if deltas[G.SITUATION] else 0)
    T = _Terms(terms)
    box_id = np.array([T.id(x) for x in box_terms], dtype=np.int64)
    dirty = np.array(sorted(k for k in map(T.get, changed | region_terms) if k is not None), dtype=np.int64)
    on_id = T.id(t.pmk("on"))
    mark = np.zeros(len(T) + 1, dtype=bool)  # term id -> dirty: a look-up, not a search per triple
    mark[dirty] = True
    now, on_facts = {}, []
    for g in (G.SITUATION, G.INFERRED):
        removed, added, size = _surviving(store, g, deltas[g], mark, on_id if g == G.SITUATION else None, on_facts)
        if len(removed) + len(added) > DELTA_SHARE * max(size, 1):
            return None
        now[g] = (removed, added)
    # every box's `on` pairs, for the occupancy: the kept facts' and the new ones
    kept = np.concatenate(on_facts + [now[G.SITUATION][1]])
    box_of = np.full(len(T) + 1, -1, dtype=np.int64)
    box_of[box_id] = np.arange(len(box_terms))
    on = kept[kept[:, 1] == on_id]
    on_pairs = list(zip(box_of[on[:, 0]].tolist(), box_of[on[:, 2]].tolist())) + \
        list(zip(new_pairs["on"][0].tolist(), new_pairs["on"][1].tolist()))
    ids = [t.local_name(x) for x in box_terms]
    occupied = occupancy(region_list, ids, lo, hi, on_pairs, eps)
    blocks = {T.id(t.pmk(name)): (box_id[i], box_id[j]) for name, (i, j) in new_pairs.items()}
    _add_occupancy(blocks, T, occupied, ids, box_id, iris)
    derived = _expanded(tb, T, blocks)
    if derived is None:
        return None
    computed, entailed = _computed_and_entailed(T, blocks, derived)
    for g, fresh in ((G.SITUATION, computed), (G.INFERRED, entailed)):
        removed, added = now[g]
        keys = np.union1d(_keys(T, [(added[:, 0], added[:, 1], added[:, 2])]), fresh)
        store.set_situation_delta(g, T[n_whole:], removed.astype("<u4").tobytes(), _pack(T, keys))
    store.set_boxes(box_terms, np.concatenate([lo, hi], axis=1).astype("<f8").tobytes())
    facts = store.part_count(G.SITUATION) - len(occupied)
    _set_meta(store, eps, max_distance, len(box_terms), facts, occupied, iris)
    return facts


def _add_occupancy(blocks: dict, terms: _Terms, occupied: list[tuple[str, str]], ids: list[str], box_id, iris: dict[str, str]) -> None:
    """The pmk:occupies block: (object, region) pairs as term ids; ``box_id``: box index -> term id."""
    import numpy as np

    if occupied:
        at = {b: k for k, b in enumerate(ids)}
        blocks[terms.id(t.pmk("occupies"))] = (np.asarray(box_id, dtype=np.int64)[[at[o] for o, _ in occupied]],
                                               np.array([terms.id(iris[r]) for _, r in occupied], dtype=np.int64))


def _expanded(tb: TBox, terms: _Terms, blocks: dict) -> list | None:
    """The entailments of the blocks by property expansion (super-properties, inverses,
    symmetry), as (s, p, o) blocks; None when a rule beyond that reads one of the properties."""
    from pmk_cli.reasoning.engine import property_expansion

    expansions = {p: property_expansion(tb, terms[p]) for p in blocks}
    if any(e is None for e in expansions.values()):
        return None
    return [(j, terms.id(q), i) if swapped else (i, terms.id(q), j)  # the fact itself is computed
            for p, (i, j) in blocks.items() for q, swapped in expansions[p] or () if (q, swapped) != (terms[p], False)]


def _computed_and_entailed(terms: _Terms, blocks: dict, derived: list):
    """Sorted keys of the computed facts and of the derived ones that are not also computed.
    Keys only now, when every term has its id: the key's radix is the number of terms."""
    import numpy as np

    computed = _keys(terms, [(i, p, j) for p, (i, j) in blocks.items()])
    return computed, (np.setdiff1d(_keys(terms, derived), computed, assume_unique=True) if derived else computed[:0])


def _surviving(store: Backend, g: G, old, mark, on_id: int | None, on_facts: list):
    """(indexes of the part's whole-write triples that no longer hold: gone with an earlier
    delta ``old`` or involving a dirty term; that delta's triples that still hold; the whole
    write's size). With ``on_id``, its surviving `on` triples are appended to ``on_facts``."""
    import numpy as np

    before = np.asarray(old[1], dtype=np.int64) if old else np.zeros(0, np.int64)
    added = _triples(old[2]) if old else np.zeros((0, 3), np.int64)
    gone, size = [before], 0
    for offset, flat in store.whole_chunks(g):  # a chunk at a time: bounded memory on huge parts
        whole = np.frombuffer(flat, dtype=np.uint32).reshape(-1, 3)
        out = mark[whole[:, 0]] | mark[whole[:, 2]]
        gone.append(np.nonzero(out)[0] + offset)
        if on_id is not None:
            rows = np.nonzero((whole[:, 1] == on_id) & ~out)[0]
            rows = rows[~np.isin(rows + offset, before)]
            on_facts.append(whole[rows].astype(np.int64))
        size += len(whole)
    return np.unique(np.concatenate(gone)), added[~(mark[added[:, 0]] | mark[added[:, 2]])], size


class _Terms(list):
    """The packed parts' term list, with an index."""

    def __init__(self, first: list[str]) -> None:
        super().__init__(first)
        self._at = {term: k for k, term in enumerate(first)}

    def get(self, term: str) -> int | None:
        return self._at.get(term)

    def id(self, term: str) -> int:
        if term not in self._at:
            self._at[term] = len(self)
            self.append(term)
        return self._at[term]


# A triple is packed as one int64 key (s * T + p) * T + o, T = the number of terms (a scene of
# over a million objects would overflow it: far beyond what the pairwise situation can hold).
def _keys(terms: _Terms, blocks: list):  # -> numpy int64 array
    import numpy as np

    size = np.int64(max(len(terms), 1))
    as64 = lambda a: np.asarray(a, dtype=np.int64)  # noqa: E731
    parts = [(as64(i) * size + as64(p)) * size + as64(j) for i, p, j in blocks]
    if not parts:
        return np.zeros(0, dtype=np.int64)
    keys = np.sort(np.concatenate(parts))  # sort + neighbour test: 5x faster than np.unique's hashing here
    return keys[np.concatenate(([True], keys[1:] != keys[:-1]))] if len(keys) else keys


def _pack(terms: _Terms, keys) -> bytes:
    import numpy as np

    size = np.int64(max(len(terms), 1))
    flat = np.stack([keys // (size * size), (keys // size) % size, keys % size], axis=1)
    return flat.astype("<u4").tobytes()


KEEP = object()  # keep the knowledge base's situation settings as they are


def update_situation(store: Backend, tb: TBox, changed: set[str] | None = None, max_distance: object = KEEP) -> int:
    """``changed``: the individuals whose boxes may differ (None: the ontology changed, all may).
    ``max_distance`` (metres, or None for no limit) changes the KB's setting for the stored
    situation; it stays for later writes."""
    settings = dict(store.meta("settings", {}) or {})  # type: ignore[call-overload]
    if max_distance is not KEEP and max_distance != settings.get("max_distance"):
        settings["max_distance"] = max_distance
        store.set_meta("settings", settings)
        changed = None  # every pair may be in or out now
    return store_situation(store, tb, changed=changed, max_distance=settings.get("max_distance"))
