"""The persistent SPARQL index beside the knowledge base: the same answers as loading the KB
into memory, rebuilt after every write (never a stale answer), and not needed when the
folder cannot be written."""

import os

from pmk_cli.storage import dataset, sparql

QUERIES = [
    "SELECT ?s ?o WHERE { ?s <https://w3id.org/pmk#on> ?o } ORDER BY ?s ?o",
    "SELECT ?s ?m WHERE { ?s <https://w3id.org/pmk#mass> ?m } ORDER BY ?s ?m",
    "SELECT ?g (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } } GROUP BY ?g ORDER BY ?g",
    "ASK { ?x a <https://w3id.org/pmk/ioc-lab#Wineglass> }",
]


def _answers(run, monkeypatch=None):
    if monkeypatch is not None:  # every quad loaded into memory, as where no index can be written
        monkeypatch.setattr(sparql, "_index", lambda store, keys=None: None)
        monkeypatch.setattr(sparql.query_keys, "keys", lambda query, prefixes: None)
    out = [run.json("query", "sparql", q) for q in QUERIES]
    if monkeypatch is not None:
        monkeypatch.undo()
    return out


def test_the_index_answers_as_the_in_memory_load(run, kb, scene_file, monkeypatch):
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    indexed = _answers(run)
    assert (kb.parent / f"{kb.name}.sparql").is_dir()
    assert indexed == _answers(run, monkeypatch)
    assert any(row["m"] for row in indexed[1])


def test_a_write_makes_a_new_index_and_the_old_one_goes(run, kb, scene_file, tmp_path):
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    before = run.json("query", "sparql", QUERIES[0])
    folder = kb.parent / f"{kb.name}.sparql"
    first = set(os.listdir(folder))
    assert run("retract", "can01").exit_code == 0
    after = run.json("query", "sparql", QUERIES[0])
    assert before != after and not any("can01" in row["s"] for row in after)
    assert set(os.listdir(folder)).isdisjoint(first)


def test_where_no_index_can_be_built_the_answers_are_the_same(run, kb, scene_file, monkeypatch):
    """A file where the index folder would go (as good as a read-only folder, and root-proof)."""
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    expected = _answers(run, monkeypatch)
    (kb.parent / f"{kb.name}.sparql").write_text("not a folder")
    assert _answers(run) == expected
    assert (kb.parent / f"{kb.name}.sparql").read_text() == "not a folder"


def test_the_default_graph_is_the_union_view_once(run, kb, scene_file):
    """Every triple of the union view once: the resolved rows and the packed situation."""
    from pmk_cli.storage import backends

    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    store = backends.open_read(kb)
    expected = len(dataset.union_triples(store))
    store.close()
    got = run.json("query", "sparql", "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }")
    assert int(got[0]["n"]) == expected
