"""The OWL 2 RL instance rules, as the W3C profile's tables list them (section 4.3: eq-*,
prp-*, cls-*, cax-*; the dt-* rules through the TBox's literal types), in delta form: each
function gets one new triple and derives what follows from it together with every fact already
known, so the fixpoint in :mod:`engine` is semi-naive. The schema rules (scm-*) are owlrl's, run
once over the ontology when it is loaded (:mod:`ontology`); their results are the TBox's tables.

cls-oo has no premise but the TBox's ``c owl:oneOf (x1..xn)``: its types of the listed
individuals are the ontology's closure's (:func:`schema.fast_closure`), which the rules here read
as their context (a scene individual the same as a listed one gets them by eq-rep-s). dt-not-type
checks a literal against the datatype cls-avf or prp-rng would type it with (:func:`tbox.value_in`).

Not implemented, as in owlrl's practice or by pmk's choice (docs/reasoning.md): eq-ref
(``x sameAs x`` holds of everything and is not stored), eq-rep-p (properties are not
individuals in a scene), dt-eq/dt-diff (owlrl skips them too).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from itertools import product
from typing import TYPE_CHECKING

from pmk_cli.reasoning.tbox import value_in
from pmk_cli.storage import terms as t

if TYPE_CHECKING:
    from pmk_cli.reasoning.tbox import TBox

Triple = tuple[str, str, str]
TYPE = t.TYPE
SAME = f"<{t.OWL}sameAs>"
DIFFERENT = f"<{t.OWL}differentFrom>"
DISJOINT_WITH, PROPERTY_DISJOINT_WITH = f"<{t.OWL}disjointWith>", f"<{t.OWL}propertyDisjointWith>"


@dataclass
class Context:
    """What the knowledge base already holds and is closed: the rules join new facts with it."""

    types: Callable[[str], set[str]] = lambda node: set()
    objects: Callable[[str, str], set[str]] = lambda s, p: set()
    subjects: Callable[[str, str], set[str]] = lambda p, o: set()
    about: Callable[[str], set[tuple[str, str]]] = lambda node: set()  # (p, o) of node's facts
    pointing: Callable[[str], set[tuple[str, str]]] = lambda node: set()  # (s, p) of facts with object node

    def prefetch(self, nodes: Iterable[str]) -> None:
        """A hint: these nodes' rows will be asked for (a stored context loads them at once)."""

    def present(self, nodes: Iterable[str]) -> set[str]:
        """Those of ``nodes`` the context holds facts about or pointing at."""
        return set()


@dataclass(frozen=True)
class Inconsistency:
    """A rule whose conclusion is false: the knowledge base has no model."""

    rule: str  # the W3C rule name, e.g. cax-dw
    nodes: tuple[str, ...]  # the individuals (and classes or properties) involved
    text: str  # what is wrong, with {0}, {1}... for the nodes

    @property
    def message(self) -> str:
        return f"{self.rule}: " + self.text.format(*(t.local_name(n) for n in self.nodes))

    def to_json(self) -> dict[str, object]:
        """What `pmk assert --json` and `pmk kb check --json` show of it: the rule, the message,
        and the named nodes (local names; a blank node names nothing a user can look up)."""
        return {"rule": self.rule, "message": self.message,
                "nodes": [t.lexical(n) if t.is_literal(n) else t.local_name(n) for n in self.nodes if not t.is_bnode(n)]}

    def renamed(self, rename: dict[str, str]) -> Inconsistency:
        return Inconsistency(self.rule, tuple(rename.get(n, n) for n in self.nodes), self.text)


class Facts:
    """What the fixpoint knows: the new facts, indexed three ways, over the context's."""

    def __init__(self, ctx: Context, tb: TBox) -> None:
        self.ctx = ctx
        # Facts over an anonymous inverse ([ owl:inverseOf holds ]) are generalised RDF: owlrl
        # drops them from the closure it returns, so the context lacks them. They are read
        # here from the named property's facts instead.
        self.anonymous = {q: ps for q, ps in tb.inverses.items() if t.is_bnode(q)}
        self.spo: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        self.pos: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        self.ops: dict[str, set[tuple[str, str]]] = defaultdict(set)
        self.equalities = False  # a sameAs was derived: eq-rep applies to every later fact

    def has(self, s: str, p: str, o: str) -> bool:
        return o in self.spo[s][p]

    def put(self, s: str, p: str, o: str) -> None:
        self.spo[s][p].add(o)
        self.pos[p][o].add(s)
        self.ops[o].add((s, p))

    def types(self, x: str) -> set[str]:
        return self.spo[x][TYPE] | self.ctx.types(x)

    def objects(self, s: str, p: str) -> set[str]:
        found = self.spo[s][p] | self.ctx.objects(s, p)
        for q in self.anonymous.get(p, ()):
            found |= self.ctx.subjects(q, s)
        return found

    def subjects(self, p: str, o: str) -> set[str]:
        found = self.pos[p][o] | self.ctx.subjects(p, o)
        for q in self.anonymous.get(p, ()):
            found |= self.ctx.objects(o, q)
        return found

    def about(self, x: str) -> set[tuple[str, str]]:
        """(p, o) of every fact with subject x."""
        found = {(p, o) for p, objs in self.spo[x].items() for o in objs} | self.ctx.about(x)
        for p, qs in self.anonymous.items():
            found |= {(p, y) for q in qs for y in self.ctx.subjects(q, x)}
        return found

    def pointing(self, x: str) -> set[tuple[str, str]]:
        """(s, p) of every fact with object x."""
        found = self.ops[x] | self.ctx.pointing(x)
        for p, qs in self.anonymous.items():
            found |= {(y, p) for q in qs for y in self.ctx.objects(x, q)}
        return found


Add = Callable[[Triple], None]
Flag = Callable[[Inconsistency], None]


def type_rules(tb: TBox, f: Facts, x: str, c: str, add: Add, flag: Flag) -> None:
    """Rules with an ``x rdf:type c`` premise."""
    for d in tb.supers.get(c, ()):  # cax-sco, cax-eqc1/2 (the closure's subsumptions)
        if d != c:
            add((x, TYPE, d))
    hv = tb.has_value.get(c)
    if hv:
        add((x, hv[0], hv[1]))  # cls-hv1
    every = tb.every.get(c)
    if every:
        for y in f.objects(x, every[0]):  # cls-avf, the restriction's side
            if not t.is_literal(y):
                add((y, TYPE, every[1]))
            elif c in tb.value_every:
                _datatype(tb, f, x, every[0], y, every[1], "owl:allValuesFrom on {1}", add, flag)
    have = None
    for inter in tb.inter_by_member.get(c, ()):  # cls-int1
        have = have if have is not None else f.types(x)
        if all(m in have for m in tb.intersections[inter]):
            add((x, TYPE, inter))
    for r in tb.some_by_filler.get(c, ()):  # cls-svf1, the filler's side
        for w in f.subjects(tb.some[r][0], x):
            add((w, TYPE, r))
    if c in tb.max_card:
        _max_card(tb, f, x, c, add, flag)
    for r in tb.max_by_class.get(c, ()):  # cls-maxqc1/3, the qualifying class's side
        p = tb.max_card[r][0]
        for w in f.subjects(p, x):  # type: ignore[arg-type]
            if r in f.types(w):
                _max_card(tb, f, w, r, add, flag)
    for key in tb.keys.get(c, ()):  # prp-key, the class's side
        _key(f, x, c, key, add)
    if c == t.NOTHING:
        flag(Inconsistency("cls-nothing2", (x,), "{0} is a member of owl:Nothing"))
    for d in tb.disjoint.get(c, ()):  # cax-dw, cax-adc
        if d in f.types(x):
            first, second = sorted((c, d))
            rule = "cax-dw" if _stated(f, c, DISJOINT_WITH, d) else "cax-adc"  # else only an AllDisjointClasses lists them
            have = f.types(x)
            flag(Inconsistency(rule, (x, first, second), "{0} is a member of the disjoint classes "
                               f"{describe(tb, first, have)} and {describe(tb, second, have)}"))
    for d in tb.complement.get(c, ()):  # cls-com
        if d in f.types(x):
            first, second = sorted((c, d))
            have = f.types(x)
            flag(Inconsistency("cls-com", (x, first, second), "{0} is a member of "
                               f"{describe(tb, first, have)} and of its complement {describe(tb, second, have)}"))


def property_rules(tb: TBox, f: Facts, s: str, p: str, o: str, add: Add, flag: Flag) -> None:
    """Rules with an ``s p o`` premise, p not rdf:type."""
    obj = not t.is_literal(o)
    for c in tb.domain.get(p, ()):  # prp-dom
        add((s, TYPE, c))
    # a literal takes part as a node (generalised RDF, as in owlrl: "1" rdf:type ex:C can go on
    # to ex:C's restrictions); entail drops the facts about it at the end
    for c in tb.range.get(p, ()):  # prp-rng
        add((o, TYPE, c))
    for q in tb.superprops.get(p, ()):  # prp-spo1, prp-eqp1/2
        add((s, q, o))
    for q in tb.inverses.get(p, ()):  # prp-inv1/2
        add((o, q, s))
    if p in tb.symmetric_set:  # prp-symp
        add((o, p, s))
    if obj:
        if p in tb.transitive_set:  # prp-trp, both premises
            for z in list(f.objects(o, p)):
                add((s, p, z))
            for w in list(f.subjects(p, s)):
                add((w, p, o))
    if p in tb.functional_set:  # prp-fp
        for y in list(f.objects(s, p)):
            if y != o:
                add((o, SAME, y))
    if p in tb.inv_functional_set:  # prp-ifp
        for w in list(f.subjects(p, o)):
            if w != s:
                add((s, SAME, w))
    for q, links, i in tb.chain_links.get(p, ()):  # prp-spo2, the triple at each place in the chain
        _chain(f, s, o, q, links, i, add)
    for r in tb.hv_by_pv.get((p, o), ()):  # cls-hv2
        add((s, TYPE, r))
    for r in tb.some_by_p.get(p, ()):  # cls-svf1 / cls-svf2
        filler = tb.some[r][1]
        if filler == t.THING or (filler in f.types(o) if obj else filler in _literal_types(tb, o) or f.has(o, TYPE, filler)):
            add((s, TYPE, r))
    if obj:
        for r in tb.every_by_p.get(p, ()):  # cls-avf, the property's side
            if r in f.types(s):
                add((o, TYPE, tb.every[r][1]))
    elif p in tb.value_props:
        for r in tb.every_by_p.get(p, ()):  # cls-avf with a datatype, the property's side
            if r in tb.value_every and r in f.types(s):
                _datatype(tb, f, s, p, o, tb.every[r][1], "owl:allValuesFrom on {1}", add, flag)
        for d in tb.value_range.get(p, ()):  # prp-rng with a datatype
            _datatype(tb, f, s, p, o, d, "the range of {1}", add, flag)
    for r in tb.max_by_p.get(p, ()):  # cls-maxc1/2, cls-maxqc1-4, the property's side
        if r in f.types(s):
            _max_card(tb, f, s, r, add, flag)
    for c, key in tb.keys_by_p.get(p, ()):  # prp-key, the property's side
        if c in f.types(s):
            _key(f, s, c, key, add)
    _property_checks(tb, f, s, p, o, flag)


def _property_checks(tb: TBox, f: Facts, s: str, p: str, o: str, flag: Flag) -> None:
    if p == DIFFERENT and s == o:  # eq-diff1 with eq-ref: everything is the same as itself
        _different_from_itself(f, s, flag)
    if p in tb.irreflexive_set and s == o:
        flag(Inconsistency("prp-irp", (s, p), "{0} is related to itself by the irreflexive property {1}"))
    if p in tb.asymmetric_set and s in f.objects(o, p):
        a, b = sorted((s, o))
        flag(Inconsistency("prp-asyp", (a, b, p), "{0} and {1} are related both ways by the asymmetric property {2}"))
    for q in tb.prop_disjoint.get(p, ()):  # prp-pdw, prp-adp
        if o in f.objects(s, q):
            first, second = sorted((p, q))
            rule = "prp-pdw" if _stated(f, p, PROPERTY_DISJOINT_WITH, q) else "prp-adp"  # else only an AllDisjointProperties
            flag(Inconsistency(rule, (s, o, first, second), "{0} is related to {1} by the disjoint properties {2} and {3}"))
    if (s, p, o) in tb.negative_set:  # prp-npa1/2
        flag(Inconsistency("prp-npa", (s, p, o), "{0} {1} {2} is stated as a negative property assertion"))


def _stated(f: Facts, a: str, p: str, b: str) -> bool:
    """Whether the ontology states ``a p b`` or ``b p a`` (a disjointWith, a propertyDisjointWith):
    the TBox's table merges them with the pairs of an AllDisjoint list, and the finding's rule
    name says which axiom the user wrote. Asked only when a finding is made."""
    return b in f.objects(a, p) or a in f.objects(b, p)


def _different_from_itself(f: Facts, x: str, flag: Flag) -> None:
    """eq-diff1 for ``x differentFrom x``. It is mostly eq-rep's copy of ``x differentFrom y``
    once x and y were found the same: the finding then names x and y (the same finding as
    eq-diff1's on the pair, so it is reported once), never "x and x"."""
    equal = (f.objects(x, SAME) | f.subjects(SAME, x)) - {x}
    partners = sorted(y for y in (f.objects(x, DIFFERENT) | f.subjects(DIFFERENT, x)) if y in equal)
    for y in partners:
        a, b = sorted((x, y))
        flag(Inconsistency("eq-diff1", (a, b), "{0} and {1} are stated different and entailed the same"))
    if not partners:  # stated so: x owl:differentFrom x
        flag(Inconsistency("eq-diff1", (x,), "{0} is stated different from itself"))


def equality_rules(tb: TBox, f: Facts, x: str, y: str, add: Add, flag: Flag) -> None:
    """eq-sym, eq-trans, eq-rep-s, eq-rep-o and eq-diff1 for a new ``x owl:sameAs y``."""
    add((y, SAME, x))
    for z in list(f.objects(y, SAME)):
        if z != x:
            add((x, SAME, z))
    for p, o in list(f.about(x)):
        if p != SAME:
            add((y, p, o))
    for s, p in list(f.pointing(x)):
        if p != SAME:
            add((s, p, y))
    if x != y and (y in f.objects(x, DIFFERENT) or x in f.objects(y, DIFFERENT)):  # x sameAs x: eq-rep's copy, no news
        a, b = sorted((x, y))
        flag(Inconsistency("eq-diff1", (a, b), "{0} and {1} are stated different and entailed the same"))
    if y in tb.different.get(x, ()):
        a, b = sorted((x, y))
        flag(Inconsistency("eq-diff2", (a, b), "{0} and {1} are members of an owl:AllDifferent and entailed the same"))
    if t.is_literal(x) and t.is_literal(y):  # cax-dw over the literals' datatypes (owlrl's dt-type2 types)
        have = sorted(set(_literal_types(tb, x)) | set(_literal_types(tb, y)))
        for i, first in enumerate(have):
            for second in have[i + 1:]:
                if frozenset((first, second)) in tb.datatype_disjoint_set:
                    a, b = sorted((x, y))
                    flag(Inconsistency("cax-dw", (a, b, first, second),
                                       "the values {0} and {1} are entailed the same, of the disjoint datatypes {2} and {3}"))


def replace_equals(f: Facts, s: str, p: str, o: str, add: Add, flag: Flag) -> None:
    """eq-rep-s and eq-rep-o for a new ``s p o``: the same fact about everything equal to s or o."""
    for s2 in f.objects(s, SAME):
        add((s2, p, o))
    for o2 in f.objects(o, SAME):
        add((s, p, o2))
    if p == DIFFERENT and s != o and o in f.objects(s, SAME):  # eq-diff1, the differentFrom side (s == o: _different_from_itself)
        a, b = sorted((s, o))
        flag(Inconsistency("eq-diff1", (a, b), "{0} and {1} are stated different and entailed the same"))


def describe(tb: TBox, c: str, types: set[str] | frozenset[str] = frozenset()) -> str:
    """A class as a message names it, ready for :meth:`Inconsistency.message`'s format (braces
    doubled): a named class by its local name; an anonymous one by what it says, a restriction
    with the named classes it belongs to ("the restriction 'at most 0 tagId' of Mug"), preferring
    those among ``types`` (the individual's): a blank node's label tells a user nothing."""
    return _described(tb, c, set(types), 0).replace("{", "{{").replace("}", "}}")


def _described(tb: TBox, c: str, types: set[str], depth: int) -> str:
    if not t.is_bnode(c):
        return t.local_name(c)
    inner = _anonymous(tb, c, depth)
    if c not in tb.max_card and c not in tb.has_value and c not in tb.some and c not in tb.every:
        return inner if depth else f"the class '{inner}'"
    if depth:
        return f"({inner})"
    top = owners(tb, c, types)
    return f"the restriction '{inner}'" + (f" of {', '.join(t.local_name(d) for d in top)}" if top else "")


def owners(tb: TBox, r: str, types: set[str] | frozenset[str] = frozenset()) -> list[str]:
    """The named classes an anonymous restriction belongs to (those among ``types`` when any
    are), the most general of them: the class that states it, not each subclass of that."""
    named = {d for d, sups in tb.supers.items() if t.is_iri(d) and r in sups}
    found = (named & set(types)) or named
    return sorted(d for d in found if not any(e != d and e in found for e in tb.supers.get(d, ())))


def _anonymous(tb: TBox, c: str, depth: int) -> str:
    """What an anonymous class says, close to Manchester syntax ("at most 0 tagId", "hasPart some Handle")."""
    def name(d: str) -> str:
        return _described(tb, d, set(), depth + 1) if depth < 3 else "..."

    if c in tb.max_card:
        p, n, filler = tb.max_card[c]
        return f"at most {n} {t.local_name(str(p))}" + (f" {name(str(filler))}" if filler else "")
    if c in tb.has_value:
        p, v = tb.has_value[c]
        return f"{t.local_name(p)} value {t.lexical(v) if t.is_literal(v) else t.local_name(v)}"
    if c in tb.some:
        return f"{t.local_name(tb.some[c][0])} some {name(tb.some[c][1])}"
    if c in tb.every:
        return f"{t.local_name(tb.every[c][0])} only {name(tb.every[c][1])}"
    if c in tb.intersections:
        return " and ".join(name(d) for d in tb.intersections[c])
    if tb.complement.get(c):
        return "not " + name(tb.complement[c][0])
    return "an anonymous class"


def _datatype(tb: TBox, f: Facts, s: str, p: str, value: str, d: str, why: str, add: Add, flag: Flag) -> None:
    """cls-avf or prp-rng typing the literal ``value`` (of ``s p value``) with the datatype d.
    The W3C tables name the failure dt-not-type (``lt rdf:type dt`` is false when lt's value
    is not in dt's value space): neither cls-avf nor prp-rng has a false conclusion of its own.
    owlrl reports it as cax-dw, through the disjointness axioms of the datatypes its input uses;
    the datatype map (:func:`tbox.value_in`) also sees values out of a datatype's interval or pattern."""
    inside = value_in(d, value)
    if inside is False:
        lexical, own, lang = t.literal_parts(value)
        shown = f"{lexical}@{lang}" if lang else f"{lexical} ({t.local_name(own) if own else 'string'})"
        shown = shown.replace("{", "{{").replace("}", "}}")
        flag(Inconsistency("dt-not-type", (s, p, value, d),
                           f"{{0}}'s {{1}} value {shown} is not in the value space of {{3}} ({why})"))
    if d in tb.read_classes and d not in _literal_types(tb, value):
        # owlrl types the literal d (generalised RDF), false or not: a someValuesFrom d reads it (cls-svf1)
        add((value, TYPE, d))


def _literal_types(tb: TBox, literal: str) -> list[str]:
    _lexical, datatype, _lang = t.literal_parts(literal)
    return tb.literal_types.get(datatype, []) if datatype else []


def _max_card(tb: TBox, f: Facts, x: str, r: str, add: Add, flag: Flag) -> None:
    p, n, filler = tb.max_card[r]
    values = [y for y in f.objects(x, p) if not filler or filler in f.types(y)]  # type: ignore[arg-type]
    if n == 0 and values:  # cls-maxc1, cls-maxqc1/2
        value = sorted(values)[0]
        shown = t.lexical(value).replace("{", "{{").replace("}", "}}") if t.is_literal(value) else "{2}"  # a node may be renamed
        # the property and the restriction's classes join the nodes (after those the text shows) for the JSON's "nodes"
        flag(Inconsistency("cls-maxqc1" if filler else "cls-maxc1", (x, r, value, str(p), *owners(tb, r, f.types(x))),
                           "{0} is a member of " + describe(tb, r, f.types(x)) + f" and has the value {shown}"))
    elif n == 1:  # cls-maxc2, cls-maxqc3/4
        for a in values:
            for b in values:
                if a != b:
                    add((a, SAME, b))


def _key(f: Facts, x: str, c: str, key: list[str], add: Add) -> None:
    """prp-key: another member of c with the same values of every key property is x."""
    values = [sorted(f.objects(x, p)) for p in key]
    if not all(values):
        return
    for combo in product(*values):
        others: set[str] | None = None
        for p, v in zip(key, combo):
            got = f.subjects(p, v)
            others = got if others is None else others & got
            if not others:
                break
        for y in others or ():
            if y != x and c in f.types(y):
                add((x, SAME, y))


def _chain(f: Facts, s: str, o: str, q: str, links: list[str], i: int, add: Add) -> None:
    """prp-spo2: the paths through the new ``s links[i] o`` from the chain's start to its end."""
    starts, ends = {s}, {o}
    for p in reversed(links[:i]):
        starts = {w for u in starts for w in f.subjects(p, u)}
        if not starts:
            return
    for p in links[i + 1:]:
        ends = {z for u in ends if not t.is_literal(u) for z in f.objects(u, p)}
        if not ends:
            return
    for a in starts:
        for b in ends:
            add((a, q, b))
