"""One value per single-valued feature.

OWL RL is monotonic: an instance of FancyWineglass (mass 0.2) that is also a Wineglass (mass
0.15) is entailed to have both masses, and an asserted mass does not remove the default. pmk
marks such properties ``pmk:singleValued`` and keeps one value: the individual's own value,
else the default of its most specific class (a restriction stated on a strict subclass beats
one stated on its superclass). Unrelated classes that disagree are a conflict, reported.
"""

from __future__ import annotations

from dataclasses import dataclass

from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t


@dataclass(frozen=True)
class Choice:
    value: str
    conflict: tuple[str, ...] = ()  # the other values the most specific classes gave


def _beats(tb: TBox, types: set[str], r1: str, r2: str) -> bool:
    """Restriction r1 is stated on a class of the individual strictly more specific than one
    stating r2. Only the individual's classes count: an equivalent restriction stated on an
    unrelated class (Wineglass's mass 0.15 is Cup's too) says nothing about specificity."""
    d1s = [d for d in tb.declared_by.get(r1, []) if d in types]
    d2s = [d for d in tb.declared_by.get(r2, []) if d in types]
    if d1s and not d2s:
        return True
    return any(tb.is_subclass(d1, d2) and not tb.is_subclass(d2, d1) for d1 in d1s for d2 in d2s)


def pick_default(tb: TBox, types: set[str], prop: str, values: set[str]) -> Choice:
    """The value among ``values`` (all entailed, none asserted) that the most specific class gives."""
    if len(values) == 1:
        return Choice(next(iter(values)))
    candidates = [(r, tb.has_value[r][1]) for r in types
                  if r in tb.has_value and tb.has_value[r][0] == prop and tb.has_value[r][1] in values]
    best = {v for r, v in candidates if not any(_beats(tb, types, r2, r) for r2, _ in candidates if r2 != r)}
    unexplained = values - {v for _, v in candidates}
    pool = sorted(best | unexplained) or sorted(values)
    return Choice(pool[0], tuple(pool[1:]))


def resolve(tb: TBox, types: set[str], own: dict[str, set[str]], entailed: dict[str, set[str]]
            ) -> tuple[dict[str, str], list[str]]:
    """For each single-valued property: the individual's own value if it has one, else the
    chosen default. Returns the winners and conflict messages."""
    winners: dict[str, str] = {}
    conflicts: dict[str, str] = {}
    for prop in sorted(set(own) | set(entailed)):
        if prop not in tb.single_set:
            continue
        mine = own.get(prop)
        if mine:
            winners[prop] = sorted(mine)[0]
            continue
        choice = pick_default(tb, types, prop, entailed[prop])
        winners[prop] = choice.value
        if choice.conflict:
            shown = lambda v: t.local_name(v) if t.is_iri(v) else t.lexical(v)  # noqa: E731
            conflicts[prop] = (f"{t.local_name(prop)}: classes give {', '.join(shown(v) for v in (choice.value, *choice.conflict))}; "
                               f"using {shown(choice.value)}")
    # one conflict, told once: not again for each super-property it is copied to (pmk:mass's)
    told = [m for p, m in conflicts.items() if not any(p in tb.superprops.get(q, ()) for q in conflicts if q != p)]
    return winners, list(dict.fromkeys(told))
