"""pmk's own closure of an ontology (schema rules, owlrl's one-time axioms, the instance rules
over the ontology's individuals) against owlrl's: the same entailed triples and the same
compiled TBox, for the bundled ontology, the IEEE 1872 union and random ontologies."""

import os

import pytest
from hypothesis import HealthCheck, given, settings
from owl_families import ontologies
from test_differential import _triples

from conftest import IEEE
from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.schema import fast_closure

EXAMPLES = int(os.environ.get("PMK_DIFF_EXAMPLES", "60"))


def _same(source):
    reference = onto.materialise({"all": source}, engine="owlrl")
    inferred, tbox, _errors = fast_closure(source)
    assert set(inferred) == set(reference.inferred)
    assert tbox.to_json() == reference.tbox.to_json()


def test_the_bundled_ontology():
    _same([tr for triples in onto.parse_all(onto.bundled_sources()).values() for tr in triples])


@pytest.mark.skipif(not IEEE.is_dir(), reason="needs ../shared/data/ieee1872-owl")
def test_the_ieee_union_with_the_bundled_ontology():
    sources = onto.bundled_sources() + [onto.read_source(str(f)) for f in sorted(IEEE.glob("*.owl"))]
    _same([tr for triples in onto.parse_all(sources).values() for tr in triples])


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontologies(min_size=1, max_size=10))
def test_random_ontologies(ontology):
    _same(_triples(ontology))
