"""One derivation of a fact, down to what was asserted, the smallest pmk finds.

Two passes over the knowledge base as stored (it holds the closure, so a rule instance is a
candidate only when every premise holds):
1. backwards from the fact, every rule instance that concludes it (:mod:`rules`, :mod:`spatial`),
   then the same for each premise: the AND-OR graph of the fact's possible derivations;
2. forwards from the leaves (what was asserted), Knuth's generalisation of Dijkstra's
   algorithm: a fact costs one more than the premises of its cheapest instance together, so
   the derivation kept is the smallest tree, and no fact is its own ancestor (a premise always
   costs less than its conclusion).
Then, leaf by leaf, a derivation that does without it is preferred: every leaf left is needed
(the tests give the leaves to owlrl and take each away in turn).
"""

from __future__ import annotations

import heapq
from collections import defaultdict, deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from pmk_cli.explain.rules import Instance, instances
from pmk_cli.explain.view import View
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
Rules = Callable[[View, Triple], Iterable[Instance]]
BUDGET = 20_000  # facts explored: a transitive property over a huge graph must still answer
UNEXPLAINED = 10_000  # the cost of a fact the closure holds that no rule here gives (it is said so)


@dataclass
class Derivation:
    fact: Triple
    rule: str | None = None  # None: a leaf (asserted), or "closure" (held, no rule named)
    premises: list[Derivation] = field(default_factory=list)
    axiom: tuple[Triple, ...] = ()  # a leaf's triples with its class expressions; a step's, what the rule read
    figures: tuple[tuple[str, object], ...] = ()
    src: str | None = None  # a leaf's source in the knowledge base: an ontology's name, a scene individual

    def leaves(self) -> list[Derivation]:
        if self.rule is None:
            return [self]
        return [leaf for p in self.premises for leaf in p.leaves()]

    def steps(self) -> int:
        return 1 + sum(p.steps() for p in self.premises)


class Search:
    def __init__(self, view: View, rules: list[Rules]) -> None:
        self.view = view
        self.rules = rules
        self.graph: dict[Triple, list[Instance]] = {}
        self.complete = True

    def expand(self, goal: Triple) -> None:
        todo = deque([goal])
        while todo:
            fact = todo.popleft()
            if fact in self.graph:
                continue
            if len(self.graph) >= BUDGET:
                self.complete = False
                return
            found = list(dict.fromkeys(i for rule in self.rules for i in rule(self.view, fact)))
            self.graph[fact] = found
            for inst in found:
                todo.extend(p for p in inst.premises if p not in self.graph)

    def rank(self, exclude: frozenset[Triple] = frozenset()) -> dict[Triple, tuple[int, Instance | None]]:
        """Each fact's least cost and the instance that gives it (None: a leaf)."""
        v = self.view
        waiting: dict[Triple, list[tuple[Triple, Instance]]] = defaultdict(list)
        missing: dict[tuple[Triple, Instance], int] = {}
        heap: list[tuple[int, int, Triple, Instance | None]] = []
        tick = 0
        for fact, found in self.graph.items():
            if fact not in exclude and v.is_leaf(fact):
                heap.append((1, tick, fact, None))
                tick += 1
            else:  # held, so entailed: if no derivation completes, it is said to be the closure's
                heap.append((UNEXPLAINED, tick, fact, None))
                tick += 1
            for inst in found:
                premises = set(inst.premises)
                missing[fact, inst] = len(premises)
                for p in premises:
                    waiting[p].append((fact, inst))
                if not premises:
                    heap.append((1 + bool(inst.axiom), tick, fact, inst))
                    tick += 1
        heapq.heapify(heap)
        best: dict[Triple, tuple[int, Instance | None]] = {}
        while heap:
            cost, _tick, fact, inst = heapq.heappop(heap)
            if fact in best:
                continue
            best[fact] = (cost, inst)
            for conclusion, user in waiting.get(fact, ()):
                key = (conclusion, user)
                missing[key] -= 1
                if missing[key] == 0 and conclusion not in best:
                    total = 1 + bool(user.axiom) + sum(best[p][0] for p in set(user.premises))
                    tick += 1
                    heapq.heappush(heap, (total, tick, conclusion, user))
        return best

    def build(self, goal: Triple, best: dict[Triple, tuple[int, Instance | None]]) -> Derivation:
        found = self._build(goal, best)
        _cover(self.view, found)
        return found

    def _build(self, goal: Triple, best: dict[Triple, tuple[int, Instance | None]]) -> Derivation:
        cost, inst = best[goal]
        v = self.view
        if inst is None:
            unexplained = cost >= UNEXPLAINED and not v.is_leaf(goal)
            return Derivation(goal, "closure" if unexplained else None, axiom=_axiom(v, goal), src=v.leaf_src.get(goal))
        return Derivation(goal, inst.rule, [self._build(p, best) for p in inst.premises], inst.axiom, inst.figures)


def _cover(v: View, top: Derivation) -> None:
    """A step that read a class expression no leaf carries gets it as a leaf of its own (the
    ontology's triples that define it), so that the leaves alone entail the fact."""
    covered = {tr for leaf in top.leaves() for tr in leaf.axiom}

    def visit(d: Derivation) -> None:
        for p in d.premises:
            visit(p)
        if d.rule is not None and d.axiom and not set(d.axiom) <= covered:
            head = min(tr for tr in d.axiom if tr not in covered)
            owner = head[0]
            axiom = tuple(v.structure(owner)) if t.is_bnode(owner) else (head,)
            d.premises.append(Derivation(axiom[0], None, axiom=axiom, src=v.leaf_src.get(axiom[0])))
            covered.update(axiom)

    visit(top)


def _axiom(v: View, fact: Triple) -> tuple[Triple, ...]:
    """A leaf's triples: the fact and the class expressions (blank nodes) it names."""
    out = [fact]
    for term in (fact[0], fact[2]):
        if t.is_bnode(term):
            out += [tr for tr in v.structure(term) if tr not in out]
    return tuple(out)


def derive(view: View, goal: Triple, rules: list[Rules], alternatives: int = 1) -> list[Derivation]:
    """Up to ``alternatives`` derivations of ``goal`` (a fact the knowledge base holds), the
    smallest first, each with only the leaves it needs; [] if pmk finds none."""
    search = Search(view, [instances, *rules])
    search.expand(goal)
    out: list[Derivation] = []
    tried: set[frozenset[Triple]] = set()
    exclude: frozenset[Triple] = frozenset()
    while len(out) < alternatives:
        best = search.rank(exclude)
        if goal not in best or best[goal][0] >= UNEXPLAINED and out:
            break
        found = _needed(search, goal, best, exclude)
        leaves = frozenset(leaf.fact for leaf in found.leaves())
        if leaves in tried:
            break
        tried.add(leaves)
        out.append(found)
        if alternatives == 1:
            break
        exclude = exclude | {min(leaves)}  # the next derivation does without one of these leaves
    return out


def _needed(search: Search, goal: Triple, best, exclude: frozenset[Triple]) -> Derivation:
    """The derivation, with a leaf dropped wherever the rest still derive the goal."""
    found = search.build(goal, best)
    essential: set[Triple] = set()
    for _round in range(64):
        candidates = [leaf.fact for leaf in found.leaves() if leaf.rule is None and leaf.fact not in essential]
        if not candidates:
            break
        leaf = candidates[0]
        again = search.rank(exclude | {leaf})
        if goal in again and again[goal][0] < UNEXPLAINED:
            exclude = exclude | {leaf}
            found = search.build(goal, again)
        else:
            essential.add(leaf)
    return found
