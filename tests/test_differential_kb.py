"""Differential test of the knowledge base: random scenes and sequences of assert / move /
re-class / retract through the real write path, the KB compared after every step with owlrl's
closure of the same input (tests/owl_reference.py). Three user ontologies cover issue 14's
reproductions: equality and chains from class defaults, rules on the spatial properties, and
ontology triples pointing into the scene; every sequence that ever failed is pinned below."""

from __future__ import annotations

import json
import os
import shutil

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from owl_reference import differences, kb_view

from conftest import PREFIXES, Run, kbs_with_ontologies
from pmk_cli.storage import terms as t

EXAMPLES = int(os.environ.get("PMK_DIFF_KB_EXAMPLES", "1"))  # bench/differential.py runs more
EX = "https://example.org/kb#"
HEAD = PREFIXES + f"@prefix ex: <{EX}> . @prefix kb: <{t.KB}> . @prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
ONTOLOGIES = {
    # 1: a functional property filled by two class defaults, a chain over a defaulted property
    # and an ontology fact, an inverse-functional tag, a key; 2: sameAs into the scene
    "equality": HEAD + """
ex:Mug a owl:Class ; rdfs:label "Mug" ; rdfs:subClassOf ioc:Cup , [ owl:onProperty ex:madeOf ; owl:hasValue ex:stoneware ] .
ex:madeOf a owl:ObjectProperty , owl:FunctionalProperty .
ioc:Cup rdfs:subClassOf [ owl:onProperty ex:madeOf ; owl:hasValue ex:clay ] .
ex:clay ex:suppliedBy ex:potter .
ex:supplier owl:propertyChainAxiom ( ex:madeOf ex:suppliedBy ) .
pmk:tagId a owl:InverseFunctionalProperty .
ioc:Box owl:hasKey ( pmk:filled ex:kd ) ; rdfs:subClassOf [ owl:onProperty ex:kd ; owl:hasValue ex:kv ] .
kb:u3 owl:sameAs ex:thing3 . ex:thing3 a ex:Remembered . ex:Remembered rdfs:subClassOf pmk:Artifact .
""",
    # 3 and 10: a class defined by pmk:on with a single-valued default, a chain over pmk:on,
    # at most one support, a super-property of pmk:mass
    "spatial": HEAD + """
ex:OnBox owl:equivalentClass [ owl:onProperty pmk:on ; owl:someValuesFrom ioc:Box ] .
ex:CupOnBox owl:equivalentClass [ owl:intersectionOf ( ioc:Cup ex:OnBox ) ] ;
    rdfs:subClassOf [ owl:onProperty pmk:friction ; owl:hasValue 0.9 ] .
ex:onStack owl:propertyChainAxiom ( pmk:on pmk:on ) .
ioc:Wineglass rdfs:subClassOf [ owl:onProperty pmk:on ; owl:maxCardinality "1"^^xsd:nonNegativeInteger ] .
pmk:mass rdfs:subPropertyOf ex:weight .
""",
    # 4-6: an ontology individual pointing at scene individuals, classes derived through it
    "pointing": HEAD + """
ex:shelf1 ex:holds kb:u1 , kb:u2 .
ex:CupHolder owl:equivalentClass [ owl:onProperty ex:holds ; owl:someValuesFrom ioc:Cup ] .
ex:Held owl:equivalentClass [ owl:onProperty [ owl:inverseOf ex:holds ] ; owl:someValuesFrom ex:CupHolder ] .
ex:HeldCup owl:equivalentClass [ owl:intersectionOf ( ioc:Cup ex:Held ) ] .
""",
}
SUBJECTS = {f"<{EX}{n}>" for n in ("stoneware", "clay", "potter", "thing3", "shelf1")}
CLASSES = ["Cup", "Mug", "Can", "Box", "Wineglass"]
SLOTS = [(0.30, -0.40), (0.30, 0.00), (0.55, -0.20), (0.55, 0.20)]
IDS = ["u0", "u1", "u2", "u3"]


@pytest.fixture(scope="module")
def ontology_kbs(tmp_path_factory):
    """One KB per ontology, initialised once (owlrl's closure of the bundled ontology with it)."""
    return kbs_with_ontologies(tmp_path_factory, ONTOLOGIES)


def _object(oid: str, cls: str, slot: int, level: int, tag: int | None = None, filled: bool | None = None) -> dict:
    x, y = SLOTS[slot]
    obj = {"id": oid, "class": cls, "pose": {"position": [x, y, round(0.05 + 0.1 * level, 3)]}, "size": [0.08, 0.08, 0.1]}
    if tag is not None:
        obj["tag"] = tag
    if filled is not None:
        obj["filled"] = filled
    return obj


def _do(kb, tmp_path, step, k: int, mugs: bool = True) -> None:
    kind, payload = step
    if not mugs and kind == "assert":  # ex:Mug is the equality ontology's
        payload = [{**o, "class": "Cup" if o["class"] == "Mug" else o["class"]} for o in payload]
    if kind == "retract":
        result = Run(kb)("retract", payload)
        assert result.exit_code in (0, 2), result.output  # 2: not asserted (already retracted)
        return
    scene = tmp_path / f"step{k}.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": payload}))
    result = Run(kb)("assert", str(scene))
    assert result.exit_code == 0, result.output


objects = st.builds(_object, st.sampled_from(IDS), st.sampled_from(CLASSES), st.integers(0, 3), st.integers(0, 2),
                    st.one_of(st.none(), st.sampled_from([7, 8])), st.one_of(st.none(), st.booleans()))
steps = st.one_of(
    st.tuples(st.just("assert"), st.lists(objects, min_size=1, max_size=4, unique_by=lambda o: o["id"])),
    st.tuples(st.just("retract"), st.sampled_from(IDS)),
)


# every family in the long runs (pytest -m long); the quick suite closes one KB with owlrl below
@pytest.mark.long
@pytest.mark.parametrize("name", sorted(ONTOLOGIES))
def test_every_step_equals_owlrl(name, ontology_kbs, tmp_path_factory):
    @settings(max_examples=EXAMPLES, deadline=None, database=None, phases=[Phase.explicit, Phase.generate],  # no shrinking: minutes
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(st.lists(objects, min_size=2, max_size=4, unique_by=lambda o: o["id"]), st.lists(steps, min_size=1, max_size=2))
    def check(first, then):
        tmp_path = tmp_path_factory.mktemp("seq")
        kb = tmp_path / "pmk.kb"
        shutil.copy(ontology_kbs[name], kb)
        for k, step in enumerate([("assert", first), *then]):
            _do(kb, tmp_path, step, k, mugs=name == "equality")
            assert differences(kb, SUBJECTS) == {}, (name, k, step)
    check()


# ---- pinned: issue 14's reproductions, step by step ------------------------------------------

def _sequence(name, ontology_kbs, tmp_path, sequence) -> object:
    """The steps, then the KB compared with owlrl (each a second: the random test above
    compares after every step)."""
    kb = tmp_path / "pmk.kb"
    shutil.copy(ontology_kbs[name], kb)
    for k, step in enumerate(sequence):
        _do(kb, tmp_path, step, k, mugs=name == "equality")
    assert differences(kb, SUBJECTS) == {}, (name, sequence)
    return kb


def _has(kb, s: str, p: str, o: str) -> bool:
    return (s, p, o) in kb_view(kb)[0]


@pytest.mark.long
def test_two_defaults_of_a_functional_property_and_a_chain(ontology_kbs, tmp_path):
    """Issue 14, 1: a Mug's two materials are the same individual, and the supplier chain
    runs over the defaulted material; retracting the mug takes both away."""
    kb = _sequence("equality", ontology_kbs, tmp_path, [("assert", [_object("u0", "Mug", 0, 0)])])
    same = f"<{t.OWL}sameAs>"
    assert _has(kb, f"<{EX}clay>", same, f"<{EX}stoneware>")
    assert _has(kb, t.kb("u0"), f"<{EX}supplier>", f"<{EX}potter>")
    _sequence_more(kb, tmp_path, [("retract", "u0")])
    assert not _has(kb, f"<{EX}clay>", same, f"<{EX}stoneware>")


def _sequence_more(kb, tmp_path, sequence) -> None:
    for k, step in enumerate(sequence, start=100):
        _do(kb, tmp_path, step, k)
    assert differences(kb, SUBJECTS) == {}, sequence


@pytest.mark.long
def test_same_as_from_the_ontology_and_an_inverse_functional_tag(ontology_kbs, tmp_path):
    """Issue 14, 2: u3 is ex:thing3, so it is Remembered; two objects with one tag are one."""
    kb = _sequence("equality", ontology_kbs, tmp_path, [("assert", [_object("u3", "Can", 1, 0), _object("u1", "Cup", 0, 0, tag=7),
                                                                     _object("u2", "Box", 2, 0, tag=7)])])
    assert _has(kb, t.kb("u3"), t.TYPE, f"<{EX}Remembered>")
    assert _has(kb, t.kb("u1"), f"<{t.OWL}sameAs>", t.kb("u2"))
    _sequence_more(kb, tmp_path, [("assert", [_object("u2", "Box", 2, 0, tag=8)])])
    assert not _has(kb, t.kb("u1"), f"<{t.OWL}sameAs>", t.kb("u2"))


@pytest.mark.long
def test_spatial_facts_take_part_in_chains_classes_and_cardinality(ontology_kbs, tmp_path):
    """Issue 14, 3 and 10: a cup on a box on a box is OnBox, so a CupOnBox, whose friction 0.9
    beats a Cup's 0.5 everywhere it is read; it is onStack the bottom box; retracting the
    middle box takes both away (5)."""
    kb = _sequence("spatial", ontology_kbs, tmp_path, [("assert", [_object("u0", "Box", 0, 0), _object("u1", "Box", 0, 1),
                                                                    _object("u2", "Cup", 0, 2)])])
    assert _has(kb, t.kb("u2"), t.TYPE, f"<{EX}OnBox>")
    assert _has(kb, t.kb("u2"), f"<{EX}onStack>", t.kb("u0"))
    assert [v for s, p, v in kb_view(kb)[0] if s == t.kb("u2") and p == t.pmk("friction")] == ['"0.9"^^<http://www.w3.org/2001/XMLSchema#decimal>']
    run = Run(kb)
    assert run.json("query", "constraints", "u2")["friction"] == 0.9
    assert "CupOnBox" in json.dumps(run.json("query", "features", "u2"))
    weights = sorted(v for s, p, v in kb_view(kb)[0] if s == t.kb("u2") and p == f"<{EX}weight>")
    assert weights == ['"0.15"^^<http://www.w3.org/2001/XMLSchema#decimal>']  # the super-property of mass: one value too
    _sequence_more(kb, tmp_path, [("retract", "u1")])
    assert not _has(kb, t.kb("u2"), t.TYPE, f"<{EX}OnBox>")
    assert not _has(kb, t.kb("u2"), f"<{EX}onStack>", t.kb("u0"))


@pytest.mark.long
def test_an_ontology_individual_pointing_into_the_scene(ontology_kbs, tmp_path):
    """Issue 14, 4-6: shelf1 holds u1 and u2. It is a CupHolder while either is a cup, whatever
    the order of assertion; re-classing u1 as a Can or retracting it keeps what u2 supports."""
    kb = _sequence("pointing", ontology_kbs, tmp_path, [("assert", [_object("u0", "Cup", 0, 0), _object("u1", "Cup", 1, 0)])])
    holder = (f"<{EX}shelf1>", t.TYPE, f"<{EX}CupHolder>")
    assert _has(kb, *holder) and _has(kb, t.kb("u1"), t.TYPE, f"<{EX}HeldCup>")
    assert not _has(kb, t.kb("u0"), t.TYPE, f"<{EX}HeldCup>")  # same shape as u1, not held
    _sequence_more(kb, tmp_path, [("assert", [_object("u2", "Cup", 2, 0)]), ("assert", [_object("u1", "Can", 1, 0)])])
    assert _has(kb, *holder) and not _has(kb, t.kb("u1"), t.TYPE, f"<{EX}HeldCup>")
    _sequence_more(kb, tmp_path, [("retract", "u2")])
    assert not _has(kb, *holder)


def test_the_owlrl_reasoner_closes_the_whole_kb(ontology_kbs, tmp_path):
    """Issue 14, 9: `--reasoner owlrl` is the real full closure (not only the facts touching the
    new individuals): shelf1, an ontology individual, is a CupHolder by it too, and the two
    reasoners' knowledge bases read the same."""
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": [_object("u1", "Cup", 0, 0), _object("u0", "Box", 1, 0)]}))
    views = {}
    for engine in ("incremental", "owlrl"):
        kb = tmp_path / f"{engine}.kb"
        shutil.copy(ontology_kbs["pointing"], kb)
        assert Run(kb)("assert", str(scene), "--reasoner", engine).exit_code == 0
        views[engine] = {tr for tr in kb_view(kb)[0] if not any(map(t.is_bnode, tr))}
    assert (f"<{EX}shelf1>", t.TYPE, f"<{EX}CupHolder>") in views["owlrl"]
    assert views["incremental"] == views["owlrl"]


@pytest.mark.long
def test_a_restored_complete_kb_stays_exact(ontology_kbs, tmp_path):
    """A KB on the complete path, exported and imported, knows it is: a retract afterwards
    still leaves the closure of what remains."""
    kb = _sequence("pointing", ontology_kbs, tmp_path, [("assert", [_object("u1", "Cup", 0, 0), _object("u2", "Cup", 1, 0)])])
    backup, restored = tmp_path / "backup.nq", tmp_path / "restored.kb"
    assert Run(kb)("kb", "export", "--out", str(backup)).exit_code == 0
    assert Run(restored)("kb", "import", str(backup)).exit_code == 0
    _sequence_more(restored, tmp_path, [("retract", "u1"), ("retract", "u2")])
    assert not _has(restored, f"<{EX}shelf1>", t.TYPE, f"<{EX}CupHolder>")
