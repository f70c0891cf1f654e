"""`pmk why --not FACT`: why a fact does not hold. For a type or a property, the rules that
would give it and, for each, the premise that is missing (one level: the rule's premises that
hold are not explained again); for a spatial relation, the condition that fails and by how much;
for a single-valued feature, the value that is kept instead and where it comes from.
"""

from __future__ import annotations

from collections.abc import Iterator

from pmk_cli.explain import spatial
from pmk_cli.explain.rules import AVF, EQC, HV, ON, SVF, SUBP, TYPE
from pmk_cli.explain.origins import Origins
from pmk_cli.explain.shown import Shown
from pmk_cli.explain.view import View
from pmk_cli.results import Result
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
MOST = 8  # ways shown: the rest are counted


def why_not(view: View, fact: Triple, negate: bool) -> Result:
    shown, origins = Shown(view), Origins(view)
    s, p, o = fact
    ways: list[dict[str, object]] = []
    if p in spatial.SPATIAL:
        ways = list(_spatial(view, fact, shown))
    elif p == spatial.OCCUPIES:
        ways = list(_occupies(view, s, o, shown))
    elif p == TYPE:
        ways = list(_type(view, s, o, shown, origins))
    else:
        ways = list(_property(view, s, p, o, shown, origins))
    head = f"{shown.fact(fact)} does not hold"
    if not ways:
        ways = [{"rule": None, "text": "no rule gives it; nothing asserts it"}]
    more = len(ways) - MOST
    lines = [f"{head}:"] + [f"  - {w['text']}" for w in ways[:MOST]] + ([f"  ... and {more} more ways (--json lists them)"] if more > 0 else [])
    data = {"fact": shown.triple(fact), "holds": False, "missing": ways}
    return Result(data, text="\n".join(lines) + "\n", answer=negate)


def _values(view: View, s: str, p: str, shown, origins) -> str:
    found = sorted(view.objects(s, p))
    if not found:
        return f"{shown.name(s)} has no {shown.name(p)}"
    parts = []
    for o in found[:4]:
        origin = origins.of((s, p, o), view.leaf_src.get((s, p, o))) if view.is_leaf((s, p, o)) else None
        parts.append(shown.name(o) + (f" ({shown.origin_text(origin)})" if origin else
                                      f" (inferred: `pmk why {shown.name(s)} {shown.name(p)} {shown.name(o)}` shows how)"))
    return f"it is {', '.join(parts)}"


def _type(view: View, x: str, c: str, shown, origins) -> Iterator[dict[str, object]]:
    name, cls = shown.name(x), shown.name(c)
    types = view.types(x)
    direct = sorted(b for b in view.pos[t.SUBCLASS].get(c, ()) if b != c and (b, t.SUBCLASS, c) in view.ontology)
    equal = sorted({b for b in view.objects(c, EQC) | view.pos[EQC].get(c, set()) if b != c})
    for b in equal + direct:
        rule = "cax-eqc" if b in equal else "cax-sco"
        if t.is_bnode(b):
            yield from _expression(view, x, b, c, rule, shown, origins)
        elif b not in types:
            yield {"rule": rule, "missing": shown.triple((x, TYPE, b)), "text": f"{name} would be a {cls} if it were a {shown.name(b)} ({rule}): it is not"}
    yield from _expression(view, x, c, c, None, shown, origins) if t.is_bnode(c) else iter(())
    for q in sorted(view.pos[f"<{t.RDFS}domain>"].get(c, ())):
        if (q, f"<{t.RDFS}domain>", c) in view.ontology:
            yield {"rule": "prp-dom", "missing": shown.triple((x, q, "?")),
                   "text": f"{name} would be a {cls} if it had a {shown.name(q)} (prp-dom: the domain of {shown.name(q)}): it has none"}
    for q in sorted(view.pos[f"<{t.RDFS}range>"].get(c, ())):
        if (q, f"<{t.RDFS}range>", c) in view.ontology:
            yield {"rule": "prp-rng", "missing": shown.triple(("?", q, x)),
                   "text": f"{name} would be a {cls} if something had it as its {shown.name(q)} (prp-rng): nothing does"}
    if not view.is_leaf((x, TYPE, c)):
        yield {"rule": None, "text": f"nothing asserts that {name} is a {cls}"}


def _expression(view: View, x: str, r: str, c: str, rule: str | None, shown, origins) -> Iterator[dict[str, object]]:
    """What x lacks to be a member of the class expression r (and so of c)."""
    name, cls = shown.name(x), shown.name(c)
    prop = view.one(r, ON)
    via = f"{cls} is {shown.expression(r)}" if r != c else shown.expression(r)
    if prop is not None:
        value, some, every = view.one(r, HV), view.one(r, SVF), view.one(r, AVF)
        if value is not None:
            yield {"rule": "cls-hv2", "missing": shown.triple((x, prop, value)),
                   "text": f"{name} would be a {cls} if its {shown.name(prop)} were {shown.name(value)} ({via}): {_values(view, x, prop, shown, origins)}"}
        elif some is not None:
            yield {"rule": "cls-svf1", "missing": shown.triple((x, prop, "?")),
                   "text": f"{name} would be a {cls} if it had a {shown.name(prop)} that is a {shown.name(some)} ({via}): {_values(view, x, prop, shown, origins)}"}
        elif every is not None:
            yield {"rule": "cls-avf", "text": f"{cls} is {shown.expression(r)}: OWL 2 RL never concludes membership of an allValuesFrom class"}
        return
    inter = view.one(r, f"<{t.OWL}intersectionOf>")
    if inter:
        lacking = [m for m in view.rdf_list(inter) if m not in view.types(x)]
        yield {"rule": "cls-int1", "missing": [shown.triple((x, TYPE, m)) for m in lacking],
               "text": f"{name} would be a {cls} if it were also {' and '.join(shown.name(m) for m in lacking)} ({via}): it is not"}
        return
    union = view.one(r, f"<{t.OWL}unionOf>")
    if union:
        members = view.rdf_list(union)
        yield {"rule": "cls-uni", "missing": [shown.triple((x, TYPE, m)) for m in members],
               "text": f"{name} would be a {cls} if it were any of {', '.join(shown.name(m) for m in members)} ({via}): it is none"}


def _property(view: View, s: str, p: str, o: str, shown, origins) -> Iterator[dict[str, object]]:
    name, prop, value = shown.name(s), shown.name(p), shown.name(o)
    if p == t.SUBCLASS:
        supers = shown.names(c for c in view.objects(s, p) if not t.is_bnode(c) and c not in (s, t.THING))
        yield {"rule": "scm-sco", "text": f"no chain of subClassOf or equivalentClass axioms leads from {name} to {value}: "
               f"{name}'s superclasses are {', '.join(supers) or 'none'}"}
        return
    single = t.pmk("singleValued")
    if view.holds((p, single, t.boolean(True))) and view.objects(s, p):
        yield {"rule": "pmk:single-valued", "text": f"{prop} is single-valued and {name} keeps one value: {_values(view, s, p, shown, origins)}"}
    for r in sorted(view.pos[HV].get(o, ())):
        if view.one(r, ON) == p:
            owners = sorted(c for c in view.pos[t.SUBCLASS].get(r, ()) if not t.is_bnode(c) and (c, t.SUBCLASS, r) in view.ontology)
            if owners:
                yield {"rule": "cls-hv1", "missing": [shown.triple((s, TYPE, c)) for c in owners],
                       "text": f"{name} would have {prop} {value} if it were a {' or a '.join(shown.name(c) for c in owners)} (a class default): it is not"}
    for q in sorted(view.pos[SUBP].get(p, ())):
        if q != p and (q, SUBP, p) in view.ontology:
            yield {"rule": "prp-spo1", "missing": shown.triple((s, q, o)),
                   "text": f"{name} would have {prop} {value} if it had {shown.name(q)} {value} (a sub-property): it does not"}
    for q in sorted(view.objects(p, f"<{t.OWL}inverseOf>") | view.pos[f"<{t.OWL}inverseOf>"].get(p, set())):
        if not t.is_literal(o):
            yield {"rule": "prp-inv", "missing": shown.triple((o, q, s)),
                   "text": f"{name} would have {prop} {value} if {value} had {shown.name(q)} {name} (inverses): it does not"}
    if not view.is_leaf((s, p, o)):
        yield {"rule": None, "text": f"nothing asserts {name} {prop} {value}" + (f"; {_values(view, s, p, shown, origins)}"
                                                                                 if view.objects(s, p) and not view.holds((p, single, t.boolean(True))) else "")}


def _occupies(view: View, x: str, region: str, shown) -> Iterator[dict[str, object]]:
    """relations.md's occupancy, read backwards: the object is not on the region's surface (and
    why not), or its footprint does not overlap the rectangle by more than eps."""
    from pmk_cli.situation.layout import ON_SURFACE, RECT_KEYS

    surfaces = sorted(view.objects(region, ON_SURFACE))
    if not surfaces:
        yield {"rule": "pmk:occupies", "text": f"{shown.name(region)} is no placement region (it has no pmk:onSurface)"}
        return
    for surface in surfaces:
        on = (x, spatial.SPATIAL_IRI["on"], surface)
        if not view.holds(on):
            yield {"rule": "pmk:occupies", "text": f"{shown.name(x)} is not on {shown.name(surface)}, the surface of {shown.name(region)}"}
            yield from _spatial(view, on, shown)
            continue
        box = spatial.box_of(view, x)
        rect = {k: min(view.objects(region, t.pmk(k)), default=None) for k in RECT_KEYS}
        if box is None or None in rect.values():
            continue
        eps, nums = spatial.eps_of(view), {k: t.number(v) for k, v in rect.items()}  # type: ignore[arg-type]
        for axis, d in (("x", min(box[1][0], nums["maxX"]) - max(box[0][0], nums["minX"])),
                        ("y", min(box[1][1], nums["maxY"]) - max(box[0][1], nums["minY"]))):
            if d <= eps:
                yield {"rule": "pmk:occupies", "test": f"overlap_{axis}", "margin": d - eps,
                       "text": f"{shown.name(x)}'s footprint overlaps {shown.name(region)} by {d:.3f} m on {axis}, not more than {eps:g} m"}


def _spatial(view: View, fact: Triple, shown) -> Iterator[dict[str, object]]:
    s, p, o = fact
    relation = spatial.SPATIAL[p]
    box_s, box_o = spatial.box_of(view, s), spatial.box_of(view, o)
    if s == o:
        yield {"rule": f"pmk:{relation}", "text": "spatial relations hold between two distinct objects"}
        return
    for x, box in ((s, box_s), (o, box_o)):
        if box is None:
            yield {"rule": f"pmk:{relation}", "text": f"{shown.name(x)} has no box (a pose and a size): no spatial relation holds of it"}
    if not box_s or not box_o:
        return
    eps = spatial.eps_of(view)
    conds = spatial.conditions(relation, t.local_name(s), t.local_name(o), box_s, box_o, eps, spatial.named_boxes(view))
    for c in conds:
        if not c.holds and c.test == "rests_directly":
            yield {"rule": f"pmk:{relation}", "test": c.test, "text": c.text}
        elif not c.holds:
            by = f"fails by {-c.margin:.3f} m" if -c.margin >= 5e-4 else f"fails by {-c.margin:.2g} m, at the tolerance's edge (relations.md: a tie may fall either way)"
            yield {"rule": f"pmk:{relation}", "test": c.test, "margin": c.margin, "failing_by": -c.margin, "text": f"{c.text}: {by}"}
    if all(c.holds for c in conds):
        limit = (view.store.meta("situation", {}) or {}).get("max_distance")
        yield {"rule": f"pmk:{relation}", "text": "the boxes meet every condition, but the stored situation leaves the pair out"
               + (f": they are more than --max-distance {limit} m apart" if limit else "")}
