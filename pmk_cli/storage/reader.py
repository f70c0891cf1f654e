"""Reading the knowledge base: one value per single-valued property, types, names, poses.

Everything here is look-ups through the backend's protocol on stored N-Triples terms: no
rdflib, no numpy, no reasoning, so that read commands start in milliseconds. :func:`opened` is
how every read family opens a knowledge base: a location, or a Reader already open (the
server's, loaded once and renewed when the backend's version changes).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from functools import cached_property
from typing import TypeVar, Union

from pmk_cli.commits import notice
from pmk_cli.errors import NotFoundError
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G, winners

HAS_POSE = t.pmk("hasPose")
HAS_SIZE = t.pmk("hasSize")
ASSERTED_IN = t.pmk("assertedIn")  # a scene object's file and entry (`pmk why` reads its lines)
POSE_KEYS = ("x", "y", "z", "qx", "qy", "qz", "qw")
SIZE_KEYS = ("dx", "dy", "dz")
WSUBJECT = t.pmk("WSubject")
# What each kind of name an argument takes is: its class, and how `pmk list` names the kind.
KINDS = {"object": (WSUBJECT, "objects"), "region": (t.pmk("PlacementRegion"), "regions"), "arm": (t.pmk("Arm"), "arms"),
         "robot": (t.pmk("Robot"), "robots"), "sensor": (t.pmk("Sensor"), "sensors"), "task": (t.pmk("Task"), "tasks")}


T = TypeVar("T")
KB = Union[str, None, "Reader"]  # what every read family takes: a location (None: the default) or an open Reader


def opened(kb: KB) -> AbstractContextManager[Reader]:
    """A cached Reader of the knowledge base at ``kb`` (read-only), closed afterwards; an open
    Reader is used as it is (without a generator's frame: the server's every answer passes here)."""
    return nullcontext(kb) if isinstance(kb, Reader) else _opened(kb)


@contextmanager
def _opened(kb: str | None) -> Iterator[Reader]:
    store = backends.open_read(kb)
    try:
        for name in changed_sources(store):
            notice(f"{name} changed since the knowledge base loaded it; the answers are of the version it loaded, "
                   "and the next write (any pmk assert) reads it again and re-reasons")
        yield Reader(store, cache=True)
    finally:
        store.close()


def changed_sources(store: Backend) -> list[str]:
    """The remembered lab and ontology files whose content on disk is not what the knowledge
    base loaded (a file that is not on this machine is not reported: a server KB's files may
    be another robot's)."""
    import hashlib
    import os

    out = []
    for entry in store.meta("ontologies", []) or []:  # type: ignore[union-attr]
        name, want = str(entry.get("name", "")), entry.get("file_sha256") or (
            entry.get("sha256") if entry.get("kind", "ontology") == "ontology" else None)
        if entry.get("bundled") or not want or not os.path.isabs(name):
            continue
        try:
            with open(name, "rb") as f:
                data = f.read()
        except OSError:
            continue
        changed = hashlib.sha256(data).hexdigest() != want
        for file, sha in entry.get("depends") or []:  # a lab's robot descriptions
            try:
                with open(file, "rb") as f:
                    changed = changed or hashlib.sha256(f.read()).hexdigest() != sha
            except OSError:
                continue
        if changed:
            out.append(name)
    return out


class Reader:
    """Look-ups over one open backend. With ``cache``, every (s, p) look-up is remembered, and
    so are the values built from them that every answer re-reads (a name's term, an
    individual's types, pose and size); :meth:`memo` keeps what the families build (the world
    model, a SPARQL index). For readers of a knowledge base that does not change under them
    (one command; the server, which makes a new Reader after each write, its own or another
    process's, seen by the backend's version)."""

    def __init__(self, store: Backend, cache: bool = False) -> None:
        self.store = store
        self._rows: dict[tuple[str, str], list[tuple[int, str]]] | None = {} if cache else None
        self._memo: dict[object, object] = {}

    def memo(self, key: object, make: Callable[[], T]) -> T:
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]  # type: ignore[return-value]

    def _kept(self, key: tuple[str, ...], make: Callable[[], T]) -> T:
        """make(), remembered when this Reader caches; made afresh otherwise (the write path's
        Reader reads what it is writing). A server answers a reach or a feasibility question
        from these in microseconds instead of a few dozen look-ups with precedence."""
        if self._rows is None:
            return make()
        memo = self._memo
        if key not in memo:
            memo[key] = make()
        return memo[key]  # type: ignore[return-value]

    @cached_property
    def single_valued(self) -> set[str]:
        return set(self.store.meta("single_valued", []))

    # ---- names ------------------------------------------------------------------------
    def resolve(self, name: str, what: str = "object") -> str:
        """The IRI term of an individual named by its local name (or a full IRI). A name in
        another letter case is taken when it names one individual; a miss suggests the close
        names of individuals of that kind ("did you mean PR5?")."""
        return self._kept(("resolve", name), lambda: self._resolve(name, what))  # a miss raises: not kept

    def _resolve(self, name: str, what: str) -> str:
        if name.startswith(("http://", "https://", "urn:")):
            term = t.iri(name)
            if self.store.objects(term, t.TYPE):
                return term
            matches: list[str] = []
        else:
            matches = self.store.lookup(name) or self.store.lookup_nocase(name)
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise NotFoundError(f"'{name}' names {len(matches)} individuals: {', '.join(m[1:-1] for m in matches)}",
                                hint="give the exact name or the full IRI")
        kind = KINDS.get(what)
        candidates = self.names(what) if kind else []
        close = close_names(name, candidates)
        listing = f"`pmk list {kind[1]}`" if kind else "`pmk list objects`"
        hint = f"did you mean {' or '.join(close)}? {listing} lists them" if close else f"{listing} lists them"
        raise NotFoundError(f"unknown {what} '{name}': the knowledge base has no individual of that name", hint=hint)

    def members(self, what: str) -> list[str]:
        """The terms of the individuals of one kind (KINDS), sorted; objects are those with a
        pose (a grasp part is a WSubject too, but nothing stands anywhere without a pose)."""
        found = {s for _, s in self.store.subjects(t.TYPE, KINDS[what][0])}
        if what == "object":
            found &= {s for _, s in self.store.subjects_with(HAS_POSE)}
        return sorted(found)

    def names(self, what: str) -> list[str]:
        return sorted({t.local_name(s) for s in self.members(what)})

    # ---- values -------------------------------------------------------------------------
    def rows(self, s: str, p: str) -> list[tuple[int, str]]:
        if self._rows is None:
            return self.store.objects(s, p)
        key = (s, p)
        if key not in self._rows:
            self._rows[key] = self.store.objects(s, p)
        return self._rows[key]

    def values(self, s: str, p: str) -> list[str]:
        """Every value (deduplicated, sorted); for a single-valued property, the winner."""
        rows = self.rows(s, p)
        if p in self.single_valued:
            return self._winner(rows)
        return sorted({o for _, o in rows})

    def _winner(self, rows: list[tuple[int, str]]) -> list[str]:
        won = winners((g, None, o) for g, o in rows)
        return [won[None]] if won else []

    def value(self, s: str, p: str) -> str | None:
        found = self.values(s, p)
        return found[0] if found else None

    def number(self, s: str, p: str) -> float | None:
        term = self.value(s, p)
        return None if term is None else t.number(term)

    def types(self, s: str) -> frozenset[str]:
        """Every type of s: the stored ones and their superclasses (implied types of scene
        individuals are not stored). Frozen: a cached Reader hands every caller the same set."""
        return self._kept(("types", s), lambda: self._types(s))

    def _types(self, s: str) -> frozenset[str]:
        direct = {o for _, o in self.rows(s, t.TYPE)}
        return frozenset(direct | self.store.supers(direct) if direct else direct)

    def asserted_types(self, s: str) -> list[str]:
        rows = self.rows(s, t.TYPE)
        for g in (G.ASSERTED, G.ONTOLOGY):
            found = sorted(o for gg, o in rows if gg == g and t.is_iri(o))
            if found:
                return found
        return []

    def pose(self, s: str, prop: str = HAS_POSE) -> tuple[tuple[float, float, float], tuple[float, float, float, float]] | None:
        """(position, quaternion) of s's pose node (a missing rotation: the identity)."""
        return self._kept(("pose", s, prop), lambda: self._pose(s, prop))

    def _pose(self, s: str, prop: str) -> tuple[tuple[float, float, float], tuple[float, float, float, float]] | None:
        node = self.value(s, prop)
        if node is None:
            return None
        nums = [self.number(node, t.pmk(k)) for k in POSE_KEYS]
        if any(v is None for v in nums[:3]):
            return None
        q = tuple(v if v is not None else d for v, d in zip(nums[3:], (0.0, 0.0, 0.0, 1.0)))
        return (nums[0], nums[1], nums[2]), q  # type: ignore[return-value]

    def size(self, s: str) -> tuple[float, float, float] | None:
        return self._kept(("size", s), lambda: self._size(s))

    def _size(self, s: str) -> tuple[float, float, float] | None:
        node = self.value(s, HAS_SIZE)
        if node is None:
            return None
        nums = [self.number(node, t.pmk(k)) for k in SIZE_KEYS]
        return None if any(v is None for v in nums) else tuple(nums)  # type: ignore[return-value]

    def label(self, term: str) -> str:
        if not t.is_iri(term):
            return str(t.value(term))
        labels = self.values(term, t.LABEL)
        return str(t.value(labels[0])) if labels else t.local_name(term)


def close_names(name: str, candidates: list[str]) -> list[str]:
    """Up to three candidates a typo away from ``name``, best first (letter case ignored); else
    those it begins (`in` for inside) or whose stem it shares (`can9` for can01, can02: the
    numbering of a kind of object), shortest first."""
    import difflib

    lowered = {c.lower(): c for c in candidates}
    word = name.lower()
    close = difflib.get_close_matches(word, list(lowered), n=3, cutoff=0.7)
    if not close:
        stem = word.rstrip("0123456789_-.")
        close = sorted((c for c in lowered if c != word and ((len(word) >= 2 and c.startswith(word)) or
                                                              (len(stem) >= 3 and stem != word and c.startswith(stem)))),
                       key=lambda c: (len(c), c))[:3]
    return [lowered[c] for c in close]
