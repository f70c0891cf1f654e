"""The SPARQL index of a write's state made from the index of an earlier state and what the
writes between changed (the log of :mod:`log`), instead of from every quad: a query right
after a write of ten moved objects costs milliseconds of index work, not a reload of the
whole knowledge base (seconds at 1,000 objects).

Crash-safe and safe for concurrent readers as the full build is: a published index folder is
never opened for writing (RocksDB's read-only opens of it by other processes would see
undefined states); it is checkpointed (``Store.backup``: hard links to its immutable files) to
a private ``.building`` folder, the delta is applied there, and the folder is renamed to the new
generation's token. Whatever fails (no log, a broken chain, an earlier index of another format,
a delta too big to be worth it, the earlier index swept away meanwhile) leaves the full build
to :mod:`sparql`: never a wrong answer.

What changes, given what the writes changed (:class:`log.Change`):

- the quads of each changed row's (s, p, o) in its graph and the union graph (all of (s, p)
  for a single-valued property or rdf:type, whose implied types are in INFERRED too; see
  :func:`patterns`): the index's are compared with the current ones (:func:`dataset.subject_quads`,
  and the packed facts that match in the graphs rows and a packed part share), and only the
  difference is deleted and inserted;
- each packed triple that changed, in its part's graphs, unless a row of that graph holds it.

A partial index (sparql._part: the dataset's quads some keys match) is followed the same way
(:func:`follow_part`), by the same plan's quads the keys match.
"""

from __future__ import annotations

import os
import re
import shutil
import uuid
from dataclasses import dataclass
from pathlib import Path

from pmk_cli.storage import dataset
from pmk_cli.storage.dataset import MIXED, SPATIAL_EXTRA, UNION, Quad
from pmk_cli.storage.delta.log import Change, Key
from pmk_cli.storage.protocol import GRAPH_IRI, Backend, G
from pmk_cli.storage.terms import TYPE

# A quad in a graph no query's dataset names: which index this is. Format 2 keeps the knowledge
# base's blank node labels (loaded by parse + extend, not renamed by the store's loader), so
# that a delta's quads name the same blank nodes as the index's.
FORMAT_GRAPH = "https://w3id.org/pmk/graph/index"
FORMAT = ("<urn:pmk:index>", "<urn:pmk:format>", '"2"')
FORMAT_LINE = f"{FORMAT[0]} {FORMAT[1]} {FORMAT[2]} <{FORMAT_GRAPH}> .\n"
PACKED = {int(G.SITUATION): (GRAPH_IRI[G.SITUATION],), int(G.INFERRED): (GRAPH_IRI[G.INFERRED], SPATIAL_EXTRA)}
MIN_BUDGET = 50000  # quads a delta may change, at least; past a quarter of the KB, a rebuild is as cheap


@dataclass
class Plan:
    """What to do to the earlier index, all read from the knowledge base in one state."""

    token: str  # the state's generation
    base: str  # the earlier index's
    keys: dict[str, set[Key]]  # graph IRI -> the (s, p, o) patterns (None: any) whose quads there are redone
    rows: set[Quad]  # their quads now
    adds: list[Quad]  # changed packed facts that hold now
    removes: list[Quad]  # and those that no longer do


def follow(store: Backend, root: Path) -> str | None:
    """Build ``root/<generation>`` from the newest index in ``root`` that the log reaches;
    its token, or None when it cannot (the caller builds the index whole)."""
    since = getattr(store, "changes_since", None)
    if since is None:
        return None
    have = {p.name for p in root.iterdir() if re.fullmatch(r"[0-9a-f]{32}", p.name)}
    with store.snapshot():
        token = store.generation()
        found = since(have, token) if have and token else None
        plan = _plan(store, token, *found) if found else None
    if plan is None:
        return None
    building = root / f"{token}.{uuid.uuid4().hex[:8]}.building"
    try:
        import pyoxigraph as ox

        ox.Store.read_only(str(root / plan.base)).backup(str(building))
        index = ox.Store(str(building))
        if not _is_current_format(index):
            return None
        _apply(index, plan)
        index.flush()
        del index
        try:
            os.rename(building, root / token)
        except OSError:  # another process made it first: theirs serves
            pass
        return token if (root / token).is_dir() else None
    except Exception:  # noqa: BLE001 - the full build is always right: fall back to it, whatever failed
        return None
    finally:
        shutil.rmtree(building, ignore_errors=True)


def follow_part(store: Backend, root: Path, bases: dict[str, tuple[Path, dict]]) -> Path | None:
    """A partial index of the store's state (sparql._part: the dataset's quads that its keys
    match) made from one of an earlier state by the writes' log, as :func:`follow` makes the
    whole index: the same plan, of only the quads the keys match (a filter of quads commutes
    with the plan's deletes and inserts). ``bases``: an earlier state's token -> (its partial
    index's folder, that folder's keys.json). The new folder, or None (the caller makes the
    partial index from the knowledge base)."""
    import json

    since = getattr(store, "changes_since", None)
    if since is None or not bases:
        return None
    with store.snapshot():
        token = store.generation()
        found = since(set(bases), token) if token else None
        plan = _plan(store, token, *found) if found else None
    if plan is None:
        return None
    folder, about = bases[plan.base]
    keys = {(k[0], k[1]) for k in about["keys"]}

    def wanted(q: Quad) -> bool:
        return (q[2], None) in keys or (q[2], q[3]) in keys
    plan = Plan(plan.token, plan.base, plan.keys, {q for q in plan.rows if wanted(q)},
                [q for q in plan.adds if wanted(q)], [q for q in plan.removes if wanted(q)])
    name = f"{token}-{folder.name.split('-', 1)[1]}"
    building = root / f"{name}.{uuid.uuid4().hex[:8]}.building"
    try:
        import pyoxigraph as ox

        building.mkdir()
        ox.Store.read_only(str(folder / "store")).backup(str(building / "store"))
        index = ox.Store(str(building / "store"))
        _apply(index, plan)
        index.flush()
        count = len(index)
        del index
        (building / "keys.json").write_text(json.dumps({**about, "count": count}))
        try:
            os.rename(building, root / name)
        except OSError:  # another process made it first: theirs serves
            pass
        return root / name if (root / name).is_dir() else None
    except Exception:  # noqa: BLE001 - the partial index made from the KB is always right: fall back to it
        return None
    finally:
        shutil.rmtree(building, ignore_errors=True)


def patterns(store: Backend, rows: dict[int, set[Key]]) -> dict[str, set[Key]]:
    """Graph IRI -> the patterns whose quads there can differ when the rows of ``rows`` (graph
    -> keys) were inserted or deleted: a named graph's own rows; in INFERRED, a subject's
    implied types when a type of it changed; in the union graph the row's (s, p, o), or all of
    (s, p) where one value is chosen (a single-valued property) or types are implied."""
    single = set(store.meta("single_valued", []) or [])  # type: ignore[arg-type]
    out: dict[str, set[Key]] = {UNION: set()}
    for g, keys in rows.items():
        out.setdefault(GRAPH_IRI[G(g)], set()).update(keys)
        for s, p, o in keys:
            whole = p is None or p == TYPE or p in single
            out[UNION].add((s, p, None) if whole else (s, p, o))
            if p is None or p == TYPE:  # (an episode's node has its type too)
                out.setdefault(GRAPH_IRI[G.INFERRED], set()).add((s, TYPE, None))
    return {gi: keys for gi, keys in out.items() if keys}


def _matches(q: Quad, keys: set[Key]) -> bool:
    _g, s, p, o = q
    return (s, p, o) in keys or (s, p, None) in keys or (s, None, None) in keys


def _plan(store: Backend, token: str, base: str, change: Change) -> Plan | None:
    keys = patterns(store, change.rows)
    rows = _redone(store, keys)
    packed = _packed(store, keys, change)
    if packed is None:
        return None
    adds, removes = packed
    if len(rows) + len(adds) + len(removes) + sum(map(len, keys.values())) > max(MIN_BUDGET, store.count() // 4):
        return None
    return Plan(token, base, keys, rows, adds, removes)


def difference(before: Backend, after: Backend, change: Change) -> tuple[set[Quad], set[Quad]] | None:
    """(quads gone, quads added) from ``before``'s dataset to ``after``'s, where ``change`` is
    what the writes between them changed (the same plan as a file index's delta, with
    ``before`` in the index's place): what a server KB's public graphs must delete and insert.
    It reads only the rows the change names and the changed packed facts it already holds, not
    every touched packed fact of both states (:func:`dataset.touched_difference`). None when
    no delta says it (then compare the touched quads)."""
    keys = patterns(after, change.rows)
    packed = _packed(after, keys, change)
    if packed is None:
        return None
    adds, removes = packed
    old, now = _redone(before, keys), _redone(after, keys)
    return (old - now) | set(removes), (now - old) | set(adds)


def _redone(store: Backend, keys: dict[str, set[Key]]) -> set[Quad]:
    """The quads of ``store`` that the patterns ``keys`` (graph IRI -> patterns) match."""
    subjects = {k[0] for group in keys.values() for k in group}
    every = {k for group in keys.values() for k in group}
    rows = {q for batch in dataset.subject_quads(store, subjects, every) for q in batch if q[0] in keys and _matches(q, keys[q[0]])}
    # where rows and a packed part share a graph, the part's facts that match are that graph's quads too
    mixed = {gi: {k[0] for k in keys.get(gi, ())} & set(store.situation_terms(g) or ()) if store.part_count(g) else set()
             for gi, g in MIXED.items()}
    if any(mixed.values()):
        rows |= {q for batch in dataset.situation_quads(store, (), set().union(*mixed.values()), [MIXED[gi] for gi in mixed if mixed[gi]])
                 for q in batch if q[0] in MIXED and _matches(q, keys.get(q[0], set()))}
    return rows


def _packed(store: Backend, keys: dict[str, set[Key]], change: Change) -> tuple[list[Quad], list[Quad]] | None:
    """(packed facts to add, to remove) of ``change``, but those redone with the rows of
    ``keys``; None when one is an implied type (no delta is worth the care)."""
    adds: list[Quad] = []
    removes: list[Quad] = []
    for g, ops in change.packed.items():
        for (s, p, o), holds in ops.items():
            for gi in PACKED[g]:
                q = (gi, s, p, o)
                if not (gi in MIXED and _matches(q, keys.get(gi, set()))):  # else redone with the rows
                    (adds if holds else removes).append(q)
    shared = sorted({q[2] for q in removes if q[0] in MIXED})
    if TYPE in shared:  # implied types are not rows: never a spatial fact, so no delta is worth the care
        return None
    if shared:  # a fact gone from a part stays where a row of the same graph holds it
        held = {(GRAPH_IRI[G(g)], s, p, o) for g, s, p, o in store.predicate_rows(shared)}
        removes = [q for q in removes if q not in held]
    return adds, removes


def _apply(index, plan: Plan) -> None:
    """The plan, on the (private) copy of the earlier index: removals first (a quad removed and
    added again, written differently, is then there once)."""
    import pyoxigraph as ox

    terms = _terms({x for group in plan.keys.values() for k in group for x in k if x is not None})
    held = {}
    for gi, group in plan.keys.items():
        graph = ox.NamedNode(gi)
        for s, p, o in group:
            for q in index.quads_for_pattern(terms[s], terms[p] if p else None, terms[o] if o else None, graph):
                held[(gi, str(q.subject), str(q.predicate), str(q.object))] = q
    for key, q in held.items():
        if key not in plan.rows:
            index.remove(q)
    for q in _quads(plan.removes):
        index.remove(q)
    index.extend(_quads([q for q in plan.rows if q not in held] + plan.adds))


def _quads(quads: list[Quad]) -> list:
    """Oxigraph quads of ours, parsed: blank nodes keep their labels (the store's loaders rename them)."""
    import pyoxigraph as ox

    text = "".join(f"{s} {p} {o} <{g}> .\n" for g, s, p, o in quads)
    return list(ox.parse(text.encode(), format=ox.RdfFormat.N_QUADS)) if quads else []


def _terms(values: set[str]) -> dict[str, object]:
    """N-Triples terms (subjects: IRIs, blank nodes) as Oxigraph terms."""
    ordered = sorted(values)
    parsed = _quads([(FORMAT_GRAPH, "<urn:pmk:t>", "<urn:pmk:t>", x) for x in ordered])
    return {x: q.object for x, q in zip(ordered, parsed)}


def _is_current_format(index) -> bool:
    import pyoxigraph as ox

    want = next(iter(_quads([(FORMAT_GRAPH, *FORMAT)])))
    return any(True for _ in index.quads_for_pattern(want.subject, want.predicate, want.object, ox.NamedNode(FORMAT_GRAPH)))
