"""Reasoning: the incremental engine against owlrl, user ontologies, the IEEE 1872 alignment."""

import json
import random

import pytest

from conftest import IEEE, Run
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G

MUG = """@prefix pmk: <https://w3id.org/pmk#> . @prefix ioc: <https://w3id.org/pmk/ioc-lab#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix ex: <https://example.org/kitchen#> .
ex:Mug a owl:Class ; rdfs:subClassOf ioc:Cup ,
  [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 0.35 ] ,
  [ a owl:Restriction ; owl:onProperty pmk:hasMaterial ; owl:hasValue pmk:Plastic ] .
ex:Teapot a owl:Class ; rdfs:subClassOf pmk:MovableObject ,
  [ a owl:Restriction ; owl:onProperty pmk:hasSize ; owl:hasValue ex:TeapotSize ] ,
  [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 0.9 ] .
ex:TeapotSize a pmk:Size ; pmk:dx 0.2 ; pmk:dy 0.15 ; pmk:dz 0.2 .
"""


def test_a_class_in_a_user_ontology_changes_the_answers(run, tmp_path):
    onto = tmp_path / "kitchen.ttl"
    onto.write_text(MUG)
    scene = tmp_path / "kitchen.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: mug1, class: Mug, pose: {position: [0.4, 0.45, 0.1]}}\n"
                     "  - {id: pot1, class: Teapot, pose: {position: [0.3, -0.6, 0.1]}}\n")
    assert run("assert", "--ontology", str(onto), str(scene)).exit_code == 0
    mug = run.json("query", "features", "mug1")
    # the subclass's own default wins over Cup's (0.15 kg, ceramic); Cup's size is inherited
    assert (mug["class"], mug["mass"], mug["material"], mug["size"]) == ("Mug", 0.35, "plastic", [0.08, 0.08, 0.1])
    assert {"Mug", "Cup", "MovableObject", "WSubject"} <= set(mug["classes"])
    pot = run.json("query", "features", "pot1")
    assert (pot["mass"], pot["size"]) == (0.9, [0.2, 0.15, 0.2])
    # the knowledge base remembers the ontology for later commands
    later = tmp_path / "later.yaml"
    later.write_text("pmk: 1\nobjects:\n  - {id: mug2, class: Mug, pose: {position: [0.3, 0.45, 0.1]}, filled: true}\n")
    assert run("assert", str(later)).exit_code == 0
    assert run.json("query", "features", "mug2")["mass"] == pytest.approx(0.45)


def test_a_class_stated_by_its_subclass_axiom_alone_is_a_class(run, tmp_path):
    """Issue 29, 3: ``ex:Tumbler rdfs:subClassOf ioc:Cup .`` without ``a owl:Class``, as Turtle
    users write it, names a class (RDFS: rdfs:subClassOf's domain and range are rdfs:Class)."""
    onto, scene = tmp_path / "tumbler.ttl", tmp_path / "tumbler.yaml"
    onto.write_text(MUG.split("ex:Mug")[0] + "ex:Tumbler rdfs:subClassOf ioc:Cup .\n")
    scene.write_text("pmk: 1\nobjects:\n  - {id: t1, class: Tumbler, pose: {position: [0.4, 0.45, 0.1]}}\n")
    assert run("assert", "--ontology", str(onto), str(scene)).exit_code == 0
    tumbler = run.json("query", "features", "t1")
    assert (tumbler["class"], tumbler["mass"]) == ("Tumbler", 0.15)  # a Cup's default
    assert {"Tumbler", "Cup", "MovableObject"} <= set(tumbler["classes"])


def test_one_of_types_the_listed_ontology_individuals(tmp_path):
    """Issue 29, 1: cls-oo, ``ex:Primary owl:equivalentClass [ owl:oneOf ( ex:red ex:green ) ]``
    makes ex:red a Primary, and a member of its superclasses."""
    onto = tmp_path / "colours.ttl"
    onto.write_text(MUG.split("ex:Mug")[0] + "ex:Primary owl:equivalentClass [ owl:oneOf ( ex:red ex:green ) ] ;"
                    " rdfs:subClassOf ex:Colour .\n")
    run = Run(tmp_path / "colours.kb")
    assert run("kb", "init", "--ontology", str(onto)).exit_code == 0
    ask = "PREFIX ex: <https://example.org/kitchen#> ASK { ex:red a ex:Primary , ex:Colour . ex:green a ex:Colour }"
    assert run("query", "sparql", ask).exit_code == 0


def test_scene_mass_wins_and_filled_adds_content(run, tmp_path):
    scene = tmp_path / "cups.yaml"
    scene.write_text("pmk: 1\nobjects:\n"
                     "  - {id: c1, class: Cup, pose: {position: [0.3, 0.4, 0.1]}}\n"
                     "  - {id: c2, class: Cup, pose: {position: [0.3, 0.5, 0.1]}, filled: true}\n"
                     "  - {id: c3, class: Cup, pose: {position: [0.5, 0.5, 0.1]}, filled: true, mass: 0.7}\n")
    run("assert", str(scene))
    masses = [run.json("query", "features", c)["mass"] for c in ("c1", "c2", "c3")]
    assert masses == [0.15, 0.25, 0.7]


def _scene(n: int, seed: int) -> str:
    rng = random.Random(seed)
    classes = ["Wineglass", "Can", "Cup", "Box"]
    objects = []
    for i in range(n):
        obj = {"id": f"o{i}", "class": rng.choice(classes),
               "pose": {"position": [round(rng.uniform(0.2, 0.7), 3), round(rng.uniform(-0.7, 0.7), 3), round(rng.uniform(0.0, 0.3), 3)]}}
        if obj["class"] == "Cup" and rng.random() < 0.5:
            obj["filled"] = True
        if rng.random() < 0.2:
            obj["mass"] = round(rng.uniform(0.1, 1.0), 3)
        objects.append(obj)
    return json.dumps({"pmk": 1, "objects": objects})


def _individual_knowledge(path) -> set[tuple[str, str, str]]:
    store = backends.open_read(path)
    try:
        rows = {(s, p, o) for g, s, p, o in store.all_rows()
                if g in (G.ASSERTED, G.INFERRED, G.SITUATION) and not any(t.is_bnode(x) for x in (s, p, o))}
    finally:
        store.close()
    return rows


def test_incremental_reasoning_gives_owlrl_answers(template_kb, tmp_path):
    import shutil

    scene = tmp_path / "gen.json"
    scene.write_text(_scene(40, seed=7))
    answers = {}
    for engine in ("incremental", "owlrl"):
        kb = tmp_path / f"{engine}.kb"
        shutil.copy(template_kb, kb)
        assert Run(kb)("assert", str(scene), "--reasoner", engine).exit_code == 0
        answers[engine] = (_individual_knowledge(kb),
                           [Run(kb).json("query", "features", f"o{i}") for i in range(40)],
                           Run(kb).json("query", "spatial"))
    assert answers["incremental"] == answers["owlrl"]


# An anonymous inverse property, as the IEEE 1872 files write them: rules derive triples whose
# predicate is that blank node, which owlrl drops at the end (generalised RDF).
INVERSE = """@prefix pmk: <https://w3id.org/pmk#> . @prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> . @prefix ex: <https://example.org/inv#> .
ex:Whole owl:equivalentClass [ a owl:Restriction ; owl:onProperty [ owl:inverseOf pmk:componentOf ] ;
  owl:someValuesFrom owl:Thing ] .
"""


def test_blank_node_predicates_are_dropped_as_owlrl_drops_them(tmp_path):
    onto = tmp_path / "inv.ttl"
    onto.write_text(INVERSE)
    scene = tmp_path / "s.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: c1, class: Can, pose: {position: [0.4, 0.3, 0.1]}}\n"
                     "  - {id: u1, class: Cup, pose: {position: [0.4, -0.3, 0.1]}}\n")
    rows = {}
    for engine in ("incremental", "owlrl"):
        kb = tmp_path / f"{engine}.kb"
        assert Run(kb)("assert", "--ontology", str(onto), str(scene), "--reasoner", engine).exit_code == 0
        store = backends.open_read(kb)
        try:
            # blank nodes are labelled per KB: compare the rest, predicates included
            rows[engine] = {(s, p, o) for g, s, p, o in store.all_rows()
                            if g in (G.ASSERTED, G.INFERRED, G.SITUATION) and not t.is_bnode(s) and not t.is_bnode(o)}
        finally:
            store.close()
    assert not [r for r in rows["incremental"] if t.is_bnode(r[1])]
    assert rows["incremental"] == rows["owlrl"]
    # the rule that read the blank-node triples still fired
    assert Run(tmp_path / "incremental.kb").json("query", "features", "u1")["classes"].count("Whole") == 1


@pytest.mark.skipif(not IEEE.is_dir(), reason=f"the IEEE 1872 OWL files are not at {IEEE}")
def test_ieee_union_with_pmk_is_consistent_and_aligned(tmp_path):
    files = sorted(str(p) for p in IEEE.glob("*.owl"))
    kb = tmp_path / "ieee.kb"
    args = ["kb", "init"] + [a for f in files for a in ("--ontology", f)]
    assert Run(kb)(*args).exit_code == 0
    check = Run(kb).json("ontology", "check")
    assert check["consistent"] is True, check["problems"]
    assert all(a["defined"] for a in check["alignment"]), [a for a in check["alignment"] if not a["defined"]]
    run = Run(kb)
    scene = tmp_path / "s.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: wineglass01, class: Wineglass, pose: {position: [0.40, -0.35, 0.11]}}\n")
    assert run("assert", str(scene)).exit_code == 0
    classes = run.json("query", "features", "wineglass01", "--iri")["classes"]
    # the standard's classes, reached through pmk's alignment and the standard's own axioms
    assert "http://purl.org/ieee1872-owl/sumo-cora#Artifact" in classes
    assert "http://purl.org/ieee1872-owl/sumo-cora#CorpuscularObject" in classes
    robots = run.json("query", "sparql", "SELECT ?r WHERE { ?r a <http://purl.org/ieee1872-owl/cora-bare#Robot> }")
    assert robots == [{"r": "https://w3id.org/pmk/ioc-lab#yumi"}]


def test_classes_read_back_equal_an_owlrl_closure_of_the_same_input(template_kb, tmp_path):
    """The KB stores a scene individual's most specific types only; what readers give back
    (its types and their superclasses) must be exactly what owlrl infers, run here directly
    on the ontology and the asserted triples, not through pmk's own --reasoner owlrl."""
    import shutil

    import owlrl
    import rdflib

    from pmk_cli.reasoning import ontology as onto

    scene = tmp_path / "gen.json"
    scene.write_text(_scene(25, seed=4))
    kb = tmp_path / "kb.kb"
    shutil.copy(template_kb, kb)
    assert Run(kb)("assert", str(scene)).exit_code == 0
    store = backends.open_read(kb)
    try:
        rows = [(s, p, o) for g, s, p, o in store.all_rows() if g in (G.ONTOLOGY, G.ASSERTED)]
    finally:
        store.close()
    graph = onto.graph_of(rows)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    for i in range(25):
        x = rdflib.URIRef(f"https://w3id.org/pmk/kb#o{i}")
        theirs = {str(c) for c in graph.objects(x, rdflib.RDF.type) if isinstance(c, rdflib.URIRef)
                  and not str(c).startswith(str(rdflib.OWL))}
        ours = set(Run(kb).json("query", "features", f"o{i}", "--iri")["classes"])
        assert ours == theirs, (i, ours ^ theirs)
    # and through SPARQL, which sees the implied memberships too
    members = Run(kb).json("query", "sparql", "SELECT ?x WHERE { ?x a <https://w3id.org/pmk#WSubject> }")
    assert {f"https://w3id.org/pmk/kb#o{i}" for i in range(25)} <= {m["x"] for m in members}
