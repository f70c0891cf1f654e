"""`pmk kb check`: is a knowledge base whole and consistent? The backend's own integrity check,
then what pmk's readers rely on: every asserted individual has a name, a type and a pose with
x, y, z, the packed situation decodes with in-range indexes, and it holds what the boxes give;
then the inconsistencies its metadata keeps: the ontology's own (written with its closure) and
the asserted scenes' (kept current by every write, :func:`pmk_cli.assertion.closure.close`).
`pmk assert --json`, `pmk kb check` and `pmk ontology check` list them in one shape: {"rule",
"message", "nodes", "part": "ontology" | "scenes"}."""

from __future__ import annotations

import re
from collections.abc import Callable

from pmk_cli.errors import KBDamaged
from pmk_cli.results import Result, Table
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.protocol import Backend, G

Differences = Callable[[Backend], list[str]]
Finding = dict[str, object]
RULE_NAME = re.compile(r"[a-z]+-[a-z0-9]+")
PUBLIC = ("rule", "message", "nodes")


def check_kb(path: str | None, situation: Differences | None = None) -> Result:
    """Open, count, and verify: SQLite's integrity check, the schema, that every asserted
    individual has a type, a pose with x, y, z and a name, that the packed situation decodes
    with in-range indexes, and, with ``situation`` (how the stored situation differs from the
    one its facts give: the situation layer's, above this one), that it holds what the boxes
    give. Answer False (exit 1) when something is wrong."""
    target = kb_path(path)
    try:
        return _check(target, backends.open_read(path), situation)
    except KBDamaged as exc:
        damaged = exc
    except Exception as exc:  # damage found part-way (a page that does not decode)
        known = backends.explain(exc, path)
        if not isinstance(known, KBDamaged):
            raise
        damaged = known
    if backends.is_remote(path):  # the server's own words: what is lost, and the repairs that lose nothing
        problems = [damaged.detail, str(damaged.hint)]
    else:
        problems = [f"the file is damaged: {damaged.detail}",
                    f"restore the last backup: pmk kb import BACKUP.nq --kb NEW.kb (then point --kb or PMK_KB at NEW.kb; "
                    f"backups are made with `pmk kb export --kb {target} --out BACKUP.nq`)"]
    data = {"kb": str(target), "ok": False, "problems": problems, "consistent": None, "inconsistencies": None,
            "asserted": None, "triples": None}
    return Result(data, [Table(["check", "value"], [["problem", p] for p in problems], title=f"check of {target}")], answer=False)


def _check(target: object, store: Backend, situation: Differences | None) -> Result:
    problems: list[str] = []
    outside = None
    try:
        if hasattr(store, "outside"):
            # a server KB: what plain clients changed beside pmk, first, so that every check
            # below reads the copy of the generation it was compared at
            outside = store.outside()
        integrity = store.integrity()
        if integrity != "ok":
            problems.append(f"SQLite integrity check: {integrity}")
        counts = {g.name.lower(): store.count(g) for g in G}
        asserted = store.sources(G.ASSERTED)
        for src in asserted:
            iris = store.lookup(src)
            if not iris:
                problems.append(f"{src}: asserted but has no name entry")
                continue
            rows = store.rows_for_subjects(iris)
            if not any(p == t.TYPE for _g, _s, p, _o in rows):
                problems.append(f"{src}: no type")
            poses = [o for _g, _s, p, o in rows if p == t.pmk("hasPose")]
            if poses:
                keys = {p for _g, _s, p, _o in store.rows_for_subjects(poses)}
                if not {t.pmk("x"), t.pmk("y"), t.pmk("z")} <= keys:
                    problems.append(f"{src}: its pose lacks x, y or z")
        for g in (G.SITUATION, G.INFERRED):
            terms, flat = store.situation_ids(g)
            if flat and max(flat) >= len(terms):
                problems.append(f"the packed {g.name.lower()} part refers to term {max(flat)} of {len(terms)}")
            if len(flat) % 3:
                problems.append(f"the packed {g.name.lower()} part is truncated")
        if situation is not None and not problems:  # the situation computed whole again, pairs and all
            stale = situation(store)
            if stale:
                problems.append(f"the stored situation is not what the stored facts give: {'; '.join(stale)} "
                                "(`pmk kb export` then `pmk kb import` recomputes it)")
        lost = sorted(getattr(store, "lost", ()))
        if lost:  # a server KB's parts the server lost and this machine's copy holds
            problems.append(f"the server lost part{'s' if len(lost) > 1 else ''} {', '.join(lost)} of pmk's state; this machine's "
                            f"copy holds {'them' if len(lost) > 1 else 'it'} as committed: `pmk kb repair --kb {target}` puts "
                            f"{'them' if len(lost) > 1 else 'it'} back")
        if outside is not None:
            problems += outside.problems()
        found = inconsistencies(store)
    finally:
        store.close()
    ok = not problems and not found  # a KB with no model answers every question, wrongly: not ok either
    data = {"kb": str(target), "ok": ok, "problems": problems, "consistent": not found, "inconsistencies": found,
            "asserted": len(asserted), "triples": counts}
    if outside is not None:
        data["outside"] = outside.facts()
    rows_ = [["graph " + k, v] for k, v in counts.items()] + [["asserted individuals", len(asserted)]]
    rows_ += [["problem", p] for p in problems] or [["problems", "none"]]
    rows_ += [[f"inconsistent ({f['part']})", f["message"]] for f in found] or [["inconsistencies", "none"]]
    return Result(data, [Table(["check", "value"], rows_, title=f"check of {target}")], answer=ok)


def finding(message: str) -> Finding:
    """A finding known only by its message (owlrl's, or one an earlier pmk stored): the rule
    when the message starts with one of pmk's rule names, else "owlrl"."""
    rule, _sep, _rest = message.partition(": ")
    return {"rule": rule if RULE_NAME.fullmatch(rule) else "owlrl", "message": message, "nodes": []}


def ontology_findings(store: Backend) -> list[Finding]:
    kept = store.meta("ontology_findings")
    if kept is None:  # a KB written before findings were kept: its messages
        kept = [finding(str(m)) for m in store.meta("ontology_errors", []) or []]  # type: ignore[union-attr]
    return [{**{k: f.get(k) for k in PUBLIC}, "part": "ontology"} for f in kept]  # type: ignore[union-attr]


def scene_findings(store: Backend) -> list[Finding]:
    state = store.meta("reasoning", {}) or {}
    kept = state.get("findings")  # type: ignore[union-attr]
    if kept is None:
        kept = [finding(str(m)) for m in state.get("inconsistencies", []) or []]  # type: ignore[union-attr]
    return [{**{k: f.get(k) for k in PUBLIC}, "part": "scenes"} for f in kept]


def inconsistencies(store: Backend) -> list[Finding]:
    """Every inconsistency the knowledge base holds now: the ontology's, then the scenes'."""
    return ontology_findings(store) + scene_findings(store)


def repair_kb(path: str | None) -> Result:
    """`pmk kb repair`: what pmk wrote that a server lost, put back: the parts of its state,
    from this machine's copy where it holds them as committed (a piece is named by its
    content's digest, and the generation's manifest names every piece), and the facts of the
    public graphs another client deleted. Nothing is guessed, and nothing is deleted."""
    from pmk_cli.errors import UsageError

    target = kb_path(path)
    if not backends.is_remote(path):
        raise UsageError(f"{target} is a file: `pmk kb repair` puts back parts a SPARQL server lost",
                         hint=f"`pmk kb check --kb {target}` describes a file's damage; restore a backup with `pmk kb import`")
    store = backends.open_write(path)
    try:
        parts, facts, foreign = store.repair()  # type: ignore[attr-defined]
    finally:
        store.close()
    data = {"kb": str(target), "parts": parts, "facts": facts, "foreign": foreign}
    rows = [["kb", str(target)],
            ["parts of pmk's state put back", ", ".join(parts) or "none: the server holds every part"],
            ["facts written back", ", ".join(f"{n} in {g}" for g, n in sorted(facts.items())) or "none: no fact pmk wrote is missing"]]
    if foreign:
        rows.append(["left as they are", ", ".join(f"{n} in {g}" for g, n in sorted(foreign.items())) +
                     " (another client's facts: `pmk kb check` names them; pmk never deletes them)"])
    return Result(data, [Table(["repair", "value"], rows, title=f"repair of {target}")])
