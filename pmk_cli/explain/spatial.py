"""pmk's own rules, read backwards as :mod:`rules` reads OWL 2 RL's: the spatial relations of
relations.md, decided on the two boxes with the figures that decided them (each axis test's
margin against the tolerance), a placement region's occupancy, and a filled object's mass.

The boxes are the AABBs the situation was computed from, as it stored them
(:func:`query.stored_boxes`), so an answer here and `pmk query spatial` cannot disagree; the
tests check that they do not.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from pmk_cli.explain.rules import Instance
from pmk_cli.explain.view import View
from pmk_cli.situation.layout import ON_SURFACE, RECT_KEYS
from pmk_cli.situation.query import stored_boxes
from pmk_cli.situation.relations import DEFAULT_EPS, RELATIONS
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import HAS_POSE, HAS_SIZE, POSE_KEYS, SIZE_KEYS, WSUBJECT

Triple = tuple[str, str, str]
AXES = "xyz"
OCCUPIES = t.pmk("occupies")
MASS, CONTENT_MASS, FILLED = t.pmk("mass"), t.pmk("contentMass"), t.pmk("filled")
SPATIAL = {t.pmk(r): r for r in RELATIONS}
SPATIAL_IRI = {r: t.pmk(r) for r in RELATIONS}
CONVERSE = {"below": "above", "contains": "inside"}  # below(A,B) is above(B,A)


@dataclass(frozen=True)
class Condition:
    test: str  # within_x, overlap_z, contiguous_z, beyond_y...
    holds: bool
    margin: float  # how far inside the condition (>= 0 holds; < 0: by how much it fails)
    text: str


def eps_of(v: View) -> float:
    return float((v.store.meta("situation", {}) or {}).get("eps", DEFAULT_EPS))


def box_of(v: View, x: str):
    """(lo, hi) of x's AABB as the situation was computed from it, or None (no pose or size)."""
    if v.boxes is None:
        v.boxes = stored_boxes(v.store)
    return v.boxes.get(x)


def named_boxes(v: View) -> dict:
    """Every box by its local name, as the situation was computed from it."""
    box_of(v, "")
    return {t.local_name(x): box for x, box in (v.boxes or {}).items()}


def conditions(relation: str, a: str, b: str, box_a, box_b, eps: float, others: dict | None = None) -> list[Condition]:
    """The tests relations.md makes for relation(a, b), each with its margin; ``others`` (name
    -> box: every box) adds on's last one, that a rests in no container over b."""
    if relation in CONVERSE:
        return conditions(CONVERSE[relation], b, a, box_b, box_a, eps, others)
    (alo, ahi), (blo, bhi) = box_a, box_b

    def r(v: float) -> str:
        return f"{v:.3f}"

    def within(k: int) -> Condition:
        margin = min(alo[k] - (blo[k] - eps), (bhi[k] + eps) - ahi[k])
        return Condition(f"within_{AXES[k]}", margin >= 0, margin,
                         f"{a}'s {AXES[k]} range [{r(alo[k])}, {r(ahi[k])}] {'lies' if margin >= 0 else 'does not lie'} within "
                         f"{b}'s [{r(blo[k])}, {r(bhi[k])}] give or take {eps:g} m")

    def overlap(k: int) -> Condition:
        common = min(ahi[k], bhi[k]) - max(alo[k], blo[k])
        return Condition(f"overlap_{AXES[k]}", common > eps, common - eps,
                         f"{a}'s and {b}'s {AXES[k]} ranges overlap by {r(common)} m ({'more' if common > eps else 'not more'} than {eps:g} m)")

    def contiguous() -> Condition:
        gap = alo[2] - bhi[2]
        margin = eps - abs(gap)
        return Condition("contiguous_z", margin >= 0, margin,
                         f"{a}'s bottom (z = {r(alo[2])}) is {r(abs(gap))} m {'above' if gap >= 0 else 'below'} {b}'s top "
                         f"(z = {r(bhi[2])}); on needs the gap within {eps:g} m")

    def beyond(k: int, low_side: bool) -> Condition:  # a's low end at or past b's high end, or the reverse
        if low_side:
            margin = alo[k] - (bhi[k] - eps)
            said = f"{a}'s lowest {AXES[k]} ({r(alo[k])}) is {'at or past' if margin >= 0 else 'short of'} {b}'s highest ({r(bhi[k])}) less {eps:g} m"
        else:
            margin = (blo[k] + eps) - ahi[k]
            said = f"{a}'s highest {AXES[k]} ({r(ahi[k])}) is {'at or before' if margin >= 0 else 'past'} {b}'s lowest ({r(blo[k])}) plus {eps:g} m"
        return Condition(f"{'beyond' if low_side else 'before'}_{AXES[k]}", margin >= 0, margin, said)

    if relation == "on":
        table = [within(0), within(1), contiguous()]
        return table + [_rests(a, b, box_a, box_b, eps, others)] if others is not None and all(c.holds for c in table) else table
    if relation == "inside":
        return [within(0), within(1), overlap(2)]
    if relation == "left":
        return [overlap(0), overlap(2), beyond(1, True)]
    if relation == "right":
        return [overlap(0), overlap(2), beyond(1, False)]
    if relation == "behind":
        return [overlap(1), overlap(2), beyond(0, True)]
    if relation == "in_front_of":
        return [overlap(1), overlap(2), beyond(0, False)]
    if relation == "above":
        on = conditions("on", a, b, box_a, box_b, eps)
        if all(c.holds for c in on):
            return on
        return [overlap(0), overlap(1), beyond(2, True)]
    raise ValueError(relation)


def _rests(a: str, b: str, box_a, box_b, eps: float, others: dict) -> Condition:
    """on's last test (relations._resting): no third box c that holds a (inside(a, c), not
    inside(c, a), a's bottom above c's) and is on b."""
    from pmk_cli.situation.relations import holds_over

    held = sorted(c for c, box in others.items() if c not in (a, b) and bool(holds_over(*box_a, *box, *box_b, eps)))
    if held:
        return Condition("rests_directly", False, 0.0, f"{a} is inside {' and '.join(held)}, which {'is' if len(held) == 1 else 'are'} on {b}: "
                         f"it rests in {held[0]}, not on {b} (a container's floor is between them)")
    return Condition("rests_directly", True, 0.0, f"{a} is inside no box that is on {b}: nothing is between them")


def _box_facts(v: View, x: str) -> list[Triple]:
    """The facts a box is computed from: x is a WSubject with a pose and a size, and their numbers."""
    out: list[Triple] = [(x, t.TYPE, WSUBJECT)]
    for prop, keys in ((HAS_POSE, POSE_KEYS), (HAS_SIZE, SIZE_KEYS)):
        node = min(v.objects(x, prop), default=None)
        if node is None:
            return []
        out.append((x, prop, node))
        for k in keys:
            value = min(v.objects(node, t.pmk(k)), default=None)
            if value is not None:
                out.append((node, t.pmk(k), value))
    return out


def figures_of(conds: list[Condition], eps: float, a: str, box_a, b: str, box_b) -> tuple[tuple[str, object], ...]:
    return (("eps", eps), ("boxes", {a: {"min": box_a[0], "max": box_a[1]}, b: {"min": box_b[0], "max": box_b[1]}}),
            ("conditions", [{"test": c.test, "holds": c.holds, "margin": round(c.margin, 6), "text": c.text} for c in conds]))


def pmk_rules(v: View, fact: Triple) -> Iterator[Instance]:
    s, p, o = fact
    if p in SPATIAL and s != o and v.holds(fact):
        relation = SPATIAL[p]
        box_s, box_o = box_of(v, s), box_of(v, o)
        if box_s and box_o:
            eps = eps_of(v)
            conds = conditions(relation, t.local_name(s), t.local_name(o), box_s, box_o, eps, named_boxes(v))
            if all(c.holds for c in conds):
                premises = tuple(_box_facts(v, s) + _box_facts(v, o))
                yield Instance(f"pmk:{relation}", premises, (), figures_of(conds, eps, t.local_name(s), box_s, t.local_name(o), box_o))
    elif p == OCCUPIES and v.holds(fact):
        yield from _occupies(v, s, o)
    elif p == MASS and v.holds(fact) and t.is_literal(o):
        yield from _filled_mass(v, s, o)


def _occupies(v: View, x: str, region: str) -> Iterator[Instance]:
    for surface in sorted(v.objects(region, ON_SURFACE)):
        box = box_of(v, x)
        rect = {k: min(v.objects(region, t.pmk(k)), default=None) for k in RECT_KEYS}
        if box is None or None in rect.values() or not v.holds((x, t.pmk("on"), surface)):
            continue
        eps = eps_of(v)
        nums = {k: t.number(val) for k, val in rect.items()}  # type: ignore[arg-type]
        ox = min(box[1][0], nums["maxX"]) - max(box[0][0], nums["minX"])
        oy = min(box[1][1], nums["maxY"]) - max(box[0][1], nums["minY"])
        conds = [Condition(f"overlap_{k}", d > eps, d - eps, f"{t.local_name(x)}'s footprint overlaps {t.local_name(region)} by {d:.3f} m "
                           f"on {k} ({'more' if d > eps else 'not more'} than {eps:g} m)") for k, d in (("x", ox), ("y", oy))]
        if all(c.holds for c in conds):
            premises = ((x, t.pmk("on"), surface), (region, ON_SURFACE, surface),
                        *((region, t.pmk(k), val) for k, val in rect.items() if val is not None), *_box_facts(v, x)[1:])
            yield Instance("pmk:occupies", premises, (), (("eps", eps), ("conditions", [
                {"test": c.test, "holds": c.holds, "margin": round(c.margin, 6), "text": c.text} for c in conds])))


def _filled_mass(v: View, x: str, mass: str) -> Iterator[Instance]:
    """A filled object weighs its class's content mass too (docs/reasoning.md): pmk's rule, not OWL's."""
    if not v.holds((x, FILLED, t.boolean(True))):
        return
    contents = v.objects(x, CONTENT_MASS)
    for content in sorted(contents):
        for r in sorted(v.told(t.iri(f"{t.OWL}onProperty"), MASS)):
            empty = v.one(r, t.iri(f"{t.OWL}hasValue"))
            if empty is None or r not in v.types(x):
                continue
            if abs(t.number(empty) + t.number(content) - t.number(mass)) < 1e-9:
                yield Instance("pmk:filled-mass", ((x, FILLED, t.boolean(True)), (x, t.TYPE, r), (x, CONTENT_MASS, content)),
                               tuple(v.structure(r)), (("empty", t.number(empty)), ("content", t.number(content))))
