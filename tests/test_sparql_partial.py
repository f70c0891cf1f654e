"""Issue 36: the first SPARQL query after a write, when its patterns name their predicates, runs
on a partial index of only the quads they can match (storage/sparql/keys.py reads the keys from
the query's text, dataset.key_quads makes their quads): the same answers as the whole index,
rows in the same order; and sparql.keys never leaves out a predicate a pattern can match (checked
against rdflib's SPARQL algebra on generated queries), nor takes a variable predicate."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from conftest import PREFIXES, SCENES, Run
from test_sparql_delta import _scene
from test_sparql_delta import objects as scene_objects
from test_sparql_delta import steps as write_steps
from pmk_cli.service.server import Server
from pmk_cli.storage import dataset, sparql
from pmk_cli.storage import terms as t
from pmk_cli.storage.sparql import keys as query_keys
from pmk_cli.storage.sqlite import SQLiteStore

ON, MASS, MATERIAL = t.pmk("on"), t.pmk("mass"), t.pmk("hasMaterial")
SAME = f"<{t.OWL}sameAs>"
EXTRA = PREFIXES + """@prefix ex: <http://example.org/extra#> .
ioc:can01 owl:sameAs ex:tin01 .
ex:tin01 rdfs:label "the tin" ; pmk:hasPlacementRegion ioc:PR5 .
ex:Tumbler rdfs:subClassOf ioc:Wineglass .
ex:glass02 a ex:Tumbler .
"""


@pytest.fixture(scope="module")
def rich(template_kb, tmp_path_factory) -> Path:
    """The case study's scene, an ontology with equality and a subclass, and two stamped asserts
    of a cup whose mass the scene gives (the asserted value over the class's: a single-valued
    property with a row in two graphs), so that episodes open and close."""
    folder = tmp_path_factory.mktemp("rich")
    kb = folder / "pmk.kb"
    shutil.copy(template_kb, kb)
    run = Run(kb)
    assert run("assert", str(SCENES / "serve-wineglass.yaml")).exit_code == 0
    (folder / "extra.ttl").write_text(EXTRA)
    assert run("assert", "--ontology", str(folder / "extra.ttl")).exit_code == 0
    for k, (x, y) in enumerate(((0.40, 0.35), (0.55, 0.20))):
        scene = folder / f"stamped{k}.json"
        scene.write_text(json.dumps({"pmk": 1, "stamp": 10.0 + k, "objects": [
            {"id": "cup01", "class": "Cup", "pose": {"position": [x, y, 0.10]}, "mass": 0.2}]}))
        assert run("assert", str(scene)).exit_code == 0
    return kb


@pytest.fixture(scope="module")
def whole(rich, tmp_path_factory) -> Run:
    """A copy of the rich KB whose whole index is built: every query there runs on it."""
    kb = tmp_path_factory.mktemp("whole") / "pmk.kb"
    shutil.copy(rich, kb)
    run = Run(kb)
    run.json("query", "sparql", "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }")
    assert (kb.parent / f"{kb.name}.sparql" / str(_token(kb))).is_dir()
    return run


@pytest.fixture(scope="module")
def quads(rich) -> set:
    store = SQLiteStore.open_read(rich)
    try:
        return dataset.dataset_quads(store)
    finally:
        store.close()


def _token(kb: Path) -> str:
    store = SQLiteStore.open_read(kb)
    try:
        return str(store.generation())
    finally:
        store.close()


def _folder(kb: Path) -> Path:
    return kb.parent / f"{kb.name}.sparql"


def _matched(quads: set, keys) -> set:
    return {q for q in quads if (q[2], None) in keys or (q[2], q[3]) in keys}


def _key_quads(kb: Path, keys) -> set:
    store = SQLiteStore.open_read(kb)
    try:
        return {q for batch in dataset.key_quads(store, keys) for q in batch}
    finally:
        store.close()


# ---- the partial dataset is the dataset's quads that the keys match -----------------------------

KEYS = [
    {(ON, None)},
    {(t.TYPE, None)},  # every stored type and the implied ones
    {(t.TYPE, t.iri(t.IOC + "Wineglass"))},  # implied by ex:Tumbler too
    {(t.TYPE, t.pmk("WSubject")), (ON, None)},
    {(MASS, None)},  # single-valued, asserted over the class's value
    {(MASS, '"0.2"^^<http://www.w3.org/2001/XMLSchema#double>')},
    {(MATERIAL, t.pmk("Metal"))},  # single-valued, one object
    {(t.SUBCLASS, None), (t.TYPE, t.pmk("Episode"))},
    {(t.pmk("episodeSubject"), None), (t.pmk("end"), None)},
    {(SAME, None), (t.LABEL, None)},
    {(t.pmk("hasPlacementRegion"), t.iri(t.IOC + "PR5"))},
    {("<urn:nothing>", None)},
    set(),
]


@pytest.mark.parametrize("keys", KEYS, ids=[str(k) for k in range(len(KEYS))])
def test_the_key_quads_are_the_dataset_quads_the_keys_match(rich, quads, keys):
    got = _key_quads(rich, keys)
    assert got == _matched(quads, keys)
    assert keys == set() or any(k[0] == "<urn:nothing>" for k in keys) or got


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_any_keys_of_the_kb(rich, quads, moved, data):
    kb, everything = data.draw(st.sampled_from([(rich, quads), (moved, None)]))
    if everything is None:  # the KB whose packed part has a delta
        store = SQLiteStore.open_read(kb)
        everything = dataset.dataset_quads(store)
        store.close()
    pairs = sorted({(q[2], q[3]) for q in everything})
    picked = data.draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=4))
    keys = {(p, o if data.draw(st.booleans()) else None) for p, o in picked}
    assert _key_quads(kb, keys) == _matched(everything, keys)


# ---- the same answers, rows in the same order --------------------------------------------------

QUERIES = [
    "SELECT (COUNT(*) AS ?n) WHERE { ?s pmk:on ?o }",
    "SELECT ?a ?b ?c WHERE { ?a pmk:on ?b . ?b pmk:on ?c . ?c a ioc:Table } LIMIT 50",
    "SELECT ?a ?b ?t WHERE { ?a pmk:on ?b . ?b a ?t } LIMIT 40",
    "SELECT ?s ?m ?mat WHERE { ?s a pmk:WSubject OPTIONAL { ?s pmk:mass ?m } OPTIONAL { ?s pmk:hasMaterial ?mat } }",
    "SELECT ?s ?o WHERE { { ?s pmk:on ?o } UNION { ?s pmk:inside ?o } UNION { ?s <https://w3id.org/pmk#above> ?o } }",
    "SELECT ?s ?m WHERE { ?s pmk:mass ?m FILTER(?m > 0.2 && isIRI(?s)) }",
    "SELECT ?s ?o WHERE { ?s pmk:on+ ?o }",
    "SELECT ?s ?c WHERE { ?s a/rdfs:subClassOf* ?c } LIMIT 300",
    "SELECT ?s ?c WHERE { ?s rdf:type/rdfs:subClassOf ?c FILTER(?c = ioc:Wineglass) }",
    "SELECT ?g ?s ?m WHERE { GRAPH ?g { ?s pmk:mass ?m } }",
    "SELECT ?g (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s a ?t } } GROUP BY ?g",
    "SELECT ?g WHERE { GRAPH ?g { } }",
    "ASK { ?x a ioc:Wineglass }",
    "ASK { ?s pmk:inside ioc:smallTable }",
    "SELECT ?x WHERE { ?x a ioc:Wineglass }",
    "SELECT ?x ?y ?l WHERE { ?x owl:sameAs ?y OPTIONAL { ?y rdfs:label ?l } }",
    "SELECT ?r WHERE { ioc:can01 pmk:hasPlacementRegion ?r }",
    "SELECT ?e ?s ?r ?start ?end WHERE { ?e a pmk:Episode ; pmk:episodeSubject ?s ; pmk:episodeRelation ?r ; pmk:start ?start "
    "OPTIONAL { ?e pmk:end ?end } }",
    "PREFIX p: <https://w3id.org/pmk#> SELECT ?s WHERE { ?s p:on ioc:smallTable }",
    "PREFIX pmk: <http://example.org/not-pmk#> SELECT ?s WHERE { ?s pmk:on ?o }",
    "SELECT ?x ?t WHERE { ?x a ?t FILTER(isBlank(?t)) } LIMIT 30",
    "SELECT ?s ?k WHERE { VALUES ?s { ioc:can01 ioc:wineglass01 kb:cup01 } ?s pmk:mass ?m BIND(?m * 2 AS ?k) }",
    "SELECT ?s WHERE { ?s a pmk:WSubject MINUS { ?s pmk:on ioc:smallTable } } ORDER BY DESC(?s)",
    "SELECT ?s ?o WHERE { [] pmk:hasPose ?s . ?s pmk:x ?o ; pmk:y [] } ORDER BY ?o LIMIT 5",
    "SELECT ?x WHERE { BIND(1 AS ?x) }",
    # the whole index: a variable predicate, a path that can be empty, a negated property set
    "SELECT ?p (COUNT(*) AS ?n) WHERE { ?s ?p ?o } GROUP BY ?p ORDER BY ?p",
    "SELECT ?s ?o WHERE { ?s pmk:on ?o ; ?p ioc:smallTable }",
    "SELECT ?s ?o WHERE { ?s pmk:on* ?o }",
    "SELECT ?s ?o WHERE { ?s !pmk:on ?o } LIMIT 20",
    "SELECT ?s WHERE { ?s pmk:on ?o FILTER NOT EXISTS { ?o pmk:on ?z } }",
    # not SPARQL: the same message
    "SELECT ?s WHERE { ?s pmk:on }",
    "SELECT ?s WHERE { ?s nope:on ?o }",
]


@pytest.mark.parametrize("query", QUERIES)
def test_the_partial_index_answers_as_the_whole_one(rich, whole, tmp_path, query):
    kb = tmp_path / "pmk.kb"
    shutil.copy(rich, kb)
    run = Run(kb)
    partial, expected = run("query", "sparql", query, "--json"), whole("query", "sparql", query, "--json")
    assert (partial.exit_code, partial.stdout, partial.stderr) == (expected.exit_code, expected.stdout, expected.stderr)
    table, expected = run("query", "sparql", query), whole("query", "sparql", query)
    assert (table.exit_code, table.stdout) == (expected.exit_code, expected.stdout)
    made = sorted(p.name for p in _folder(kb).iterdir()) if _folder(kb).is_dir() else []
    keys = query_keys.keys(query, {**sparql.ontology_prefixes(SQLiteStore.open_read(kb)), **t.PREFIXES})
    if expected.exit_code == 2:  # refused: no index needed (or made)
        return
    if keys is None:
        assert made == [_token(kb)]
    elif keys:
        assert len(made) == 1 and made[0].startswith(f"{_token(kb)}-"), made


def test_partial_indexes_are_kept_covered_and_swept(rich, tmp_path):
    kb = tmp_path / "pmk.kb"
    shutil.copy(rich, kb)
    run = Run(kb)

    def made() -> list[str]:
        return sorted(p.name for p in _folder(kb).iterdir())
    count = run.json("query", "sparql", QUERIES[0])
    first = made()
    assert len(first) == 1
    assert run.json("query", "sparql", QUERIES[0]) == count and made() == first  # opened again, not made
    run.json("query", "sparql", "SELECT ?s WHERE { ?s pmk:on ioc:smallTable }")  # covered by pmk:on's
    assert made() == first
    run.json("query", "sparql", "SELECT ?x WHERE { ?x a ioc:Wineglass }")
    assert len(made()) == 2
    run.json("query", "sparql", "SELECT ?p WHERE { ?s ?p ?o } LIMIT 1")  # the whole index: the partial ones go
    assert made() == [_token(kb)]
    assert run.json("query", "sparql", QUERIES[0]) == count and made() == [_token(kb)]
    assert run("retract", "can01").exit_code == 0  # followed from the whole index by the delta
    run.json("query", "sparql", QUERIES[0])
    assert made() == [_token(kb)]


def test_too_many_quads_for_a_partial_index_build_the_whole_one(rich, tmp_path, monkeypatch):
    kb = tmp_path / "pmk.kb"
    shutil.copy(rich, kb)
    monkeypatch.setattr(sparql, "PART_MIN", 0)
    store = SQLiteStore.open_read(kb)
    budget = sparql._budget(store)
    store.close()
    everything = len(_key_quads(kb, {(t.TYPE, None)}))
    assert everything > budget  # so rdf:type's quads take the whole index
    Run(kb).json("query", "sparql", "SELECT (COUNT(*) AS ?n) WHERE { ?s a ?t }")
    assert sorted(p.name for p in _folder(kb).iterdir()) == [_token(kb)]


def test_a_server_answers_from_partial_indexes_then_the_whole_one(rich, whole, tmp_path):
    kb = tmp_path / "pmk.kb"
    shutil.copy(rich, kb)
    server = Server(str(kb))
    try:
        for query in (QUERIES[0], QUERIES[14], QUERIES[0], QUERIES[25], QUERIES[14], QUERIES[0]):
            reply = server.handle(json.dumps({"id": 1, "query": "sparql", "args": {"query": query}}))
            assert reply["result"] == whole.json("query", "sparql", query), query
    finally:
        server.close()
    assert sorted(p.name for p in _folder(kb).iterdir()) == [_token(kb)]


# ---- sparql.keys: never a predicate left out ------------------------------------------------------

P = {**t.PREFIXES, "p": "http://example.org/p#"}
NAMES = ["pmk:on", "pmk:mass", "<https://w3id.org/pmk#inside>", "rdfs:subClassOf", "p:x", "p:y.z"]
VARS = ["?a", "?b", "?c", "$d"]
primary = st.sampled_from(NAMES + ["a"])
paths = st.recursive(primary, lambda inner: st.one_of(
    st.builds(lambda x, m: f"{x}{m}", inner, st.sampled_from(["+", "*", "?"])),
    st.builds(lambda x: f"^{x}", inner),
    st.builds(lambda x, y: f"{x}/{y}", inner, inner),
    st.builds(lambda x, y: f"{x}|{y}", inner, inner),
    st.builds(lambda x: f"({x})", inner),
    st.builds(lambda x: f"!{x}", st.sampled_from(NAMES + ["a", "(pmk:on|^p:x)"]))), max_leaves=4)
verbs = st.one_of(paths, st.sampled_from(NAMES + ["a"]), st.sampled_from(VARS))
nodes = st.sampled_from(VARS + NAMES + ["ioc:smallTable", '"lit"', "3", "-1.5", '"x"@en', '"1"^^xsd:integer', "true", "[]",
                        "_:b1", "()", "( 1 ?a )", "<http://example.org/p#q>", '"""a "b" """'])
objects = st.one_of(nodes, st.builds(lambda v, o: f"[ {v} {o} ]", verbs, nodes))
properties = st.lists(st.builds(lambda v, os: f"{v} {' , '.join(os)}", verbs, st.lists(objects, min_size=1, max_size=2)),
                      min_size=1, max_size=3).map(" ; ".join)
triples = st.builds(lambda s, p: f"{s} {p}", st.one_of(nodes, st.just("[ pmk:on ?c ]")), properties)
groups = st.recursive(triples, lambda inner: st.one_of(
    st.builds(lambda x, y: f"{x} . {y}", inner, inner),
    st.builds(lambda x: f"{{ {x} }}", inner),
    st.builds(lambda x, y: f"{x} OPTIONAL {{ {y} }}", inner, inner),
    st.builds(lambda x, y: f"{{ {x} }} UNION {{ {y} }}", inner, inner),
    st.builds(lambda x, y: f"{x} MINUS {{ {y} }}", inner, inner),
    st.builds(lambda g, x: f"GRAPH {g} {{ {x} }}", st.sampled_from(["?g", "graph:asserted", "<https://w3id.org/pmk/graph/union>"]), inner),
    st.builds(lambda x, f: f"{x} FILTER({f})", inner, st.sampled_from(["?a != ?b", "?a<?b&&?b>3", "regex(str(?a), \"{\")", "bound(?c)"])),
    st.builds(lambda x, y: f"{x} FILTER EXISTS {{ {y} }}", inner, inner),
    st.builds(lambda x: f"{x} VALUES ?a {{ pmk:x 1 }}", inner),
    st.builds(lambda x: f"{{ SELECT ?a WHERE {{ {x} }} }}", inner)), max_leaves=4)
queries = st.builds(lambda head, body, tail: f"{head} {{ {body} }}{tail}",
                    st.sampled_from(["SELECT *", "PREFIX q: <http://example.org/q#> SELECT * WHERE", "ASK",
                                     "SELECT (COUNT(*) AS ?n) WHERE", "SELECT DISTINCT ?a"]),
                    groups, st.sampled_from(["", " LIMIT 3", " ORDER BY ?a", " # { ?x ?y ?z }"]))


def _algebra_keys(query: str) -> set | None:
    """(predicate, object or None) of every triple pattern and path step in rdflib's algebra of
    the query; None when one can match any predicate (a variable, a negated property set)."""
    from rdflib import URIRef, Variable
    from rdflib.paths import AlternativePath, InvPath, MulPath, NegatedPath, SequencePath
    from rdflib.plugins.sparql.algebra import translateQuery
    from rdflib.plugins.sparql.parser import parseQuery

    algebra = translateQuery(parseQuery(query), initNs=P).algebra
    out: set = set()

    def steps(path) -> None:
        if isinstance(path, URIRef):
            out.add((path.n3(), None))
        elif isinstance(path, (SequencePath, AlternativePath)):
            for arg in path.args:
                steps(arg)
        elif isinstance(path, (InvPath, MulPath)):
            steps(path.arg if isinstance(path, InvPath) else path.path)
        elif isinstance(path, NegatedPath):
            raise LookupError
        else:
            raise AssertionError(path)

    def walk(node) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if key == "triples":
                    for s, p, o in value:
                        if isinstance(p, Variable):
                            raise LookupError
                        if isinstance(p, URIRef):
                            out.add((p.n3(), o.n3() if isinstance(o, URIRef) else None))
                        else:
                            steps(p)
                else:
                    walk(value)
        elif isinstance(node, (list, tuple)):
            for value in node:
                walk(value)
    try:
        walk(algebra)
    except LookupError:
        return None
    return out


def _valid(query: str) -> bool:
    import pyoxigraph as ox

    try:
        answer = ox.Store().query(query, prefixes=P)
        if isinstance(answer, ox.QuerySolutions):
            list(answer)
    except SyntaxError:
        return False
    try:
        _algebra_keys(query)
    except Exception:  # noqa: BLE001 - rdflib's parser refuses what Oxigraph takes, now and then
        return False
    return True


def _covers(query):
    assume(_valid(query))
    got = query_keys.keys(query, P)
    want = _algebra_keys(query)
    if want is None:  # a pattern that can match any predicate
        assert got is None, query
    elif got is not None:
        missing = {k for k in want if k not in got and (k[0], None) not in got}
        assert not missing, (query, missing)


# 40 generated queries in the quick suite, 250 in the long runs (pytest -m long)
@settings(max_examples=40, deadline=None)
@given(queries)
def test_the_keys_cover_every_pattern_of_rdflibs_algebra(query):
    _covers(query)


@pytest.mark.long
@settings(max_examples=250, deadline=None)
@given(queries)
def test_the_keys_cover_every_pattern_of_rdflibs_algebra_at_length(query):
    _covers(query)


@settings(max_examples=30, deadline=None)
@given(queries, st.data())
def test_a_variable_predicate_anywhere_gives_no_keys(query, data):
    """A verb that is a variable, put into a generated query's first pattern (as its verb, after
    a ';' or inside a blank node's [ ]): the query can match any predicate."""
    _no_keys(query, data)


@pytest.mark.long
@settings(max_examples=200, deadline=None)
@given(queries, st.data())
def test_a_variable_predicate_anywhere_gives_no_keys_at_length(query, data):
    _no_keys(query, data)


def _no_keys(query, data):
    where = data.draw(st.sampled_from(["verb", "after ;", "in []"]))
    var = data.draw(st.sampled_from(["?p", "$p", "?a"]))
    start = query.index("{") + 1
    head, body = query[:start], query[start:]
    pattern = {"verb": f" ?s {var} ?o . ", "after ;": f" ?s pmk:on ?o ; {var} ?o2 . ", "in []": f" ?s pmk:on [ {var} ?o2 ] . "}[where]
    query = head + pattern + body
    assume(_valid(query))
    assert query_keys.keys(query, P) is None, query


@pytest.mark.parametrize("query", [
    "SELECT * { ?s pmk:on* ?o }", "SELECT * { ?s pmk:on? ?o }", "SELECT * { ?s (pmk:on|pmk:mass*) ?o }",
    "SELECT * { ?s pmk:on*/pmk:mass? ?o }", "ASK { ioc:can01 pmk:on* ioc:can01 }", "SELECT * { ?s (pmk:on*)+ ?o }",
])
def test_a_path_that_can_be_empty_gives_no_keys(query):
    """It matches every node of the graph to itself: which nodes there are depends on every quad."""
    assert query_keys.keys(query, P) is None


def test_the_keys_of_some_queries():
    wineglass = t.iri(t.IOC + "Wineglass")
    assert query_keys.keys("SELECT ?x { ?x a ioc:Wineglass ; pmk:on ?y . ?y rdfs:label \"t\" }", P) == {
        (t.TYPE, wineglass), (ON, None), (t.LABEL, None)}
    assert query_keys.keys("SELECT ?x { ?x a/rdfs:subClassOf* ioc:Wineglass }", P) == {(t.TYPE, None), (t.SUBCLASS, None)}
    assert query_keys.keys("PREFIX ioc: <urn:x#> ASK { ?x ^pmk:on ioc:T }", P) == {(ON, None)}
    assert query_keys.keys("SELECT (COUNT(*) AS ?n) { }", P) == set()
    for refused in ("BASE <http://x/> SELECT * { ?s <p> ?o }", "SELECT * FROM <urn:g> { ?s pmk:on ?o }",
                    "SELECT * { SERVICE <http://x/> { ?s pmk:on ?o } }", "SELECT * { ?s pmk:on << ?a pmk:on ?b >> }",
                    "CONSTRUCT { ?s pmk:on ?o } WHERE { ?s pmk:on ?o }", "DESCRIBE ?s WHERE { ?s pmk:on ?o }",
                    "SELECT * { ?s pmk:on ?o } ; SELECT * { ?s ?p ?o }", "SELECT * { ?s <\\u0070> ?o }"):
        assert query_keys.keys(refused, P) is None, refused


def _floor(n: int, k: int = 0) -> dict:
    """Two tables of n objects each (bench/scale.py's warehouse, small), the k-th object moved 2 cm."""
    objs = [{"id": f"t{t}", "class": "Table", "pose": {"position": [2.0 * t, 0.0, 0.375]}, "size": [1.2, 0.8, 0.75]} for t in range(2)]
    for i in range(2 * n):
        t, j = i % 2, i // 2
        x, y = 2.0 * t - 0.45 + (j % 4) * 0.3 + (0.02 if i == k else 0.0), -0.2 + (j // 4 % 2) * 0.4
        objs.append({"id": f"o{i}", "class": ["Can", "Cup", "Box"][i % 3], "pose": {"position": [round(x, 3), y, 0.8]}, "size": [0.08, 0.08, 0.1]})
    return {"pmk": 1, "objects": objs}


@pytest.fixture(scope="module")
def moved(template_kb, tmp_path_factory) -> Path:
    """A KB whose packed situation has a delta: 16 objects asserted, then one of them moved."""
    folder = tmp_path_factory.mktemp("moved")
    kb = folder / "pmk.kb"
    shutil.copy(template_kb, kb)
    for k, doc in enumerate((_floor(8, -1), {"pmk": 1, "objects": [o for o in _floor(8, 3)["objects"] if o["id"] == "o3"]})):
        (folder / f"s{k}.json").write_text(json.dumps(doc))
        assert Run(kb)("assert", str(folder / f"s{k}.json")).exit_code == 0
    return kb


def test_a_packed_part_read_in_numpy_is_its_ids(moved):
    from pmk_cli.storage.protocol import SITUATION_PARTS, G

    store = SQLiteStore.open_read(moved)
    try:
        assert store.situation_delta(G.SITUATION)  # the stamped asserts wrote the part's delta
        for g in SITUATION_PARTS:
            names, flat = store.situation_ids(g)
            every = list(zip(flat[0::3], flat[1::3], flat[2::3]))
            terms, triples = store.situation_where(g, lambda t: t[:, 0] == t[:, 0])
            assert terms == names and [tuple(x) for x in triples.tolist()] == every
            p = names.index(ON) if ON in names else -1
            assert [tuple(x) for x in store.situation_where(g, lambda t: t[:, 1] == p)[1].tolist()] == [x for x in every if x[1] == p]
    finally:
        store.close()


# ---- a partial index followed by a write's delta --------------------------------------------------

def _stored(quads: set) -> set:
    """The quads as an Oxigraph store holds them (it writes a double's "11.0" as "11")."""
    import pyoxigraph as ox

    store = ox.Store()
    store.bulk_extend(ox.parse("".join(f"{s} {p} {o} <{g}> .\n" for g, s, p, o in quads).encode(), format=ox.RdfFormat.N_QUADS))
    return set(store)


FOLLOWED_QUERIES = [QUERIES[0], "SELECT ?x ?m WHERE { ?x a ioc:Cup ; pmk:mass ?m }", "SELECT ?s ?o WHERE { ?s pmk:left ?o }",
                    "SELECT ?e ?s WHERE { ?e a pmk:Episode ; pmk:episodeSubject ?s ; pmk:end ?t }"]


@settings(max_examples=2, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.data())
def test_a_partial_index_after_a_delta_is_the_one_made_from_the_kb(template_kb, monkeypatch, data):
    _followed(template_kb, monkeypatch, data)


@pytest.mark.long
@settings(max_examples=8, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.data())
def test_a_partial_index_after_a_delta_is_the_one_made_from_the_kb_at_length(template_kb, monkeypatch, data):
    _followed(template_kb, monkeypatch, data)


def _followed(template_kb, monkeypatch, data):
    """Random small scenes and writes (tests/test_sparql_delta.py's), a query with keys after
    each: its partial index is followed from the one before by the write's log, and holds
    exactly the dataset's quads the keys match."""
    import tempfile

    import pyoxigraph as ox

    from pmk_cli.storage.delta import index as index_delta

    made: list = []
    follow = index_delta.follow_part

    def spy(store, root, bases):
        made.append(follow(store, root, bases))
        return made[-1]
    monkeypatch.setattr(index_delta, "follow_part", spy)
    query = data.draw(st.sampled_from(FOLLOWED_QUERIES))
    first = data.draw(st.lists(scene_objects, min_size=2, max_size=4, unique_by=lambda o: o["id"]))
    then = data.draw(st.lists(write_steps, min_size=2, max_size=3))
    with tempfile.TemporaryDirectory() as tmp:
        kb = Path(tmp) / "pmk.kb"
        shutil.copy(template_kb, kb)
        run = Run(kb)
        assert run("assert", _scene(Path(tmp), first, None)).exit_code == 0
        run.json("query", "sparql", query)  # the first partial index: made from the KB
        for k, (kind, payload, stamped) in enumerate(then):
            result = run("retract", payload) if kind == "retract" else run("assert", _scene(Path(tmp), payload, 10.0 + k if stamped else None))
            if result.exit_code == 2:
                continue
            made.clear()
            got = run.json("query", "sparql", query)
            folders = [p for p in _folder(kb).iterdir()]
            # followed (or, where the delta cannot say it, made from the KB again)
            assert len(folders) == 1 and made and made[0] in (None, folders[0]), (k, kind, made, folders)
            event("followed" if made[0] else "made again")
            about = json.loads((folders[0] / "keys.json").read_text())
            keys = {(p, o) for p, o in about["keys"]}
            want = _stored(_key_quads(kb, keys))
            assert set(ox.Store.read_only(str(folders[0] / "store"))) == want, (k, kind, made)
            assert about["count"] == len(want)
            monkeypatch.setattr(index_delta, "follow_part", lambda store, root, bases: None)
            shutil.rmtree(_folder(kb))
            assert run.json("query", "sparql", query) == got  # as the partial index made from the KB answers
            shutil.rmtree(_folder(kb))
            run.json("query", "sparql", query)  # (the next write's base, made from the KB)
            monkeypatch.setattr(index_delta, "follow_part", spy)


def test_a_moved_object_is_followed_in_the_partial_index(moved, tmp_path, monkeypatch):
    """16 objects, a partial index of pmk:on's quads, one object moved: the next query's partial
    index is the earlier one and the write's delta (not read from the KB again), and it holds
    what the one read from the KB holds."""
    import pyoxigraph as ox

    from pmk_cli.storage.delta import index as index_delta

    kb = tmp_path / "pmk.kb"
    shutil.copy(moved, kb)
    run = Run(kb)
    before = run.json("query", "sparql", "SELECT ?s ?o WHERE { ?s pmk:on ?o } ORDER BY ?s")
    monkeypatch.setattr(sparql, "_part", lambda store, root, keys: pytest.fail("made from the KB"))
    (tmp_path / "m.json").write_text(json.dumps({"pmk": 1, "objects": [o for o in _floor(8, 5)["objects"] if o["id"] in ("o5", "o6")]}))
    assert run("assert", str(tmp_path / "m.json")).exit_code == 0
    after = run.json("query", "sparql", "SELECT ?s ?o WHERE { ?s pmk:on ?o } ORDER BY ?s")
    assert after == before  # moved 2 cm on their table: still on it
    [folder] = _folder(kb).iterdir()
    assert folder.name.startswith(_token(kb))
    assert set(ox.Store.read_only(str(folder / "store"))) == _stored(_key_quads(kb, {(ON, None)}))
    assert index_delta.follow_part  # (followed: _part was never called)
