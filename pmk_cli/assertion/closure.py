"""The write path's reasoning step, the same for `pmk assert`, `pmk retract` and `pmk kb
import`: the individuals' entailments (fast path, or the complete closure when the knowledge
base needs it), their rows written, the situation recomputed, and, when rules read the spatial
properties, the situation closed in with the individuals. Inside the caller's transaction."""

from __future__ import annotations

from collections.abc import Callable

from pmk_cli.errors import InconsistentError
from pmk_cli.reasoning.individuals import ABOX_SRC, asserted_individuals, reason
from pmk_cli.reasoning.rules import SAME, Inconsistency
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.situation.layout import equal_individuals
from pmk_cli.situation.stored import KEEP, read_by_rules, stale_boxes, update_situation
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import SITUATION_SRC, Backend, G

Triple = tuple[str, str, str]
SETTLE_ROUNDS = 4  # closures of the situation at most per write; an equality made from spatial facts settles in two


def close(store: Backend, tb: TBox, plan: dict[str, list[Triple]], engine: str, warnings: list[str],
          changed: set[str] | None, max_distance: object = KEEP,
          situation_started: Callable[[int], None] | None = None, found: list[Inconsistency] | None = None) -> int:
    """Reason over ``plan`` (IRI -> asserted triples; their old INFERRED rows are gone and
    their ASSERTED rows written) and write the INFERRED rows, then the situation; when rules
    read the spatial properties, or a box is the same as another node, close the situation in
    with the individuals, again while that closure's equalities move a box. ``changed``: the
    IRIs whose boxes may differ (None: all). Returns the number of spatial facts; ``found``
    gets this write's inconsistencies, and the knowledge base's ``reasoning`` metadata its
    current ones (:func:`_current_findings`)."""
    state = dict(store.meta("reasoning", {}) or {})  # type: ignore[call-overload]
    spatial = read_by_rules(tb)
    # a KB whose last closure was complete redoes every individual: they may interact
    others = asserted_individuals(store, set(plan)) if state.get("complete") or spatial or engine == "owlrl" else None
    whole = others is not None
    individuals = {*plan, *(others or ())}  # what this write's findings can be about
    # (under rules on the spatial properties this pass only gives the boxes' sizes: its warnings are the next one's)
    reasoned = reason(store, tb, plan, engine, [] if spatial else warnings, others=others, fast=not spatial)
    errors = list(reasoned.errors)
    if errors and reasoned.complete and others is None:  # the whole ABox was closed: its findings may be about any of it
        individuals |= set(asserted_individuals(store))
    whole = whole or reasoned.complete
    if reasoned.complete or others is not None:
        _clear_inferred(store)
    store.insert(reasoned.rows)
    if situation_started:
        situation_started(len(plan))
    facts = update_situation(store, tb, changed, max_distance)
    if spatial or _equal_boxes(store, tb, reasoned.rows):  # the situation joins the closure
        first = errors
        everything = asserted_individuals(store)
        for round_ in range(SETTLE_ROUNDS):
            situation = store.situation_triples(G.SITUATION)
            more: list[str] = []
            reasoned = reason(store, tb, {}, engine, more, others=everything, situation=situation, fast=False)
            _clear_inferred(store)
            store.insert(reasoned.rows)
            errors = list(dict.fromkeys([*first, *reasoned.errors]))
            # An equality this closure made or unmade from the spatial facts (a mat the same as
            # the table it lies on, by a maximum of one pmk:on) lends or takes back a box
            # (docs/reasoning.md, "The box of an equality class"): the situation again from the
            # boxes as they are now, and its closure, until no box moves.
            moved = stale_boxes(store, equal_individuals(store) | set(store.meta("equal", []) or []))  # type: ignore[call-overload]
            if not moved:
                break
            if round_ == SETTLE_ROUNDS - 1:
                more.append(f"the equalities and the boxes did not settle in {SETTLE_ROUNDS} rounds "
                            f"({', '.join(sorted(t.local_name(x) for x in moved))} still move); the spatial facts may be stale")
                break
            facts = update_situation(store, tb, moved)
        warnings.extend(w for w in dict.fromkeys(more) if w not in warnings)
        whole = True
        individuals |= set(everything)
    current = _current_findings(state, errors, None if whole or changed is None else {*plan, *changed}, individuals)
    store.set_meta("reasoning", {"complete": reasoned.complete, "engine": engine,
                                 "inconsistencies": [str(e["message"]) for e in current], "findings": current})
    if found is not None:
        found.extend(errors)
    return facts


def _current_findings(state: dict, errors: list[Inconsistency], touched: set[str] | None,
                      individuals: set[str]) -> list[dict[str, object]]:
    """The knowledge base's inconsistencies after this write, as `pmk kb check` lists them:
    this write's, and, when it reasoned over some individuals only (``touched``: those it
    asserted or retracted; None: all of them), the earlier findings about the others. A
    finding is about the individuals among its nodes, or, naming none of them (two literals
    entailed the same), about every individual of the write that found it."""
    new = []
    for e in errors:
        about = sorted(n for n in e.nodes if n in individuals) or sorted(individuals)
        new.append({**e.to_json(), "about": about})
    kept = []
    if touched is not None:
        for old in state.get("findings") or ():
            if not set(old.get("about") or ()) & touched:
                kept.append(old)
    out = {str(f["message"]): f for f in [*kept, *new]}
    return [out[m] for m in sorted(out)]


def refusal(findings: list[dict[str, object]]) -> InconsistentError:
    """`pmk assert --refuse-inconsistent`'s error: the findings, and that nothing was written."""
    listing = "\n".join(f"  - {'the ontology: ' if f.get('part') == 'ontology' else ''}{f['message']}" for f in findings)
    count = len(findings)
    return InconsistentError(f"refused: the knowledge base would be inconsistent ({count} rule violation"
                             f"{'s' if count != 1 else ''}), nothing was changed:\n{listing}",
                             hint="fix the scene or the ontology, or assert without --refuse-inconsistent "
                                  "to keep the facts and see the warnings")


def _equal_boxes(store: Backend, tb: TBox, rows: list) -> bool:
    """Whether a box or region of the situation is the same as another node (stated in the
    ontology, or entailed): its spatial facts then hold of its equals too."""
    same = [row for row in rows if row[2] == SAME]
    if not same and not tb.same_set:
        return False
    terms = set(store.situation_terms(G.SITUATION) or ())
    return bool(terms & tb.same_set) or any(row[1] in terms or row[3] in terms for row in same)


def _clear_inferred(store: Backend) -> None:
    """Every individual's INFERRED rows, and a complete closure's (the situation's packed part stays)."""
    store.delete_src(G.INFERRED, [src for src in store.sources(G.INFERRED) if src != SITUATION_SRC] + [ABOX_SRC])
