"""Temporal context (TemporalContext; Allen's interval algebra): episodes of spatial facts over
stamped assertions.

Each stamped step (a scene's `stamp`, a message's header stamp) gives the spatial facts of
that moment; a fact that starts holding opens an episode, one that stops holding closes it at
that stamp. `pmk query temporal` lists the episodes, `--at T` the facts that held at T, and
`--allen E1 E2` the Allen relation between two episodes (an open episode ends at +inf).
"""

from __future__ import annotations

import math

from pmk_cli.bounds import STAMP, check
from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.results import Result, Table
from pmk_cli.situation.relations import DEFAULT_EPS, RELATIONS, Box, relation_pairs
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend
from pmk_cli.storage.reader import KB, opened

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]


def _facts(boxes: list[Box], iris: dict[str, str]) -> set[tuple[str, str, str]]:
    out = set()
    for name, (ii, jj) in relation_pairs(boxes, DEFAULT_EPS).items():
        p = t.pmk(name)
        out.update((iris[boxes[i].id], p, iris[boxes[j].id]) for i, j in zip(ii.tolist(), jj.tolist()))
    return out


def record(store: Backend, before: list[Box], after: list[Box], iris: dict[str, str],
           steps: list[tuple[float, dict[str, Pose]]]) -> list[str]:
    """Advance the episodes through ``steps`` (stamp, IRI -> world pose of what moved), in
    time order, from the boxes as they were ``before`` this assertion (sizes from ``after``).
    Returns warnings (steps older than what is recorded are not replayed)."""
    warnings: list[str] = []
    last = store.last_stamp()
    sizes = {b.id: b for b in after}
    state = {b.id: b for b in before if b.id in sizes}
    names = {iri: name for name, iri in iris.items()}
    current = {(s, p, o): i for i, s, p, o, _start, _end in store.episodes(open_only=True)}
    facts: set[tuple[str, str, str]] | None = None
    for stamp, poses in sorted(steps, key=lambda s: s[0]):
        if last is not None and stamp < last:
            warnings.append(f"stamp {stamp} is older than the latest episode change ({last}): not added to the episodes")
            continue
        moved = False
        for iri, (position, orientation) in poses.items():
            name = names.get(iri)
            if name in sizes:
                box = Box(name, position, sizes[name].size, orientation)
                moved = moved or state.get(name) != box
                state[name] = box
        last = stamp
        if not moved and facts is not None:  # a message that moves nothing changes no fact
            continue
        facts = _facts(sorted(state.values(), key=lambda b: b.id), iris)
        ended, started = [i for f, i in current.items() if f not in facts], sorted(facts - set(current))
        if ended or started:
            store.close_episodes(ended, stamp)
            store.open_episodes([(s, p, o, stamp) for s, p, o in started])
            current = {(s, p, o): i for i, s, p, o, _start, _end in store.episodes(open_only=True)}
    return warnings


# Allen's thirteen relations, pmk's property names (temporallyContains: `contains` is spatial).
def allen(a: tuple[float, float], b: tuple[float, float]) -> str:
    (s1, e1), (s2, e2) = a, b
    if e1 < s2:
        return "before"
    if e2 < s1:
        return "after"
    if e1 == s2 and s1 < e1:
        return "meets"
    if e2 == s1 and s2 < e2:
        return "metBy"
    if s1 == s2 and e1 == e2:
        return "equals"
    if s1 == s2:
        return "starts" if e1 < e2 else "startedBy"
    if e1 == e2:
        return "finishes" if s1 > s2 else "finishedBy"
    if s2 < s1 and e1 < e2:
        return "during"
    if s1 < s2 and e2 < e1:
        return "temporallyContains"
    return "overlaps" if s1 < s2 else "overlappedBy"


def query_temporal(path: KB, at: float | None = None, between: tuple[str, str] | None = None) -> Result:
    if at is not None and check(at, STAMP):
        raise UsageError(f"--at: {check(at, STAMP)}")
    with opened(path) as reader:
        rows = reader.store.episodes()
    episodes = [{"id": f"e{i}", "subject": t.local_name(s), "relation": t.local_name(p), "object": t.local_name(o),
                 "start": start, "end": end} for i, s, p, o, start, end in rows if t.local_name(p) in RELATIONS]
    episodes.sort(key=lambda e: (e["subject"], e["relation"], e["object"], e["start"]))
    if between:
        found = {e["id"]: e for e in episodes}
        missing = [x for x in between if x not in found]
        if missing:
            raise NotFoundError(f"unknown episode {missing[0]}", hint="list them with `pmk query temporal`")
        a, b = (found[x] for x in between)
        span = lambda e: (e["start"], math.inf if e["end"] is None else e["end"])  # noqa: E731
        relation = allen(span(a), span(b))
        data = {"first": a["id"], "second": b["id"], "relation": relation}
        return Result(data, [Table(["first", "relation", "second"], [[a["id"], relation, b["id"]]])])
    if at is not None:
        held = [e for e in episodes if e["start"] <= at and (e["end"] is None or at < e["end"])]  # type: ignore[operator]
        facts = [{"subject": e["subject"], "relation": e["relation"], "object": e["object"]} for e in held]
        return Result(facts, [Table(["subject", "relation", "object"], [list(f.values()) for f in facts], title=f"facts at {at}")])
    table = Table(["id", "subject", "relation", "object", "start", "end"],
                  [[e["id"], e["subject"], e["relation"], e["object"], e["start"], e["end"]]
                   for e in episodes])
    warnings = [] if episodes else ["no episodes: assert stamped scenes or messages (a `stamp`, a header stamp)"]
    return Result(episodes, [table], warnings=warnings)
