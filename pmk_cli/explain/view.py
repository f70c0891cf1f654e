"""What `pmk why` reads: the knowledge base as it is stored, with its leaves marked.

The ontology and its closure are read whole (a few thousand rows for the bundled lab; the IEEE
1872 union's tens of thousands take tens of milliseconds); an individual's rows are read when a
rule first asks about it, and so are the situation's facts of a subject (one run of the packed
part). A fact *holds* when the knowledge base holds it, types as every reader reads them (the
stored most specific ones and their superclasses). A fact is a *leaf* when it was asserted: a
scene's or a stream's row (the asserted graph) or an ontology file's or lab's (the ontology
graph, by source).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, G

Triple = tuple[str, str, str]
TYPE, SUB = t.TYPE, t.SUBCLASS
SPATIAL_GRAPHS = (G.SITUATION, G.INFERRED)


class View:
    def __init__(self, store: Backend, spatial: Iterable[str] = ()) -> None:
        self.store = store
        self.spo: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        self.pos: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        self.leaf_src: dict[Triple, str] = {}  # leaf -> its source (an ontology's name, a scene individual's src)
        self.asserted: set[Triple] = set()  # the leaves of the asserted graph
        self.asserted_src: dict[Triple, str] = {}  # ... and their src (a scene's individual): a scene's word wins over a lab's
        self.spatial = set(spatial)  # the predicates the situation stores (packed)
        self._loaded: set[str] = set()
        self._spatial_loaded: set[str] = set()
        self._asked: set[tuple[str, str]] = set()
        self.boxes: dict[str, tuple[list[float], list[float]]] | None = None  # the stored AABBs, read when a spatial rule asks
        self.single = set(store.meta("single_valued", []) or [])  # type: ignore[arg-type]
        self.ontology: set[Triple] = set()
        # what the ontology files say, apart: a class expression is read from its own triples,
        # never from the closure's copies (eq-rep-o rewrites a restriction's hasValue too)
        self.told_spo: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        self.told_pos: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        for g, s, p, o, src in self.store.quads((G.ONTOLOGY, G.CLOSURE)):
            self._put(s, p, o)
            if g == G.ONTOLOGY:
                self.leaf_src.setdefault((s, p, o), src)
                self.ontology.add((s, p, o))
                self.told_spo[s][p].add(o)
                self.told_pos[p][o].add(s)

    def _put(self, s: str, p: str, o: str) -> None:
        self.spo[s][p].add(o)
        self.pos[p][o].add(s)

    # ---- reading individuals on demand -------------------------------------------------
    def load(self, nodes: Iterable[str]) -> None:
        todo = sorted({n for n in nodes if n not in self._loaded and not t.is_literal(n)})
        if not todo:
            return
        self._loaded.update(todo)
        for g, s, p, o, src in self.store.quads_for_subjects(todo, (G.ASSERTED, G.INFERRED)):
            self._put(s, p, o)
            if g == G.ASSERTED:
                self.leaf_src.setdefault((s, p, o), src)
                self.asserted_src[s, p, o] = src
                self.asserted.add((s, p, o))

    def _spatial_of(self, s: str) -> None:
        if s in self._spatial_loaded or not self.spatial or t.is_literal(s):
            return
        self._spatial_loaded.add(s)
        for graph in SPATIAL_GRAPHS:
            terms, flat = self.store.subject_ids(graph, s)
            want = {k for k, term in enumerate(terms) if term in self.spatial}
            for a, p, b in zip(flat[0::3], flat[1::3], flat[2::3]):
                if p in want:
                    self._put(terms[a], terms[p], terms[b])

    # ---- what holds -----------------------------------------------------------------------
    def _inverse_of(self, p: str) -> str | None:
        """The named property an anonymous one ([ owl:inverseOf q ]) inverts: its facts are
        generalised RDF, which the knowledge base does not store; they are read from q's."""
        return self.one(p, f"<{t.OWL}inverseOf>") if t.is_bnode(p) else None

    def objects(self, s: str, p: str) -> set[str]:
        if t.is_literal(s):
            return self.literal_same(s) if p == f"<{t.OWL}sameAs>" else set()
        q = self._inverse_of(p)
        if q is not None:
            return self.subjects(q, s)
        self.load([s])
        if p in self.spatial:
            self._spatial_of(s)
        found = self.spo[s].get(p, set())
        return found | self.implied_types(s) if p == TYPE else found

    def literal_same(self, lit: str) -> set[str]:
        """The literals equal to ``lit`` by prp-fp (two values of one subject's functional
        property): generalised RDF, which the knowledge base does not store (a fact about a
        literal) but which carries eq-rep-o to the property's other values, as in owlrl."""
        functional = self.pos[TYPE].get(f"<{t.OWL}FunctionalProperty>", set())
        seen, todo = {lit}, [lit]
        while todo:
            value = todo.pop()
            for p in functional:
                for u in self.subjects(p, value):
                    for other in self.objects(u, p):
                        if t.is_literal(other) and other not in seen:
                            seen.add(other)
                            todo.append(other)
        return seen if len(seen) > 1 else set()

    def subjects(self, p: str, o: str) -> set[str]:
        """Subjects of ``p`` with object ``o``: those of the ontology, the loaded ones, and the
        stored ones (one query; situation facts are read by subject only)."""
        q = self._inverse_of(p)
        if q is not None:
            return self.objects(o, q)
        if (p, o) not in self._asked:
            self._asked.add((p, o))
            self.load(s for _g, s in self.store.subjects(p, o))
        return set(self.pos[p].get(o, set()))

    def implied_types(self, x: str) -> set[str]:
        """The superclasses of x's stored types (a scene individual's are not stored)."""
        direct = self.spo[x].get(TYPE, set())
        return {d for c in direct for d in self.spo[c].get(SUB, ())}

    def types(self, x: str) -> set[str]:
        return self.objects(x, TYPE)

    def holds(self, fact: Triple) -> bool:
        s, p, o = fact
        return o in self.objects(s, p)

    def replaced(self, fact: Triple) -> bool:
        """A value OWL 2 RL entails by a class default (cls-hv1) that pmk does not keep: a
        single-valued feature keeps one value (a filled object's mass is its sum). Its copies on
        super-properties stay, so their derivations go through it."""
        s, p, o = fact
        if p not in self.single or self.holds(fact):
            return False
        on = f"<{t.OWL}onProperty>"
        return any(self.one(r, on) == p for r in self.told(f"<{t.OWL}hasValue>", o) if r in self.types(s))

    def about(self, x: str) -> set[tuple[str, str]]:
        """(p, o) of x's facts (the situation's too)."""
        self.load([x])
        self._spatial_of(x)
        return {(p, o) for p, objs in self.spo[x].items() for o in objs}

    def is_leaf(self, fact: Triple) -> bool:
        if fact[0] not in self._loaded and fact not in self.leaf_src:
            self.load([fact[0]])
        return fact in self.leaf_src

    # ---- the TBox, as a rule reads it --------------------------------------------------------
    def one(self, s: str, p: str) -> str | None:
        """The value the ontology files give (a restriction's onProperty, a list's first)."""
        found = self.told_spo[s].get(p)
        return min(found) if found else None

    def told(self, p: str, o: str) -> set[str]:
        """Subjects of the ontology files' triples ``? p o``."""
        return self.told_pos[p].get(o, set())

    def rdf_list(self, head: str) -> list[str]:
        out, seen = [], set()
        nil = f"<{t.RDF}nil>"
        while head != nil and head not in seen:
            seen.add(head)
            first = self.one(head, f"<{t.RDF}first>")
            if first is None:
                break
            out.append(first)
            head = self.one(head, f"<{t.RDF}rest>") or nil
        return out

    def structure(self, node: str) -> list[Triple]:
        """The triples that define a blank node (a restriction, a list, a class expression), and
        those of the blank nodes they name: written as one axiom with the triple that uses it."""
        out: list[Triple] = []
        todo, seen = [node], set()
        while todo:
            n = todo.pop()
            if n in seen or not t.is_bnode(n):
                continue
            seen.add(n)
            for p, objs in sorted(self.spo[n].items()):
                for o in sorted(objs):
                    if (n, p, o) in self.ontology:
                        out.append((n, p, o))
                        todo.append(o)
        return out
