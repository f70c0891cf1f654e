"""The storage protocol: the graphs of a knowledge base and the operations every backend gives.

Everything above storage (reasoning, situation, the world model, the families, the write path,
the server) reads and writes a knowledge base only through :class:`Backend`, so a second
backend (a SPARQL 1.1 server) is a new module beside :mod:`sqlite`, chosen by the location in
:mod:`backends`. Terms are N-Triples strings (:mod:`terms`); a row is ``(g, s, p, o, src)``,
``src`` naming what put it there (an asserted individual's id, ``#ontology``, ``#situation``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Iterator, Mapping, Sequence
from contextlib import AbstractContextManager
from enum import IntEnum
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from pmk_cli.errors import KBError

if TYPE_CHECKING:
    from array import array


class G(IntEnum):
    """The named graphs, which keep knowledge apart so that a re-assert replaces cleanly."""

    ONTOLOGY = 0  # the triples of the ontology files, as parsed
    CLOSURE = 1  # their OWL 2 RL entailments
    ASSERTED = 2  # what scenes said, one src per individual
    INFERRED = 3  # the asserted individuals' entailments (src: the individual, or #situation)
    SITUATION = 4  # the spatial facts computed from the boxes (packed, see packed.py)
    TEMPORAL = 5  # episodes of those facts over stamped assertions


GRAPH_IRI = {g: f"https://w3id.org/pmk/graph/{g.name.lower()}" for g in G}
# Which graph's value wins for a single-valued property (first wins).
PRECEDENCE = (G.ASSERTED, G.INFERRED, G.ONTOLOGY, G.CLOSURE, G.SITUATION, G.TEMPORAL)
SITUATION_SRC = "#situation"
SITUATION_PARTS = (G.SITUATION, G.INFERRED)  # the graphs with a packed part
Row = tuple[int, str, str, str, str]  # g, s, p, o, src

_RANK = {int(g): i for i, g in enumerate(PRECEDENCE)}


def winners(rows: Iterable[tuple[int, object, str]]) -> dict:
    """key -> the value of the highest-precedence graph (ties: the least value), from
    (g, key, o) rows: one value per single-valued property, as every answer shows."""
    best: dict = {}
    for g, key, o in rows:
        ranked = (_RANK[g], o)
        held = best.get(key)
        if held is None or ranked < held:
            best[key] = ranked
    return {key: o for key, (_, o) in best.items()}


class KBAppeared(KBError):
    """Another process created the knowledge base first: retry on the existing one."""


class WriteConflict(KBError):
    """Another writer committed (to a server KB) after this one read it: re-read, then redo."""


class Backend(Protocol):
    """An open knowledge base. Reads never see half a write; writes happen inside
    :meth:`transaction`, all or nothing."""

    path: Path  # where it is (shown in answers and errors)
    writable: bool
    # what the last committed transaction changed: (subjects whose rows changed, terms at an end
    # of a changed packed situation fact), None for everything; see dataset.touched_quads
    last_touched: tuple[frozenset[str], frozenset[str]] | None

    # ---- life ----------------------------------------------------------------------------
    def close(self) -> None: ...
    def transaction(self) -> AbstractContextManager[None]: ...
    def snapshot(self) -> AbstractContextManager[None]:
        """Reads inside see one committed state (a long read, such as the SPARQL index's dump)."""
    def version(self) -> object:
        """A token that changes whenever anyone (this process or another) commits a write."""
    def generation(self) -> str | None:
        """A token of the last committed write, persistent (unlike :meth:`version`): derived
        stores (the SPARQL index) compare it to know whether they are current."""
    def integrity(self) -> str:
        """'ok', or what the backend's own check found damaged."""

    # ---- bookkeeping (JSON values) ---------------------------------------------------------
    def meta(self, key: str, default: object = None) -> object: ...
    def set_meta(self, key: str, value: object) -> None: ...

    # ---- quads: reads --------------------------------------------------------------------
    def objects(self, s: str, p: str) -> list[tuple[int, str]]:
        """(g, o) of the rows s p ?o."""
    def objects_src(self, s: str, p: str) -> list[tuple[int, str, str]]:
        """(g, src, o) of the rows s p ?o."""
    def objects_many(self, subjects: Sequence[str], p: str) -> dict[str, list[tuple[int, str]]]: ...
    def subjects(self, p: str, o: str) -> list[tuple[int, str]]:
        """(g, s) of the rows ?s p o; for rdf:type, the members of o's subclasses too (a scene
        individual stores only its most specific types)."""
    def subjects_src(self, p: str, o: str) -> list[tuple[int, str, str]]:
        """(g, src, s) of the rows ?s p o, as stored (no subclass members)."""
    def subjects_with(self, p: str) -> list[tuple[int, str]]: ...
    def predicate_rows(self, predicates: Sequence[str], pairs: Mapping[str, Collection[str]] | None = None,
                       count: bool = False) -> list[tuple[int, str, str, str]]:
        """(g, s, p, o) of every row whose predicate is one of ``predicates``, or a key of
        ``pairs`` and whose object is one of that key's values; with ``count``, how many."""
    def rows_for_subjects(self, subjects: Sequence[str], graphs: Sequence[G] | None = None) -> list[tuple[int, str, str, str]]: ...
    def quads_for_subjects(self, subjects: Sequence[str], graphs: Sequence[G] | None = None) -> list[Row]: ...
    def supers(self, classes: Iterable[str]) -> set[str]:
        """Every stored superclass of ``classes``."""
    def graph_rows(self, graph: G) -> list[tuple[str, str, str, str]]:
        """(s, p, o, src) of one graph, its packed part included."""
    def all_rows(self) -> Iterator[tuple[int, str, str, str]]:
        """(g, s, p, o) of every graph, packed parts and episodes included."""
    def quads(self, graphs: Sequence[G], skip_src: str | None = None) -> Iterator[Row]:
        """The stored rows of ``graphs`` (no packed part) but those of ``skip_src``, sorted by
        g, src, s, p, o."""
    def count(self, graph: G | None = None) -> int: ...
    def sources(self, graph: G) -> list[str]: ...

    # ---- quads: writes -------------------------------------------------------------------
    def insert(self, rows: Iterable[Row]) -> None: ...
    def rows_of_sources(self, graph: G, sources: Sequence[str]) -> dict[str, set[tuple[str, str, str]]]: ...
    def delete_src(self, graph: G, sources: Sequence[str]) -> None: ...
    def clear(self, graph: G) -> None: ...

    # ---- names: local name -> IRI, per src -----------------------------------------------
    def add_names(self, rows: Iterable[tuple[str, str, str]]) -> None: ...
    def delete_names(self, sources: Sequence[str]) -> None: ...
    def lookup(self, name: str) -> list[str]: ...
    def lookup_nocase(self, name: str) -> list[str]:
        """The terms named ``name`` in any letter case."""
    def lookup_many(self, names: Sequence[str]) -> dict[str, list[str]]: ...

    # ---- episodes (TEMPORAL) -------------------------------------------------------------
    def episodes(self, open_only: bool = False) -> list[tuple[int, str, str, str, float, float | None]]: ...
    def open_episodes(self, rows: Iterable[tuple[str, str, str, float]]) -> None: ...
    def close_episodes(self, ids: Iterable[int], end: float) -> None: ...
    def add_episodes(self, rows: Iterable[tuple[str, str, str, float, float | None]]) -> None:
        """Restore closed or open episodes (s, p, o, start, end) as they were exported."""
    def last_stamp(self) -> float | None: ...
    def episode_triples(self, ids: Collection[int] | None = None) -> Iterator[tuple[str, str, str]]:
        """The episodes as pmk:Episode nodes' triples (only those of ``ids``, if given)."""

    # ---- the packed situation (see packed.py) -------------------------------------------
    def set_situation(self, graph: G, terms: Sequence[str], triples: bytes) -> None: ...
    def set_situation_delta(self, graph: G, terms: Sequence[str], removed: bytes, added: bytes) -> None: ...
    def situation_terms(self, graph: G) -> list[str] | None: ...
    def situation_delta(self, graph: G) -> tuple[list[str], array, array] | None: ...
    def situation_ids(self, graph: G) -> tuple[list[str], array]: ...
    def situation_where(self, graph: G, test: Callable):
        """(terms, the triples of one packed part that ``test`` keeps): numpy (n, 3) uint32
        arrays; ``test`` maps such an array to a mask of its rows."""
    def subject_ids(self, graph: G, subject: str) -> tuple[list[str], array]: ...
    def situation_triples(self, graph: G) -> list[tuple[str, str, str]]: ...
    def whole_chunks(self, graph: G) -> Iterator[tuple[int, array]]: ...
    def part_count(self, graph: G) -> int: ...
    def set_boxes(self, terms: Sequence[str], aabbs: bytes) -> None: ...
    def boxes(self) -> tuple[list[str], bytes] | None: ...
