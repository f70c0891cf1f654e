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


# Issue 29: inconsistencies nobody saw. An ontology inconsistent by itself, a KB that a scene
# made inconsistent and a later write forgot, messages that named blank nodes or "e1 and e1".
BAD_ONTOLOGY = PREFIXES + """@prefix ex: <https://example.org/bad#> .
ex:A a owl:Class . ex:B a owl:Class . ex:A owl:disjointWith ex:B .
ex:t1 a ex:A , ex:B .
"""
ONTOLOGY_FINDING = {"rule": "cax-dw", "message": "cax-dw: t1 is a member of the disjoint classes A and B",
                    "nodes": ["t1", "A", "B"], "part": "ontology"}
SCENE_FINDING = {"rule": "cax-dw", "message": "cax-dw: x1 is a member of the disjoint classes Can and Cup",
                 "nodes": ["x1", "Can", "Cup"], "part": "scenes"}
CUP = "pmk: 1\nobjects:\n  - {id: cup9, class: Cup, pose: {position: [0.1, 0.45, 0.1]}}\n"


def _write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_an_inconsistent_ontology_is_told_at_assert_and_in_its_json(kb, tmp_path):
    bad, cup = _write(tmp_path, "bad.ttl", BAD_ONTOLOGY), _write(tmp_path, "cup.yaml", CUP)
    result = Run(kb)("assert", cup, "--ontology", bad, "--json")
    assert result.exit_code == 0, result.output
    assert "warning: the ontology is inconsistent: cax-dw: t1 is a member of the disjoint classes A and B" in result.stderr
    assert json.loads(result.stdout)["inconsistencies"] == [ONTOLOGY_FINDING]


def test_kb_init_tells_an_inconsistent_ontology(tmp_path):
    result = Run(tmp_path / "new.kb")("kb", "init", "--ontology", _write(tmp_path, "bad.ttl", BAD_ONTOLOGY), "--json")
    assert result.exit_code == 0, result.output
    assert "warning: the ontology is inconsistent: cax-dw: t1 is a member of the disjoint classes A and B" in result.stderr
    assert json.loads(result.stdout)["inconsistencies"] == [ONTOLOGY_FINDING]


def test_refuse_inconsistent_refuses_an_inconsistent_ontology(kb, tmp_path):
    bad, cup = _write(tmp_path, "bad.ttl", BAD_ONTOLOGY), _write(tmp_path, "cup.yaml", CUP)
    before = kb.read_bytes()
    result = Run(kb)("assert", cup, "--ontology", bad, "--refuse-inconsistent")
    assert result.exit_code == 2, result.output
    assert ("refused: the knowledge base would be inconsistent (1 rule violation), nothing was changed:\n"
            "  - the ontology: cax-dw: t1 is a member of the disjoint classes A and B") in result.stderr
    assert "Traceback" not in result.output and result.stdout == ""
    assert kb.read_bytes() == before


def test_a_consistent_assert_lists_no_inconsistencies(kb, scene_file):
    assert Run(kb).json("assert", scene_file("serve-wineglass"))["inconsistencies"] == []


def test_kb_check_lists_the_kbs_inconsistencies_after_later_writes(kb, tmp_path):
    """A later write that reasons over other individuals only must not forget x1's finding; a
    retract of x1 ends it."""
    onto, scene = _files(tmp_path)
    run = Run(kb)
    assert run("assert", "--ontology", onto, scene).exit_code == 0
    later = run("assert", _write(tmp_path, "cup.yaml", CUP), "--json")
    assert later.exit_code == 0 and json.loads(later.stdout)["inconsistencies"] == [SCENE_FINDING]
    assert "the knowledge base holds 1 more inconsistency found by earlier writes" in later.stderr
    checked = run("kb", "check", "--json")
    assert checked.exit_code == 1, checked.output
    report = json.loads(checked.stdout)
    assert report["ok"] is False and report["consistent"] is False and report["problems"] == []
    assert report["inconsistencies"] == [SCENE_FINDING]
    table = run("kb", "check")
    assert table.exit_code == 1 and "inconsistent (scenes)  cax-dw: x1 is a member of the disjoint classes Can and Cup" in table.stdout
    assert run("retract", "x1").exit_code == 0
    assert run("kb", "check").exit_code == 0
    assert run.json("kb", "check")["inconsistencies"] == []


def test_kb_check_lists_the_ontologys_own(kb, tmp_path):
    run = Run(kb)
    assert run("assert", _write(tmp_path, "cup.yaml", CUP), "--ontology", _write(tmp_path, "bad.ttl", BAD_ONTOLOGY)).exit_code == 0
    checked = run("kb", "check", "--json")
    assert checked.exit_code == 1 and json.loads(checked.stdout)["inconsistencies"] == [ONTOLOGY_FINDING]


def test_ontology_check_says_which_part_is_inconsistent(kb, tmp_path):
    onto, scene = _files(tmp_path)
    run = Run(kb)
    assert run("assert", "--ontology", onto, scene).exit_code == 0
    table = run("ontology", "check")
    assert table.exit_code == 1
    assert "consistent        no: the asserted scenes (1 rule violation)" in table.stdout
    assert "cax-dw: x1 is a member of the disjoint classes Can and Cup" in table.stdout
    report = json.loads(run("ontology", "check", "--json").stdout)
    assert report["consistent"] is False and report["inconsistent"] == ["scenes"] and report["problems"] == []


def test_a_restriction_is_named_by_its_property_and_class_not_a_blank_node(kb, tmp_path):
    onto = _write(tmp_path, "untagged.ttl", PREFIXES + "ioc:Cup rdfs:subClassOf [ a owl:Restriction ; "
                  "owl:onProperty pmk:tagId ; owl:maxCardinality 0 ] .\n")
    scene = _write(tmp_path, "tagged.yaml", "pmk: 1\nobjects:\n  - {id: c1, class: Cup, tag: 3, pose: {position: [0.1, 0.45, 0.1]}}\n")
    result = Run(kb)("assert", "--ontology", onto, scene, "--json")
    assert result.exit_code == 0, result.output
    message = "cls-maxc1: c1 is a member of the restriction 'at most 0 tagId' of Cup and has the value 3"
    assert f"warning: {message}" in result.stderr and "_:" not in result.stderr
    found = json.loads(result.stdout)["inconsistencies"]  # (the lab's own cup01 has a tag too: the ontology's finding)
    assert [f for f in found if f["part"] == "scenes"] == [{"rule": "cls-maxc1", "message": message,
                                                          "nodes": ["c1", "3", "tagId", "Cup"], "part": "scenes"}]


RULE_CASES = {  # an ontology inconsistent by itself -> the messages of its closure
    "two equal individuals stated different": (
        "ex:owner a owl:ObjectProperty , owl:FunctionalProperty . ex:d ex:owner ex:e1 , ex:e2 . ex:e1 owl:differentFrom ex:e2 .",
        ["eq-diff1: e1 and e2 are stated different and entailed the same"]),
    "one stated different from itself": ("ex:e1 owl:differentFrom ex:e1 .", ["eq-diff1: e1 is stated different from itself"]),
    "AllDisjointClasses": ("[] a owl:AllDisjointClasses ; owl:members ( ex:A ex:B ) . ex:t1 a ex:A , ex:B .",
                           ["cax-adc: t1 is a member of the disjoint classes A and B"]),
    "AllDisjointProperties": ("[] a owl:AllDisjointProperties ; owl:members ( ex:p ex:q ) . ex:a ex:p ex:b ; ex:q ex:b .",
                              ["prp-adp: a is related to b by the disjoint properties p and q"]),
    "propertyDisjointWith": ("ex:p owl:propertyDisjointWith ex:q . ex:a ex:p ex:b ; ex:q ex:b .",
                             ["prp-pdw: a is related to b by the disjoint properties p and q"]),
    "a qualified restriction of a superclass": (
        "ex:Mug rdfs:subClassOf [ owl:onProperty ex:part ; owl:maxQualifiedCardinality 0 ; owl:onClass ex:Handle ] . "
        "ex:BigMug rdfs:subClassOf ex:Mug . ex:m1 a ex:BigMug ; ex:part ex:h1 . ex:h1 a ex:Handle .",
        ["cls-maxqc1: m1 is a member of the restriction 'at most 0 part Handle' of Mug and has the value h1"]),
}


def test_each_rule_is_named_and_its_message_names_what_is_wrong():
    from pmk_cli.reasoning import ontology as onto

    head = PREFIXES + "@prefix ex: <https://example.org/rules#> .\n"
    for name, (axioms, expected) in RULE_CASES.items():
        source = onto.parse_all([onto.Source("rules.ttl", (head + axioms + "\n").encode(), "turtle")])
        closure = onto.materialise(source)
        assert closure.errors == expected, name
        assert [f["message"] for f in closure.findings] == expected, name


def test_a_scene_against_an_all_disjoint_classes_axiom_is_cax_adc(kb, tmp_path):
    """The rule name from the KB's stored ontology, as the scene's reasoning sees it."""
    onto = _write(tmp_path, "listed.ttl", ONTOLOGY.replace("ioc:Can owl:disjointWith ioc:Cup .",
                                                           "[] a owl:AllDisjointClasses ; owl:members ( ioc:Can ioc:Cup ) ."))
    result = Run(kb)("assert", "--ontology", onto, _write(tmp_path, "clash.yaml", SCENE))
    assert result.exit_code == 0, result.output
    assert "warning: cax-adc: x1 is a member of the disjoint classes Can and Cup" in result.stderr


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
