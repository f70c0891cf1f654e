"""Inconsistencies (an OWL 2 RL rule whose conclusion is false) are reported on assert, naming
the rule and the individuals; `--refuse-inconsistent` makes them refuse it, the KB untouched."""

import json

from conftest import PREFIXES, Run
from pmk_cli.storage import backends

ONTOLOGY = PREFIXES + """@prefix ex: <https://example.org/clash#> .
ioc:Can owl:disjointWith ioc:Cup .
ex:CanCup a owl:Class ; rdfs:label "CanCup" ; rdfs:subClassOf ioc:Can , ioc:Cup .
"""
SCENE = "pmk: 1\nobjects:\n  - {id: x1, class: CanCup, pose: {position: [0.4, 0.3, 0.1]}}\n"


def _files(tmp_path):
    onto, scene = tmp_path / "clash.ttl", tmp_path / "clash.yaml"
    onto.write_text(ONTOLOGY)
    scene.write_text(SCENE)
    return str(onto), str(scene)


def test_an_inconsistency_is_a_warning_naming_rule_and_individuals(kb, tmp_path):
    onto, scene = _files(tmp_path)
    result = Run(kb)("assert", "--ontology", onto, scene, "--json")
    assert result.exit_code == 0, result.output
    assert "cax-dw: x1 is a member of the disjoint classes Can and Cup" in result.stderr
    assert json.loads(result.stdout)["asserted"] == ["x1"]
    store = backends.open_read(kb)
    assert store.meta("reasoning")["inconsistencies"] == ["cax-dw: x1 is a member of the disjoint classes Can and Cup"]
    store.close()


def test_refuse_inconsistent_leaves_the_kb_as_it_was(kb, tmp_path):
    onto, scene = _files(tmp_path)
    before = kb.read_bytes()
    result = Run(kb)("assert", "--ontology", onto, scene, "--refuse-inconsistent")
    assert result.exit_code == 2
    assert "refused: the knowledge base would be inconsistent (1 rule violation), nothing was changed" in result.stderr
    assert "cax-dw: x1 is a member of the disjoint classes Can and Cup" in result.stderr
    assert "Traceback" not in result.output
    assert kb.read_bytes() == before


def test_a_consistent_assert_passes_the_refusal(kb, tmp_path, scene_file):
    assert Run(kb)("assert", scene_file("serve-wineglass"), "--refuse-inconsistent").exit_code == 0


def test_a_kb_compiled_by_another_engine_is_closed_again(kb, scene_file):
    """A KB whose TBox an older pmk compiled (no equality tables) is re-closed on the next write."""
    store = backends.open_write(str(kb))
    with store.transaction():
        store.set_meta("engine_version", "1")
        tbox = dict(store.meta("tbox"))
        tbox.pop("functional", None)
        store.set_meta("tbox", tbox)
    store.close()
    assert Run(kb)("assert", scene_file("serve-wineglass")).exit_code == 0
    store = backends.open_read(kb)
    assert store.meta("engine_version") != "1" and "functional" in store.meta("tbox")
    store.close()


DECIMAL = PREFIXES + """@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
pmk:WSubject rdfs:subClassOf [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:allValuesFrom xsd:decimal ] .
"""


def test_a_value_outside_a_datatype_restriction_is_refused(kb, tmp_path):
    """Issue 29, 2: a scene's mass is an xsd:double, which the ontology's restriction to
    xsd:decimal excludes (disjoint value spaces): rule dt-not-type. Without a mass of its own,
    a Cup has its class's, 0.15, an xsd:decimal: consistent."""
    onto, scene = tmp_path / "decimal.ttl", tmp_path / "mass.yaml"
    onto.write_text(DECIMAL)
    scene.write_text("pmk: 1\nobjects:\n  - {id: c1, class: Cup, mass: 0.3, pose: {position: [0.4, 0.3, 0.1]}}\n")
    before = kb.read_bytes()
    result = Run(kb)("assert", "--ontology", str(onto), str(scene), "--refuse-inconsistent")
    assert result.exit_code == 2, result.output
    assert "dt-not-type: c1's mass value 0.3 (double) is not in the value space of decimal (owl:allValuesFrom on mass)" in result.stderr
    assert kb.read_bytes() == before
    # (`--reasoner owlrl` refuses it too, in 20 s: tests/test_differential.py asks owlrl the same)
    scene.write_text(SCENE.replace("CanCup", "Cup"))
    result = Run(kb)("assert", "--ontology", str(onto), str(scene), "--refuse-inconsistent")
    assert result.exit_code == 0 and "dt-not-type" not in result.stderr, result.output
