"""Differential tests: pmk's OWL 2 RL engine against rdflib + owlrl on the same input.

- The engine alone: random small ontologies from every rule family (tests/owl_families.py),
  random ABoxes; pmk's closure (the ontology's owlrl closure as context, the ABox entailed by
  pmk's rules, and the fast path when it answers) equals owlrl's closure of ontology + ABox.
- The knowledge base: random scenes and sequences of assert / move / re-class / retract through
  the real write path, compared after every step (tests/owl_reference.py).

Every disagreement these ever found is pinned below as a named test.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from owl_families import EX, HEAD, aboxes, ontologies
from owl_reference import owlrl_closure, project

from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.engine import MemoryContext, entail
from pmk_cli.reasoning.shapes import entail_individuals
from pmk_cli.reasoning.tbox import INTEGERS, value_in
from pmk_cli.storage import terms as t

EXAMPLES = int(os.environ.get("PMK_DIFF_EXAMPLES", "20"))  # the quick suite's; the long runs 150 (bench/differential.py more)
LONG_EXAMPLES = max(EXAMPLES, 60)  # 150 found the open case pinned below (xfail)
INDIVIDUALS = {f"<{EX}i{k}>" for k in range(3)}


def _triples(turtle: str) -> list[tuple[str, str, str]]:
    import rdflib

    graph = rdflib.Graph()
    graph.parse(data=turtle, format="turtle")
    return [(onto.to_nt(s), onto.to_nt(p), onto.to_nt(o)) for s, p, o in graph]


def _abox_turtle(facts) -> str:
    return HEAD + "\n".join(f"{s} {p} {o} ." for s, p, o in facts) + "\n"


def engine_differences(ontology: str, facts) -> dict[str, object]:
    """What pmk's engine and owlrl disagree on for this ontology and ABox (empty: nothing)."""
    source = _triples(ontology)
    abox = _triples(_abox_turtle(facts)) if facts else []
    closure = onto.materialise({"user": source})
    tb = closure.tbox
    base = set(source) | set(closure.inferred)
    ctx = MemoryContext(base, tb)
    found = entail(tb, [(s, p, o, "x") for s, p, o in abox], ctx)
    ours = base | set(abox) | set(found.triples)
    theirs, their_errors = owlrl_closure(source + abox)
    subjects = INDIVIDUALS
    out: dict[str, object] = {}
    mine, reference = project(ours, subjects), project(theirs, subjects)
    if mine != reference:
        out["pmk only"] = sorted(mine - reference)
        out["owlrl only"] = sorted(reference - mine)
    if bool(found.errors or closure.errors) != bool(their_errors):
        out["inconsistent"] = {"pmk": [e.message for e in found.errors] + closure.errors, "owlrl": their_errors}
    by_src: dict[str, list] = {}
    for s, p, o in abox:
        by_src.setdefault(t.local_name(s), []).append((s, p, o))
    fast = entail_individuals(tb, by_src, ctx)
    if fast is not None and project(base | set(abox) | set(fast.triples), subjects) != reference:
        out["fast path"] = sorted(project(base | set(abox) | set(fast.triples), subjects) ^ reference)
    return out


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ontologies(), aboxes())
def test_the_engine_gives_owlrl_closure(ontology, facts):
    assert engine_differences(ontology, facts) == {}


@pytest.mark.long
@settings(max_examples=LONG_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ontologies(), aboxes())
def test_the_engine_gives_owlrl_closure_at_length(ontology, facts):
    assert engine_differences(ontology, facts) == {}


EQUALITY = ("characteristic", "key", "max", "chain", "same-different", "has-value", "inverse", "sub-property",
            "some", "domain-range", "ontology-abox")


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ontologies(EQUALITY, min_size=3, max_size=8), aboxes(min_size=5, max_size=14))
def test_the_engine_gives_owlrl_closure_with_equality(ontology, facts):
    """The equality families need denser ABoxes to fire: two values of one functional
    property, two members of a keyed class with alike values."""
    assert engine_differences(ontology, facts) == {}


@pytest.mark.long
@settings(max_examples=LONG_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ontologies(EQUALITY, min_size=3, max_size=8), aboxes(min_size=5, max_size=14))
def test_the_engine_gives_owlrl_closure_with_equality_at_length(ontology, facts):
    assert engine_differences(ontology, facts) == {}


# ---- pinned: what the differential test found, and issue 14's reproductions ----------------

def _same(ontology: str, facts) -> None:
    assert engine_differences(HEAD + ontology, facts) == {}


def test_functional_property_filled_by_two_class_defaults():
    """Issue 14, 1: two hasValue defaults of a functional property make their values the same."""
    _same("ex:p0 a owl:FunctionalProperty . ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:hasValue ex:i0 ] .\n"
          "ex:C1 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:hasValue ex:i1 ] .\n", [("kb:a0", "a", "ex:C0"), ("kb:a0", "a", "ex:C1")])


def test_a_chain_over_a_defaulted_property_and_an_ontology_fact():
    _same("ex:p2 owl:propertyChainAxiom ( ex:p0 ex:p1 ) . ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:hasValue ex:i0 ] .\n"
          "ex:i0 ex:p1 ex:i1 .\n", [("kb:a0", "a", "ex:C0")])


def test_same_as_stated_in_the_ontology_about_a_scene_individual():
    """Issue 14, 2."""
    _same("kb:a0 owl:sameAs ex:i0 . ex:i0 a ex:C0 . ex:i0 ex:p0 ex:i1 .\n", [("kb:a0", "a", "ex:C1"), ("kb:a1", "ex:p1", "kb:a0")])


def test_keys_merge_two_scene_individuals():
    _same("ex:C0 owl:hasKey ( ex:d0 ex:kd ) . ex:C0 rdfs:subClassOf [ owl:onProperty ex:kd ; owl:hasValue ex:kv ] .\n",
          [("kb:a0", "a", "ex:C0"), ("kb:a1", "a", "ex:C0"), ("kb:a0", "ex:d0", '"1"^^xsd:integer'),
           ("kb:a1", "ex:d0", '"1"^^xsd:integer'), ("kb:a1", "ex:p0", "ex:i0")])


def test_max_qualified_cardinality_one():
    _same('ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger ; owl:onClass ex:C1 ] .\n',
          [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:p0", "kb:a1"), ("kb:a0", "ex:p0", "kb:a2"), ("kb:a1", "a", "ex:C1"),
           ("kb:a2", "a", "ex:C1"), ("kb:a2", "ex:p1", "ex:i0")])


def test_some_values_from_a_datatype():
    """Issue 14, 7: an xsd:int is an xsd:integer and an xsd:decimal; a plain string is none."""
    _same("ex:C0 owl:equivalentClass [ owl:onProperty ex:d0 ; owl:someValuesFrom xsd:integer ] .\n"
          "ex:C1 owl:equivalentClass [ owl:onProperty ex:d0 ; owl:someValuesFrom xsd:decimal ] .\n",
          [("kb:a0", "ex:d0", '"7"^^xsd:int'), ("kb:a1", "ex:d0", '"2.5"^^xsd:double'), ("kb:a2", "ex:d0", '"x"')])


INCONSISTENT = {
    "all-disjoint": ("[] a owl:AllDisjointClasses ; owl:members ( ex:C0 ex:C1 ex:C2 ) .", [("kb:a0", "a", "ex:C0"), ("kb:a0", "a", "ex:C2")]),
    "complement": ("ex:C0 owl:complementOf ex:C1 .", [("kb:a0", "a", "ex:C0"), ("kb:a0", "a", "ex:C1")]),
    "irreflexive": ("ex:p0 a owl:IrreflexiveProperty .", [("kb:a0", "ex:p0", "kb:a0")]),
    "asymmetric": ("ex:p0 a owl:AsymmetricProperty .", [("kb:a0", "ex:p0", "kb:a1"), ("kb:a1", "ex:p0", "kb:a0")]),
    "property-disjoint": ("ex:p0 owl:propertyDisjointWith ex:p1 .", [("kb:a0", "ex:p0", "kb:a1"), ("kb:a0", "ex:p1", "kb:a1")]),
    "negative": ("[] a owl:NegativePropertyAssertion ; owl:sourceIndividual kb:a0 ; owl:assertionProperty ex:p0 ; owl:targetIndividual ex:i0 .",
                 [("kb:a0", "ex:p0", "ex:i0")]),
    "max-zero": ('ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:maxCardinality "0"^^xsd:nonNegativeInteger ] .',
                 [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:p0", "ex:i0")]),
    "same-and-different": ("ex:p0 a owl:FunctionalProperty . kb:a1 owl:differentFrom kb:a2 .",
                           [("kb:a0", "ex:p0", "kb:a1"), ("kb:a0", "ex:p0", "kb:a2")]),
}


def test_all_different_is_checked_for_every_pair():
    """owlrl's eq-diff2 skips the list's last member (so a two-member AllDifferent is never
    checked): pmk checks every pair, as the W3C rule says."""
    source = _triples(HEAD + "ex:p0 a owl:FunctionalProperty . [] a owl:AllDifferent ; owl:members ( kb:a1 kb:a2 ) .\n")
    closure = onto.materialise({"user": source})
    abox = _triples(_abox_turtle([("kb:a0", "ex:p0", "kb:a1"), ("kb:a0", "ex:p0", "kb:a2")]))
    found = entail(closure.tbox, [(s, p, o, "x") for s, p, o in abox], MemoryContext(set(source) | set(closure.inferred), closure.tbox))
    assert [e.rule for e in found.errors] == ["eq-diff2"]
    assert owlrl_closure(source + abox)[1] == []  # owlrl's miss


def test_inconsistencies_are_found_as_owlrl_finds_them():
    """Issue 14, 8: each is reported by pmk's engine, with its rule, and by owlrl."""
    for name, (axioms, facts) in INCONSISTENT.items():
        source = _triples(HEAD + axioms + "\n")
        closure = onto.materialise({"user": source})
        found = entail(closure.tbox, [(s, p, o, "x") for s, p, o in _triples(_abox_turtle(facts))],
                       MemoryContext(set(source) | set(closure.inferred), closure.tbox))
        _theirs, their_errors = owlrl_closure(source + _triples(_abox_turtle(facts)))
        assert found.errors and their_errors, name
        assert all(e.message.split(":")[0] in {"cax-dw", "cax-adc", "cls-com", "prp-irp", "prp-asyp", "prp-pdw", "prp-npa",
                                               "cls-maxc1", "eq-diff1"} for e in found.errors), name


def test_a_literal_takes_part_as_a_node():
    """Found by the random test above (2026-12-18): a data property's range types its literal
    ("1" a C0), whose hasValue and a self-inverse property reach the ontology individual i0;
    owlrl chains through the literal (generalised RDF) and so must pmk, dropping the literal's
    own facts at the end."""
    ontology = (HEAD + "ex:C0 owl:equivalentClass [ owl:onProperty ex:p0 ; owl:someValuesFrom ex:C0 ] .\n"
                "ex:d1 rdfs:range ex:C0 .\nex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:hasValue ex:i0 ] .\n"
                "ex:p0 owl:inverseOf ex:p0 .\n")
    assert engine_differences(ontology, [("kb:a0", "ex:d1", '"1"^^xsd:integer')]) == {}


def test_two_individuals_meeting_at_a_literal_take_the_complete_path():
    """Found with 400 examples (2026-12-18), once literals took part as nodes: a0's two values
    of a functional property are the same literal, so a1's value is a0's other too; the fast
    path must see that the facts met at a literal and leave it to the complete path."""
    ontology = HEAD + "ex:d0 a owl:FunctionalProperty .\n"
    facts = [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:d0", '"1"^^xsd:integer'), ("kb:a0", "ex:d0", '"2.5"^^xsd:double'),
             ("kb:a1", "ex:d0", '"1"^^xsd:integer')]
    assert engine_differences(ontology, facts) == {}


# ---- issue 29: cls-oo, dt-not-type, classes used undeclared -------------------------------

def _pmk(ontology: str, facts) -> tuple[set[tuple[str, str, str]], list[str], onto.Closure]:
    """pmk's closure of an ontology and an ABox, and its inconsistency reports (rule: text)."""
    source = _triples(HEAD + ontology)
    closure = onto.materialise({"user": source})
    base = set(source) | set(closure.inferred)
    abox = _triples(_abox_turtle(facts)) if facts else []
    found = entail(closure.tbox, [(s, p, o, "x") for s, p, o in abox], MemoryContext(base, closure.tbox))
    return base | set(abox) | set(found.triples), [e.message for e in found.errors] + closure.errors, closure


def test_one_of_types_its_members():
    """cls-oo: the listed individuals are members of the class, and of what it implies; a scene
    individual listed, or the same as one listed, too."""
    ontology = "ex:C0 owl:equivalentClass [ owl:oneOf ( ex:i0 kb:a1 ) ] . ex:C0 rdfs:subClassOf ex:C1 .\n"
    facts = [("kb:a0", "owl:sameAs", "ex:i0"), ("kb:a1", "ex:p0", "kb:a2")]
    _same(ontology, facts)
    ours, _errors, _closure = _pmk(ontology, facts)
    C1 = f"<{EX}C1>"
    assert {(f"<{EX}i0>", t.TYPE, C1), (t.kb("a0"), t.TYPE, C1), (t.kb("a1"), t.TYPE, C1)} <= ours


DATATYPE_CLASH = 'ex:C0 rdfs:subClassOf [ owl:onProperty ex:d2 ; owl:allValuesFrom xsd:decimal ] . ex:dt ex:dv "1.0"^^xsd:decimal .\n'


def test_a_value_outside_a_datatype_restriction_is_dt_not_type():
    """Issue 29, 2: a double is no decimal (owlrl: the two datatypes are disjoint), by an
    allValuesFrom restriction or a range; an int is a decimal."""
    for ontology in (DATATYPE_CLASH, 'ex:d2 rdfs:range xsd:decimal . ex:dt ex:dv "1.0"^^xsd:decimal .\n'):
        clash = [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:d2", '"0.3"^^xsd:double')]
        _same(ontology, clash)
        _ours, errors, _closure = _pmk(ontology, clash)
        assert [e.split(":")[0] for e in errors] == ["dt-not-type"], errors
        assert "a0's d2 value 0.3 (double) is not in the value space of decimal" in errors[0]
        fine = [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:d2", '"7"^^xsd:int')]
        _same(ontology, fine)
        assert _pmk(ontology, fine)[1] == []


def test_a_range_types_a_literal_for_some_values_from_even_when_false():
    """Found by the random test (2026-12-18): a range xsd:string types "2.5"^^xsd:decimal a
    string (dt-not-type: false), and owlrl goes on: the subject has someValuesFrom xsd:string.
    So does a range rdfs:Literal, which no literal's own datatype gives."""
    for datatype in ("xsd:string", "rdfs:Literal"):
        _same(f'ex:d2 rdfs:range {datatype} . ex:dt ex:dv "y"^^xsd:string , "0"^^xsd:decimal .\n'
              f"ex:C0 owl:equivalentClass [ owl:onProperty ex:d2 ; owl:someValuesFrom {datatype} ] .\n",
              [("kb:a3", "ex:d2", '"2.5"^^xsd:decimal')])


def test_an_ontology_individual_outside_a_datatype_restriction_makes_the_ontology_inconsistent():
    _ours, errors, closure = _pmk(DATATYPE_CLASH + 'ex:i0 a ex:C0 ; ex:d2 "x"^^xsd:string .\n', [])
    assert [e.split(":")[0] for e in closure.errors] == ["dt-not-type"]
    assert owlrl_closure(_triples(HEAD + DATATYPE_CLASH + 'ex:i0 a ex:C0 ; ex:d2 "x"^^xsd:string .\n'))[1]


# (datatype, value, in its value space): where the W3C datatype map and owlrl part (owlrl knows
# only its top datatypes' disjointness, between datatypes its input's literals use)
DATATYPE_MAP = [
    ("xsd:integer", '"1.5"^^xsd:decimal', False), ("xsd:integer", '"2.0"^^xsd:decimal', True),
    ("xsd:byte", '"300"^^xsd:int', False), ("xsd:byte", '"7"^^xsd:int', True),
    ("xsd:nonNegativeInteger", '"-1"^^xsd:integer', False), ("xsd:positiveInteger", '"1"^^xsd:long', True),
    ("xsd:decimal", '"x"', False), ("xsd:string", '"x"', True), ("xsd:token", '" a"^^xsd:string', False),
    ("xsd:decimal", '"0.3"^^xsd:double', False),  # no decimal literal in the input: owlrl misses it
    ("xsd:float", '"0.3"^^xsd:double', False), ("xsd:dateTimeStamp", '"2026-12-18T12:00:00"^^xsd:dateTime', False),
]


def test_the_datatype_map_sees_what_owlrl_does_not():
    """pmk follows the W3C datatype map where owlrl's checks stop (docs/reasoning.md)."""
    for datatype, value, inside in DATATYPE_MAP:
        ontology = f"ex:C0 rdfs:subClassOf [ owl:onProperty ex:d2 ; owl:allValuesFrom {datatype} ] .\n"
        facts = [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:d2", value)]
        _ours, errors, _closure = _pmk(ontology, facts)
        assert [e.split(":")[0] for e in errors] == ([] if inside else ["dt-not-type"]), (datatype, value, errors)
        if not inside:
            assert owlrl_closure(_triples(HEAD + ontology + _abox_turtle(facts)))[1] == [], (datatype, value)  # owlrl's miss


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=-2**70, max_value=2**70))
def test_the_datatype_map_holds_owlrls_subsumptions_and_disjointness(n):
    """An integer in one of the integer datatypes is in each datatype owlrl says subsumes it,
    and in none owlrl says is disjoint from its top (xsd:decimal)."""
    from owlrl.AxiomaticTriples import OWLRL_Datatypes_Disjointness
    from owlrl.XsdDatatypes import OWL_Datatype_Subsumptions

    decimal = f"<{t.XSD}decimal>"
    disjoint = {f"<{b if str(a) == decimal[1:-1] else a}>" for a, _p, b in OWLRL_Datatypes_Disjointness if decimal[1:-1] in (str(a), str(b))}
    for sub, supers in OWL_Datatype_Subsumptions.items():
        literal = f'"{n}"^^<{sub}>'
        if value_in(f"<{sub}>", literal) is not True or f"<{sub}>" not in INTEGERS:
            continue
        assert all(value_in(f"<{d}>", literal) for d in supers), (n, sub)
        assert not any(value_in(d, literal) for d in disjoint), (n, sub)
    assert value_in(f"<{t.XSD}byte>", f'"{n}"^^<{t.XSD}integer>') == (-128 <= n <= 127)


def test_a_class_used_undeclared_is_a_class_of_the_tbox():
    """Issue 29, 3: rdfs:subClassOf makes its subject and object classes (RDFS: its domain and
    range are rdfs:Class), as do the other class axioms; datatypes and restrictions stay out."""
    _ours, _errors, closure = _pmk("ex:C0 rdfs:subClassOf ex:C1 . ex:C2 owl:disjointWith ex:C3 .\n"
                                   "ex:C4 owl:equivalentClass [ owl:onProperty ex:d2 ; owl:someValuesFrom xsd:decimal ] .\n", [])
    assert {f"<{EX}C{k}>" for k in range(5)} == set(closure.tbox.used_classes)


@pytest.mark.xfail(reason="open: two literal values of a functional property in the ontology; the 150-example run found it")
def test_two_literal_values_of_a_functional_property_in_the_ontology():
    assert engine_differences(
        '@prefix ex: <https://example.org/d#> . @prefix kb: <https://w3id.org/pmk/kb#> . @prefix owl: <http://www.w3.org/2002/07/owl#> .\n'
        '@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> . @prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n'
        'ex:i0 ex:d0 "1"^^xsd:integer .\nex:p0 a owl:SymmetricProperty .\nex:i0 ex:d0 "2.5"^^xsd:double .\nex:d0 a owl:FunctionalProperty .\n',
        [("kb:a0", "a", "ex:C0"), ("kb:a0", "ex:d2", '"1"^^xsd:integer')]) == {}

