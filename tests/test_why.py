"""`pmk why` (why.md), checked independently of pmk's reasoner: every derivation's leaves are
given to owlrl, which must entail the fact, and each leaf taken away in turn must lose it
(tests/why_check.py); for random ontologies of every differential family, for random scene
asserts and retracts through the write path, and for the spatial relations against `pmk query
spatial`. Origins must point at lines that hold what they say."""

from __future__ import annotations

import json
import random
import shutil

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from owl_families import aboxes, ontologies
from test_differential_kb import IDS, ONTOLOGIES, SUBJECTS, _do, objects, steps
from why_check import check, fact_of, leaves, nt, plain

from conftest import Run, kbs_with_ontologies
from pmk_cli.explain.answer import answer, open_view
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G

# the families of the differential tests that conclude facts (the inconsistency families only flag)
FAMILIES = ("subclass", "declared", "equivalent", "has-value", "some", "some-data", "all", "intersection", "union",
            "domain-range", "sub-property", "inverse", "characteristic", "key", "max", "chain", "same-different",
            "one-of", "ontology-abox")
ABOX = ("<https://w3id.org/pmk/kb#a", "<https://example.org/d#i")
SETTINGS = dict(deadline=None, database=None, phases=[Phase.explicit, Phase.generate],
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def derived(store, graphs=(G.CLOSURE,), prefixes=ABOX, subjects=()) -> list[tuple[str, str, str]]:
    """The facts a KB holds that nobody asserted, about individuals (not x a owl:Thing, x sameAs x)."""
    rows = {(s, p, o) for _g, s, p, o, _src in store.quads(graphs)}
    given_ = {(s, p, o) for _g, s, p, o, _src in store.quads((G.ONTOLOGY, G.ASSERTED))}
    return sorted(tr for tr in rows - given_ if (tr[0].startswith(prefixes) or tr[0] in subjects) and tr[2] != t.THING
                  and not t.is_bnode(tr[2]) and not (tr[1] == f"<{t.OWL}sameAs>" and tr[0] == tr[2]))


def explain(store, fact) -> dict:
    result = answer(open_view(store), list(fact))
    assert result.answer is True, (fact, result.text)
    return result.data  # type: ignore[return-value]


def _family_examples(text: str, tmp_path_factory, rnd: random.Random, most: int) -> int:
    folder = tmp_path_factory.mktemp("why")
    (folder / "o.ttl").write_text(text)
    kb = folder / "k.kb"
    assert Run(kb)("kb", "init", "--ontology", str(folder / "o.ttl")).exit_code == 0
    store = backends.open_read(kb)
    try:
        facts = derived(store)
        for fact in rnd.sample(facts, min(most, len(facts))):
            doc = explain(store, fact)
            assert fact_of(doc) == tuple(plain(x) for x in fact)
            assert check(doc) == [], (text, fact, json.dumps(doc, indent=1))
        return len(facts)
    finally:
        store.close()


def _random_families(examples: int):
    @settings(max_examples=examples, **SETTINGS)
    @given(ontologies(FAMILIES, min_size=3, max_size=10), aboxes(3, 10), st.randoms(use_true_random=False))
    def run(tmp_path_factory, onto, facts, rnd):
        text = onto + "\n".join(f"{s} {p} {o} ." for s, p, o in facts) + "\n"
        _family_examples(text, tmp_path_factory, rnd, 3)

    return run


def test_each_derivation_is_entailed_by_its_leaves_and_needs_each(tmp_path_factory):
    _random_families(4)(tmp_path_factory)


@pytest.mark.long
def test_each_derivation_at_length(tmp_path_factory):
    _random_families(150)(tmp_path_factory)


# Each family alone, with the facts that make it fire: a chain, a key, a transitive property...
PINNED = {
    "transitive": "ex:p0 a owl:TransitiveProperty . kb:a0 ex:p0 kb:a1 . kb:a1 ex:p0 kb:a2 . kb:a2 ex:p0 kb:a3 .",
    "symmetric": "ex:p0 a owl:SymmetricProperty . kb:a0 ex:p0 kb:a1 .",
    "chain": "ex:p2 owl:propertyChainAxiom ( ex:p0 ex:p1 ) . kb:a0 ex:p0 kb:a1 . kb:a1 ex:p1 kb:a2 .",
    "key": "ex:C0 owl:hasKey ( ex:p0 ) . kb:a0 a ex:C0 ; ex:p0 ex:i0 . kb:a1 a ex:C0 ; ex:p0 ex:i0 .",
    "functional": "ex:p0 a owl:FunctionalProperty . kb:a0 ex:p0 kb:a1 , kb:a2 . kb:a1 a ex:C0 .",
    "inverse-functional": "ex:p0 a owl:InverseFunctionalProperty . kb:a0 ex:p0 ex:i0 . kb:a1 ex:p0 ex:i0 . kb:a0 a ex:C1 .",
    "max-cardinality": 'ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:maxCardinality "1"^^xsd:nonNegativeInteger ] . '
                       "kb:a0 a ex:C0 ; ex:p0 kb:a1 , kb:a2 .",
    "qualified": 'ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger ; '
                 "owl:onClass ex:C1 ] . kb:a0 a ex:C0 ; ex:p0 kb:a1 , kb:a2 . kb:a1 a ex:C1 . kb:a2 a ex:C1 .",
    "has-value": "ex:Fragile owl:equivalentClass [ owl:onProperty ex:p0 ; owl:hasValue ex:i0 ] . ex:C0 rdfs:subClassOf ex:C1 . "
                 "ex:C1 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:hasValue ex:i0 ] . kb:a0 a ex:C0 .",
    "some": "ex:C2 owl:equivalentClass [ owl:onProperty ex:p0 ; owl:someValuesFrom ex:C1 ] . kb:a0 ex:p0 kb:a1 . kb:a1 a ex:C1 .",
    "some-subsumption": "ex:C2 owl:equivalentClass [ owl:onProperty ex:p0 ; owl:someValuesFrom ex:C1 ] . "
                        "ex:C3 owl:equivalentClass [ owl:onProperty ex:p0 ; owl:someValuesFrom ex:C0 ] . ex:C1 rdfs:subClassOf ex:C0 . kb:a0 a ex:C2 .",
    "all": "ex:C0 rdfs:subClassOf [ owl:onProperty ex:p0 ; owl:allValuesFrom ex:C1 ] . kb:a0 a ex:C0 ; ex:p0 kb:a1 .",
    "intersection": "ex:C2 owl:equivalentClass [ owl:intersectionOf ( ex:C0 ex:C1 ) ] . kb:a0 a ex:C0 , ex:C1 . kb:a1 a ex:C2 .",
    "union": "ex:C2 owl:equivalentClass [ owl:unionOf ( ex:C0 ex:C1 ) ] . kb:a0 a ex:C1 .",
    "domain-range": "ex:p0 rdfs:domain ex:C0 ; rdfs:range ex:C1 . ex:C0 rdfs:subClassOf ex:C3 . kb:a0 ex:p0 kb:a1 .",
    "sub-property": "ex:p0 rdfs:subPropertyOf ex:p1 . ex:p1 rdfs:subPropertyOf ex:p2 . ex:p3 owl:equivalentProperty ex:p2 . kb:a0 ex:p0 kb:a1 .",
    "inverse": "ex:p0 owl:inverseOf ex:p1 . kb:a0 ex:p0 kb:a1 . kb:a2 ex:p1 kb:a3 .",
    "same-as": "kb:a0 owl:sameAs kb:a1 . kb:a1 owl:sameAs ex:i0 . ex:i0 a ex:C0 ; ex:p0 kb:a2 . kb:a0 ex:d0 \"1\"^^xsd:integer .",
    "one-of": "ex:C0 owl:equivalentClass [ owl:oneOf ( kb:a0 kb:a1 ) ] . ex:C0 rdfs:subClassOf ex:C1 .",
    "equivalent": "ex:C0 owl:equivalentClass ex:C1 . ex:C1 owl:equivalentClass ex:C2 . kb:a0 a ex:C0 . kb:a1 a ex:C2 .",
}


QUICK = {"transitive", "chain", "key", "has-value"}  # the rest: pytest -m long


@pytest.mark.parametrize("family", [f if f in QUICK else pytest.param(f, marks=pytest.mark.long) for f in sorted(PINNED)])
def test_each_family_alone(family, tmp_path_factory):
    from owl_families import HEAD

    assert _family_examples(HEAD + PINNED[family] + "\n", tmp_path_factory, random.Random(0), 50) > 0


# ---- scenes through the write path: asserts, moves, re-classes, retracts --------------------------

@pytest.fixture(scope="module")
def ontology_kbs(tmp_path_factory):
    return kbs_with_ontologies(tmp_path_factory, ONTOLOGIES)


@pytest.mark.parametrize("name, examples", [pytest.param(name, 12, marks=pytest.mark.long, id=f"{name}-long") for name in sorted(ONTOLOGIES)]
                         + [pytest.param("equality", 1, id="equality-quick")])
def test_scene_derivations_after_asserts_and_retracts(name, examples, ontology_kbs, tmp_path_factory):
    @settings(max_examples=examples, **SETTINGS)
    @given(st.lists(objects, min_size=2, max_size=4, unique_by=lambda o: o["id"]), st.lists(steps, min_size=1, max_size=3),
           st.randoms(use_true_random=False))
    def run(first, then, rnd):
        tmp_path = tmp_path_factory.mktemp("seq")
        kb = tmp_path / "pmk.kb"
        shutil.copy(ontology_kbs[name], kb)
        for k, step in enumerate([("assert", first), *then]):
            _do(kb, tmp_path, step, k, mugs=name == "equality")
        store = backends.open_read(kb)
        try:
            asserted = {(s, p, o) for _g, s, p, o, _src in store.quads((G.ASSERTED, G.ONTOLOGY))}
            here = {s for _g, s, _p, _o, _src in store.quads((G.ASSERTED,))}
            gone = {t.kb(i) for i in IDS} - here
            told = {tuple(plain(x) for x in tr) for _g, *tr, _src in store.quads((G.ONTOLOGY,))}
            facts = derived(store, (G.INFERRED,), ("<https://w3id.org/pmk/kb#u",), SUBJECTS)
            for fact in rnd.sample(facts, min(3, len(facts))):
                doc = explain(store, fact)
                for leaf in leaves(doc):
                    assert fact_of(leaf) in {tuple(plain(x) for x in tr) for tr in asserted}, (fact, leaf)  # a retracted premise never appears
                    # no leaf of a scene names a retracted individual (the ontology may: the
                    # pointing one's shelf1 holds u2, whether or not a scene asserts u2)
                    assert fact_of(leaf) in told or not {nt(x) for x in leaf["fact"]} & gone, (fact, leaf)
                assert check(doc) == [], (name, first, then, fact, json.dumps(doc, indent=1))
        finally:
            store.close()

    run()
