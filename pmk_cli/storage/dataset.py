"""The knowledge base as a SPARQL dataset: the quads every SPARQL view of it holds (the
embedded index of :mod:`sparql`, a server's public graphs in :mod:`remote`).

The default graph is the union of DEFAULT: the union graph (every graph's rows, with the implied
types and one value per single-valued property, the value every command shows) and the packed
situation; each named graph is also there under its own IRI (protocol.GRAPH_IRI) for those who
want to see what was asserted and inferred.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator

from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import GRAPH_IRI, PRECEDENCE, SITUATION_PARTS, Backend, G
from pmk_cli.storage.terms import SUBCLASS, TYPE

UNION = "https://w3id.org/pmk/graph/union"


def union_triples(store: Backend) -> set[tuple[str, str, str]]:
    """What the knowledge base says, as SPARQL's default graph has it: every graph, the
    implied types, one value per single-valued property (the value every command shows)."""
    return set(_union(store, _with_implied_types(list(store.all_rows()))))


def _union(store: Backend, rows: list[tuple[int, str, str, str]]) -> list[tuple[str, str, str]]:
    single = set(store.meta("single_valued", []))  # type: ignore[arg-type]
    rank = {int(g): i for i, g in enumerate(PRECEDENCE)}
    best: dict[tuple[str, str], int] = {}
    for g, s, p, o in rows:
        if p in single:
            key, r = (s, p), rank[g]
            if r < best.get(key, 99):
                best[key] = r
    return [(s, p, o) for g, s, p, o in rows if p not in single or rank[g] == best[(s, p)]]


def _with_implied_types(rows: list[tuple[int, str, str, str]],
                        supers: dict[str, set[str]] | None = None) -> list[tuple[int, str, str, str]]:
    """The rows plus the superclass memberships that are implied and not stored (a scene
    individual keeps only its most specific types), in the inferred graph, as owlrl gives them.
    ``supers``: each class's stored superclasses, when ``rows`` are not all the rows."""
    known = supers is not None
    supers = supers or {}
    types: dict[str, set[str]] = {}
    for _g, s, p, o in rows:
        if p == SUBCLASS and not known:
            supers.setdefault(s, set()).add(o)
        elif p == TYPE:
            types.setdefault(s, set()).add(o)
    extra = [(int(G.INFERRED), s, TYPE, d) for s, have in types.items()
             for d in sorted({d for c in have for d in supers.get(c, ())} - have)]
    return rows + extra


# The default graph a query sees is the union of these graphs: the rows, resolved to one value
# per single-valued property, and the packed situation (spatial facts are never single-valued,
# so they need no resolution and are written once, not twice).
SPATIAL_EXTRA = "https://w3id.org/pmk/graph/union-situation"
DEFAULT = (UNION, GRAPH_IRI[G.SITUATION], SPATIAL_EXTRA)


Quad = tuple[str, str, str, str]  # graph IRI (bare), s, p, o (N-Triples terms)
EPISODE = t.kb("episode-")[:-1]  # an episode's node: the prefix of <...#episode-N>
MIXED = {GRAPH_IRI[G.SITUATION]: G.SITUATION, GRAPH_IRI[G.INFERRED]: G.INFERRED}  # named graphs rows and a packed part both fill


def row_quads(store: Backend) -> Iterator[list[Quad]]:
    """The index's quads (graph IRI, s, p, o) but the packed situation's, in batches: the
    resolved rows in the union graph, then every named graph."""
    return subject_quads(store, None)


def subject_quads(store: Backend, subjects: Collection[str] | None,
                  patterns: Collection[tuple[str, str | None, str | None]] | None = None) -> Iterator[list[Quad]]:
    """:func:`row_quads` of only the rows whose subject is one of ``subjects`` (None: all), in
    the union graph and every named graph. They depend only on those subjects' rows (episodes:
    their nodes') and on the class hierarchy (the subclass rows that imply types). ``patterns``:
    only the quads of the rows that match one of these (s, p, o) (None: any), which depend only
    on those rows where a pattern names all of (s, p) that a single value or implied types are
    chosen from (:func:`delta.index.patterns` does): an ontology class that every can is a
    component of has a row per can, and a write that moved one can needs one of them."""
    if subjects is None:
        rows = [(g, s, p, o) for g, s, p, o, _src in store.quads(tuple(G))]
        rows += [(int(G.TEMPORAL), s, p, o) for s, p, o in store.episode_triples()]
        supers = None
    else:
        wanted = sorted(subjects)
        rows = list(store.rows_for_subjects(wanted))
        episodes = {int(x[len(EPISODE):-1]) for x in wanted if x.startswith(EPISODE) and x[len(EPISODE):-1].isdigit()}
        if episodes:
            rows += [(int(G.TEMPORAL), s, p, o) for s, p, o in store.episode_triples(episodes)]
        if patterns is not None:
            keep = set(patterns)
            rows = [r for r in rows if (r[1], r[2], r[3]) in keep or (r[1], r[2], None) in keep or (r[1], None, None) in keep]
        classes = {o for _g, _s, p, o in rows if p == TYPE}
        supers = {c: {o for _g, o in store.objects(c, SUBCLASS)} for c in sorted(classes)}
    rows = _with_implied_types(rows, supers)
    yield [(UNION, s, p, o) for s, p, o in _union(store, rows)]
    iris = {int(g): GRAPH_IRI[g] for g in G}
    yield [(iris[g], s, p, o) for g, s, p, o in rows]


def situation_quads(store: Backend, terms: Collection[str] | None = None, subjects: Collection[str] = (),
                    parts: Collection[G] = SITUATION_PARTS) -> Iterator[list[Quad]]:
    """The packed situation's quads, a chunk of terms at a time (a 10,000-object KB holds
    over two million spatial facts; spatial facts are never single-valued, so they need no
    resolution and are in the default graph through SITUATION and SPATIAL_EXTRA). With
    ``terms``, only the facts one of whose ends (subject or object) is one of them, and, in
    the named graphs rows also fill (MIXED), those whose subject is one of ``subjects``.
    ``parts``: of only these packed parts."""
    for g in (g for g in SITUATION_PARTS if g in parts):
        names, flat = store.situation_ids(g)
        graphs = [GRAPH_IRI[g]] if g == G.SITUATION else [GRAPH_IRI[g], SPATIAL_EXTRA]
        for graph in graphs:
            part = flat if terms is None else _touching(names, flat, terms, subjects if graph in MIXED else ())
            step = 3 * 65536
            for at in range(0, len(part), step):
                chunk = part[at:at + step]
                yield [(graph, names[a], names[b], names[c]) for a, b, c in zip(chunk[0::3], chunk[1::3], chunk[2::3])]


def _touching(names: list[str], flat, terms: Collection[str], subjects: Collection[str]):
    """The triples of ``flat`` (s, p, o indexes into ``names``) with an end in ``terms`` or
    their subject in ``subjects``, as a flat array (numpy: a part has millions of triples)."""
    import numpy as np

    ids = {x: k for k, x in enumerate(names)}
    end, subject = np.zeros(len(names) + 1, dtype=bool), np.zeros(len(names) + 1, dtype=bool)
    end[[ids[x] for x in terms if x in ids]] = True
    subject[[ids[x] for x in subjects if x in ids]] = True
    triples = np.frombuffer(flat, dtype=np.uint32).reshape(-1, 3) if len(flat) else np.zeros((0, 3), np.uint32)
    keep = end[triples[:, 0]] | end[triples[:, 2]] | subject[triples[:, 0]]
    return triples[keep].reshape(-1).tolist()


Key = tuple[str, "str | None"]  # (predicate, object) of the quads a query can match; object None: any


def key_quads(store: Backend, keys: Collection[Key], budget: int | None = None) -> list[list[Quad]] | None:
    """The dataset's quads whose (predicate, object) one of ``keys`` matches (object None: any
    object), in batches: exactly ``{q for q in dataset_quads(store) if q matches}``, made
    without the others (a 10,000-object KB's dataset is 3.1 million quads; pmk:on's are
    10,000). None when there would be more than about ``budget`` of them: counted (SQLite's
    index counts, the packed parts' masks) before any is made. What each kind of key needs
    beside its own rows:

    - a single-valued property: all its rows, whatever the object (the union graph's value of
      (s, p) is chosen among every graph's rows of (s, p));
    - rdf:type: the superclasses (the subclass rows) for the implied types, and for a type C
      the rows typing a subject C or a subclass of C (what implies C);
    - the episodes' triples and the packed situation's facts (by predicate and object id, in
      numpy) are filtered the same way.

    The stored terms are N-Triples as :mod:`terms` writes them (IRIs unescaped, as Oxigraph
    reads them back), so an object is matched by its string."""
    single = set(store.meta("single_valued", []) or [])  # type: ignore[arg-type]
    whole = {p for p, o in keys if o is None}  # any object
    objects: dict[str, set[str]] = {}  # these objects only
    for p, o in keys:
        if p not in whole:
            objects.setdefault(p, set()).add(o)  # type: ignore[arg-type]

    def wanted(p: str, o: str) -> bool:
        return p in whole or o in objects.get(p, ())

    typed = TYPE in whole or TYPE in objects
    supers: dict[str, set[str]] = {}
    if typed:
        for _g, c, _p, d in store.predicate_rows([SUBCLASS]):
            supers.setdefault(c, set()).add(d)
    read = whole | (single & set(objects))  # every row of these is read, then filtered
    fetch = {p: set(o) for p, o in objects.items() if p not in read}
    if TYPE in fetch:  # a type is implied by a stored type of a subclass of it
        fetch[TYPE] |= {c for c, up in supers.items() if up & objects[TYPE]}
    rows = [(int(G.TEMPORAL), s, p, o) for s, p, o in store.episode_triples() if p in read or o in fetch.get(p, ())]
    # each row in its graph and the union graph; the implied types about a stored type's
    # superclasses each (a scene object keeps only its most specific types: 25,000 stored, 206,000
    # implied at 10,000 objects), so the type rows are read to count them (milliseconds)
    others = {p: o for p, o in fetch.items() if p != TYPE}
    if TYPE in read:
        types = list(store.predicate_rows([TYPE]))
        implied = sum(len(supers.get(r[3], ())) for r in types)
    else:  # the rows of the types that imply the wanted ones: one wanted type each, at most
        types = list(store.predicate_rows([], {TYPE: fetch[TYPE]})) if TYPE in fetch else []
        implied = len(types)
    count = 2 * (store.predicate_rows(sorted(read - {TYPE}), others, count=True) + len(rows) + len(types) + implied)
    if budget is not None and count > budget:
        return None
    packed = []
    for g in SITUATION_PARTS:
        names = store.situation_terms(g) or []
        ids = {x: k for k, x in enumerate(names)}
        some = [ids[p] for p in whole if p in ids]
        pairs = [(ids[p], ids[o]) for p, os in objects.items() if p in ids for o in os if o in ids]
        if not some and not pairs:
            continue  # no predicate of this part: its facts are not read (nor numpy imported)
        import numpy as np

        def test(triples, some=some, pairs=pairs):
            keep = np.isin(triples[:, 1], some)
            for p, o in pairs:
                keep |= (triples[:, 1] == p) & (triples[:, 2] == o)
            return keep
        names, kept = store.situation_where(g, test)
        graphs = [GRAPH_IRI[g]] if g == G.SITUATION else [GRAPH_IRI[g], SPATIAL_EXTRA]
        count += len(kept) * len(graphs)
        if budget is not None and count > budget:
            return None
        packed.append((graphs, names, kept))
    rows += types + store.predicate_rows(sorted(read - {TYPE}), others)
    if typed:
        rows = _with_implied_types(rows, supers)
    iris = {int(g): GRAPH_IRI[g] for g in G}
    out = [[(UNION, s, p, o) for s, p, o in _union(store, rows) if wanted(p, o)],
           [(iris[g], s, p, o) for g, s, p, o in rows if wanted(p, o)]]
    if budget is not None and len(out[0]) + len(out[1]) + sum(len(part) * len(graphs) for graphs, _n, part in packed) > budget:
        return None  # counted low: the strings are not made
    for graphs, names, part in packed:
        facts = [(names[a], names[b], names[c]) for a, b, c in part.tolist()]
        out += [[(graph, s, p, o) for s, p, o in facts] for graph in graphs]
    return out


def dataset_quads(store: Backend) -> set[Quad]:
    """Every quad of the knowledge base's SPARQL dataset (what the index holds), as a set."""
    return {q for quads in (row_quads(store), situation_quads(store)) for batch in quads for q in batch}


def touched_quads(store: Backend, subjects: Collection[str], terms: Collection[str]) -> set[Quad]:
    """Every dataset quad that can change when the rows of ``subjects`` (and the episodes whose
    nodes they are) and the packed situation facts with an end in ``terms`` change: the quads
    whose subject is one of ``subjects`` in the union graph and every named graph, and the
    packed parts' quads (in SITUATION, INFERRED and SPATIAL_EXTRA) with an end in ``terms``.

    For two states A and B of a knowledge base whose difference is bounded by (subjects, terms)
    (what :attr:`SQLiteStore.last_touched` gives for a write from A to B; the class hierarchy
    and the single-valued properties the same), every other quad is in both or in neither, so
    ``dataset_quads(A) - dataset_quads(B) == touched_quads(A, ...) - touched_quads(B, ...)`` and
    the other way round: a copy of A's dataset (a server's) becomes B's by deleting the first
    difference and inserting the second."""
    out = {q for batch in subject_quads(store, subjects) for q in batch}
    out.update(q for batch in situation_quads(store, terms, subjects) for q in batch)
    return out


def touched_difference(before: Backend, after: Backend, subjects: Collection[str],
                       terms: Collection[str]) -> tuple[set[Quad], set[Quad]]:
    """``(touched_quads(before) - touched_quads(after), touched_quads(after) - touched_quads(before))``
    without making a string quad of every touched packed fact: ten objects moved at 1,000
    objects touch ~20,000 of them, of which a few hundred change (73 ms a side as strings,
    a server write's biggest cost). The packed parts are compared as integer keys in one term
    numbering; only the rows' quads (few) and the packed facts that differ become strings."""
    import numpy as np

    rows = [{q for batch in subject_quads(st, subjects) for q in batch} for st in (before, after)]
    code: dict[str, int] = {}
    keys: list[dict[str, list]] = [{}, {}]  # per side: graph -> arrays of packed keys
    for side, st in enumerate((before, after)):
        for g in SITUATION_PARTS:
            names, flat = st.situation_ids(g)
            graphs = [GRAPH_IRI[g]] if g == G.SITUATION else [GRAPH_IRI[g], SPATIAL_EXTRA]
            remap = np.array([code.setdefault(x, len(code)) for x in names] or [0], dtype=np.int64)
            for graph in graphs:
                part = np.asarray(_touching(names, flat, terms, subjects if graph in MIXED else ()), dtype=np.int64)
                triples = remap[part.reshape(-1, 3)] if len(part) else np.zeros((0, 3), np.int64)
                keys[side].setdefault(graph, []).append(triples)
    width = max(len(code), 1)
    if width ** 3 >= 2 ** 63:
        raise OverflowError("too many terms to compare as packed keys")
    term = {k: x for x, k in code.items()}

    def packed(side: int, graph: str):
        t3 = np.concatenate(keys[side].get(graph) or [np.zeros((0, 3), np.int64)])
        return np.unique((t3[:, 0] * width + t3[:, 1]) * width + t3[:, 2])

    def key(q: Quad) -> int | None:
        s, p, o = (code.get(x) for x in q[1:])
        return None if s is None or p is None or o is None else (s * width + p) * width + o

    def quads(graph: str, ks) -> set[Quad]:
        return {(graph, term[int(k) // width // width], term[int(k) // width % width], term[int(k) % width]) for k in ks}

    packs = {graph: (packed(0, graph), packed(1, graph)) for graph in keys[0].keys() | keys[1].keys()}
    out: list[set[Quad]] = []
    for this, other in ((0, 1), (1, 0)):
        # in this side's rows or packed facts, and in neither of the other's
        gone = {q for q in rows[this] - rows[other]
                if q[0] not in packs or (k := key(q)) is None or not np.isin(k, packs[q[0]][other]).item()}
        for graph, sides in packs.items():
            gone |= quads(graph, np.setdiff1d(sides[this], sides[other], assume_unique=True)) - rows[other]
        out.append(gone)
    return out[0], out[1]
