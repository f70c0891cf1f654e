"""The read side of the situation: `pmk query spatial`, and the stored facts and occupancy
that the other families read (a subject's run of the packed parts, not the whole situation)."""

from __future__ import annotations

from dataclasses import dataclass

from pmk_cli.bounds import RANGE, TOLERANCE, check
from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.results import Result, Table
from pmk_cli.situation.layout import boxes, frame_pose
from pmk_cli.situation.relations import DEFAULT_EPS
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G
from pmk_cli.storage.reader import KB, opened


def stored_facts(store: Backend, predicates: set[str], subject: str | None = None) -> list[tuple[str, str, str]]:
    """The stored situation's (s, p, o) terms for the given predicate terms (computed and
    entailed parts alike); with ``subject``, only that subject's run of each part is read
    (the parts are sorted by subject), so the answer costs no more on a huge scene."""
    out: list[tuple[str, str, str]] = []
    for graph in (G.SITUATION, G.INFERRED):
        terms, flat = store.subject_ids(graph, subject) if subject else store.situation_ids(graph)
        want = {k for k, term in enumerate(terms) if term in predicates}
        if want:
            out.extend((terms[s], terms[p], terms[o]) for s, p, o in zip(flat[0::3], flat[1::3], flat[2::3]) if p in want)
    return out


def stored_boxes(store: Backend) -> dict[str, tuple[list[float], list[float]]]:
    """Each physical object's AABB (lo, hi) as the stored situation was computed from it: what
    `pmk why` shows a relation's figures of, so the figures and the stored facts cannot differ."""
    import sys
    from array import array

    kept = store.boxes()
    if not kept:
        return {}
    terms, data = kept
    flat = array("d", data)
    if sys.byteorder == "big":
        flat.byteswap()  # written little-endian (<f8)
    return {term: (list(flat[6 * k:6 * k + 3]), list(flat[6 * k + 3:6 * k + 6])) for k, term in enumerate(terms)}


def stored_occupancy(store: Backend) -> list[tuple[str, str]] | None:
    """(object, region) IRI terms of the stored occupancy; None for a KB that predates it."""
    rows = store.meta("occupancy")
    return None if rows is None else [(o, r) for o, r in rows]  # type: ignore[union-attr]


def query_spatial(path: KB, subject: str | None = None, relation: str | None = None,
                  obj: str | None = None, eps: float | None = None, frame: str | None = None,
                  max_distance: float | None = None, iri: bool = False, prob: Chance | None = None) -> Result:
    """The stored situation, filtered; recomputed from the boxes only when the question
    differs from what was stored (another eps, frame or distance limit). With ``prob``, each
    relation with how likely it is (uncertainty.md)."""
    from pmk_cli.situation.relations import RELATIONS

    if relation is not None and relation not in RELATIONS:
        raise UsageError(f"unknown relation '{relation}'; choose one of {', '.join(RELATIONS)}")
    if prob is not None:
        return _likely(path, subject, relation, obj, eps, frame, max_distance, iri, prob)
    for flag, value, bound in (("--eps", eps, TOLERANCE), ("--max-distance", max_distance, RANGE)):
        why = None if value is None else check(value, bound)
        if why:
            raise UsageError(f"{flag}: {why}")
    with opened(path) as view:
        store = view.store
        want = {name: view.resolve(name) for name in (subject, obj) if name}
        stored = store.meta("situation", {}) or {}
        if (eps is None or eps == stored.get("eps")) and frame is None and max_distance == stored.get("max_distance"):
            # with --subject, only that subject's run of the packed part is read
            terms, flat = store.subject_ids(G.SITUATION, want[subject]) if subject else store.situation_ids(G.SITUATION)
            names = {k: r for k, term in enumerate(terms) for r in RELATIONS if term == t.pmk(r)}
            facts = [(terms[s], names[p], terms[o]) for s, p, o in zip(flat[0::3], flat[1::3], flat[2::3]) if p in names]
        else:
            from pmk_cli.situation.relations import relations

            iris: dict[str, str] = {}
            objs = boxes(store, iris)
            pose = None
            if frame and frame != "world":
                pose = frame_pose(view, frame)
                if not pose:
                    raise NotFoundError(f"unknown frame '{frame}': the knowledge base knows no pose for it",
                                        hint="use 'world' or the id of a sensor, arm or object with a pose")
            found = relations(objs, DEFAULT_EPS if eps is None else eps, pose, max_distance)
            facts = [(iris[f.subject], f.relation, iris[f.object]) for f in found]
    if subject:
        facts = [f for f in facts if f[0] == want[subject]]
    if obj:
        facts = [f for f in facts if f[2] == want[obj]]
    if relation:
        facts = [f for f in facts if f[1] == relation]
    name = (lambda term: t.lexical(term)) if iri else t.local_name
    rows = sorted((name(s), r, name(o)) for s, r, o in facts)
    data = [{"subject": s, "relation": r, "object": o} for s, r, o in rows]
    return Result(data, [Table(["subject", "relation", "object"], [list(r) for r in rows])])


@dataclass(frozen=True)
class Chance:
    """How a probability is asked for (uncertainty.md): at least ``min_prob`` to be listed
    (or to count as true), from ``samples`` draws of a generator seeded with ``seed``."""

    min_prob: float = 0.05
    samples: int = 1000
    seed: int = 0

    def problem(self) -> str | None:
        if not 0.0 <= self.min_prob <= 1.0:
            return f"--min-prob: {self.min_prob:g} is not a probability (0 to 1)"
        if not 10 <= self.samples <= 1_000_000:
            return f"--samples: {self.samples} is outside 10..1,000,000"
        return None


def _likely(path: KB, subject, relation, obj, eps, frame, max_distance, iri: bool, prob: Chance) -> Result:
    from pmk_cli.situation.likely import probabilities

    why = prob.problem()
    if why:
        raise UsageError(why)
    if frame not in (None, "world") or max_distance is not None:
        raise UsageError("--prob answers in the world frame, every pair: leave out --frame and --max-distance")
    with opened(path) as view:
        store = view.store
        want = {name: view.resolve(name) for name in (subject, obj) if name}
        stored = store.meta("situation", {}) or {}
        found = probabilities(store, float(stored.get("eps", DEFAULT_EPS) if eps is None else eps), prob.samples, prob.seed)
    name = (lambda term: t.lexical(term)) if iri else t.local_name
    rows = sorted((name(s), r, name(o), round(p, 4)) for s, r, o, p in found
                  if p >= prob.min_prob and (not subject or s == want[subject]) and (not obj or o == want[obj])
                  and (not relation or r == relation))
    data = [{"subject": s, "relation": r, "object": o, "probability": p} for s, r, o, p in rows]
    return Result(data, [Table(["subject", "relation", "object", "probability"], [list(r) for r in rows],
                               title=f"spatial relations with probability >= {prob.min_prob:g} ({prob.samples} draws, seed {prob.seed})")])
