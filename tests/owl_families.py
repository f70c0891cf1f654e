"""Random small ontologies and ABoxes drawn from every OWL 2 RL rule family pmk implements,
for the differential tests (tests/test_differential.py) and the longer run in
bench/differential.py. Each ontology is Turtle text over a small vocabulary, so that the rules
fire often: five classes, four object properties, two data properties, three ontology
individuals; the ABox is four scene individuals (kb:a0..a3).

ex:d2 is the datatype families' property: its values are typed literals and its restrictions'
datatypes are the tops of the families of disjoint value spaces (xsd:decimal, xsd:double,
xsd:string, xsd:boolean), where owlrl's disjointness table and the W3C datatype map agree. Each
such axiom states a value of every one of those datatypes (of ex:dt, which nothing else reads):
owlrl adds a datatype disjointness only between datatypes its input's literals use."""

from __future__ import annotations

from hypothesis import strategies as st

EX = "https://example.org/d#"
KB = "https://w3id.org/pmk/kb#"
HEAD = f"""@prefix ex: <{EX}> . @prefix kb: <{KB}> . @prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> . @prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
"""
C = [f"ex:C{i}" for i in range(5)]
P = [f"ex:p{i}" for i in range(4)]
D = ["ex:d0", "ex:d1"]
I = ["ex:i0", "ex:i1", "ex:i2"]  # noqa: E741
A = ["kb:a0", "kb:a1", "kb:a2", "kb:a3"]
LITERALS = ['"1"^^xsd:integer', '"2.5"^^xsd:double', '"7"^^xsd:int', '"x"', '"2.5"^^xsd:decimal']
DATATYPES = ["xsd:integer", "xsd:double", "xsd:decimal", "xsd:int"]
TYPED = ['"1"^^xsd:integer', '"2.5"^^xsd:double', '"7"^^xsd:int', '"2.5"^^xsd:decimal', '"x"^^xsd:string', '"true"^^xsd:boolean']
TOPS = ["xsd:decimal", "xsd:double", "xsd:string", "xsd:boolean", "rdfs:Literal"]
USED = 'ex:dt ex:dv "0"^^xsd:decimal , "1.5"^^xsd:double , "y"^^xsd:string , "false"^^xsd:boolean .'

CHARACTERISTICS = ["Symmetric", "Transitive", "Functional", "InverseFunctional", "Irreflexive", "Asymmetric"]
FAMILIES = ("subclass", "declared", "equivalent", "has-value", "some", "some-data", "all", "intersection", "union",
            "domain-range", "sub-property", "inverse", "characteristic", "key", "max", "chain",
            "disjoint", "complement", "property-disjoint", "negative", "same-different", "ontology-abox",
            "one-of", "datatype")

c, p, d, i, a = (st.sampled_from(x) for x in (C, P, D, I, A))
node = st.sampled_from(A + I)
lit = st.sampled_from(LITERALS)
typed = st.sampled_from(TYPED)


def _axiom(family: str):  # noqa: C901 - one branch per family, read as a table
    if family == "subclass":
        return st.builds(lambda x, y: f"{x} rdfs:subClassOf {y} .", c, c)
    if family == "declared":  # most classes are used undeclared, as Turtle users write them
        return st.builds(lambda x: f"{x} a owl:Class .", c)
    if family == "one-of":  # cls-oo
        return st.builds(lambda x, xs, eq: f"{x} {'owl:equivalentClass' if eq else 'rdfs:subClassOf'} [ owl:oneOf ( {' '.join(xs)} ) ] .",
                         c, st.lists(node, min_size=1, max_size=3, unique=True), st.booleans())
    if family == "datatype":  # cls-avf and prp-rng with a datatype: dt-not-type; cls-svf1 on what they type
        return st.one_of(
            st.builds(lambda x, y: f"{x} rdfs:subClassOf [ owl:onProperty ex:d2 ; owl:allValuesFrom {y} ] . {USED}", c, st.sampled_from(TOPS)),
            st.builds(lambda y: f"ex:d2 rdfs:range {y} . {USED}", st.sampled_from(TOPS)),
            st.builds(lambda x, y: f"{x} owl:equivalentClass [ owl:onProperty ex:d2 ; owl:someValuesFrom {y} ] .", c, st.sampled_from(TOPS)))
    if family == "equivalent":
        return st.builds(lambda x, y: f"{x} owl:equivalentClass {y} .", c, c)
    if family == "has-value":
        return st.one_of(
            st.builds(lambda x, q, v, eq: f"{x} {'owl:equivalentClass' if eq else 'rdfs:subClassOf'} [ owl:onProperty {q} ; owl:hasValue {v} ] .",
                      c, p, i, st.booleans()),
            st.builds(lambda x, q, v, eq: f"{x} {'owl:equivalentClass' if eq else 'rdfs:subClassOf'} [ owl:onProperty {q} ; owl:hasValue {v} ] .",
                      c, d, lit, st.booleans()))
    if family == "some":
        return st.builds(lambda x, q, y: f"{x} owl:equivalentClass [ owl:onProperty {q} ; owl:someValuesFrom {y} ] .",
                         c, p, st.sampled_from(C + ["owl:Thing"]))
    if family == "some-data":
        return st.builds(lambda x, q, y: f"{x} owl:equivalentClass [ owl:onProperty {q} ; owl:someValuesFrom {y} ] .",
                         c, d, st.sampled_from(DATATYPES))
    if family == "all":
        return st.builds(lambda x, q, y: f"{x} rdfs:subClassOf [ owl:onProperty {q} ; owl:allValuesFrom {y} ] .", c, p, c)
    if family == "intersection":
        return st.builds(lambda x, y, z: f"{x} owl:equivalentClass [ owl:intersectionOf ( {y} {z} ) ] .", c, c, c)
    if family == "union":
        return st.builds(lambda x, y, z: f"{x} owl:equivalentClass [ owl:unionOf ( {y} {z} ) ] .", c, c, c)
    if family == "domain-range":
        return st.builds(lambda q, which, x: f"{q} rdfs:{which} {x} .", st.sampled_from(P + D), st.sampled_from(["domain", "range"]), c)
    if family == "sub-property":
        return st.builds(lambda q, r, eq: f"{q} {'owl:equivalentProperty' if eq else 'rdfs:subPropertyOf'} {r} .", p, p, st.booleans())
    if family == "inverse":
        return st.builds(lambda q, r: f"{q} owl:inverseOf {r} .", p, p)
    if family == "characteristic":
        return st.one_of(st.builds(lambda q, k: f"{q} a owl:{k}Property .", p, st.sampled_from(CHARACTERISTICS)),
                         st.builds(lambda q: f"{q} a owl:FunctionalProperty .", d))
    if family == "key":
        # owlrl's prp-key ignores the last key property: a last one every member has alike
        # (ex:kd ex:kv, by a class default) makes owlrl's answer the right one for the others
        return st.builds(lambda x, keys: f"{x} owl:hasKey ( {' '.join(keys)} ex:kd ) . "
                         f"{x} rdfs:subClassOf [ owl:onProperty ex:kd ; owl:hasValue ex:kv ] .",
                         c, st.lists(st.sampled_from(P + D), min_size=1, max_size=2, unique=True))
    if family == "max":
        return st.one_of(
            st.builds(lambda x, q, n: f'{x} rdfs:subClassOf [ owl:onProperty {q} ; owl:maxCardinality "{n}"^^xsd:nonNegativeInteger ] .',
                      c, p, st.sampled_from([0, 1])),
            st.builds(lambda x, q, n, y: f'{x} rdfs:subClassOf [ owl:onProperty {q} ; owl:maxQualifiedCardinality "{n}"^^xsd:nonNegativeInteger ; owl:onClass {y} ] .',
                      c, p, st.sampled_from([0, 1]), st.sampled_from(C + ["owl:Thing"])))
    if family == "chain":
        return st.builds(lambda q, r, s: f"{q} owl:propertyChainAxiom ( {r} {s} ) .", p, p, p)
    if family == "disjoint":
        return st.one_of(st.builds(lambda x, y: f"{x} owl:disjointWith {y} .", c, c),
                         st.builds(lambda xs: f"[] a owl:AllDisjointClasses ; owl:members ( {' '.join(xs)} ) .",
                                   st.lists(c, min_size=2, max_size=3, unique=True)))
    if family == "complement":
        return st.builds(lambda x, y: f"{x} owl:complementOf {y} .", c, c)
    if family == "property-disjoint":
        # owlrl's prp-adp never compares a list's last member: a last one no fact uses (ex:pd)
        # makes owlrl's answer right
        return st.one_of(st.builds(lambda q, r: f"{q} owl:propertyDisjointWith {r} .", p, p),
                         st.builds(lambda qs: f"[] a owl:AllDisjointProperties ; owl:members ( {' '.join(qs)} ex:pd ) .",
                                   st.lists(p, min_size=2, max_size=3, unique=True)))
    if family == "negative":
        return st.builds(lambda x, q, y: f"[] a owl:NegativePropertyAssertion ; owl:sourceIndividual {x} ; "
                         f"owl:assertionProperty {q} ; owl:targetIndividual {y} .", node, p, node)
    if family == "same-different":
        return st.one_of(st.builds(lambda x, y: f"{x} owl:sameAs {y} .", node, node),
                         st.builds(lambda x, y: f"{x} owl:differentFrom {y} .", node, node),
                         # owlrl's eq-diff2 never compares the list's last member: a last one
                         # that is the same as nothing (ex:dd) makes owlrl's answer right
                         st.builds(lambda xs: f"[] a owl:AllDifferent ; owl:members ( {' '.join(xs)} ex:dd ) .",
                                   st.lists(node, min_size=2, max_size=3, unique=True)))
    if family == "ontology-abox":  # ontology facts about its individuals, and pointing into the scene's
        return st.one_of(st.builds(lambda x, y: f"{x} a {y} .", i, c),
                         st.builds(lambda x, q, y: f"{x} {q} {y} .", i, p, node),
                         st.builds(lambda x, q, v: f"{x} {q} {v} .", i, d, lit),
                         st.builds(lambda x, v: f"{x} ex:d2 {v} .", i, typed))
    raise ValueError(family)


AXIOMS = {f: _axiom(f) for f in FAMILIES}


@st.composite
def ontologies(draw, families=FAMILIES, min_size=2, max_size=8) -> str:
    """Turtle text: a few axioms, drawn from ``families``."""
    chosen = draw(st.lists(st.sampled_from(families), min_size=min_size, max_size=max_size))
    return HEAD + "\n".join(draw(AXIOMS[f]) for f in chosen) + "\n"


abox_fact = st.one_of(
    st.builds(lambda x, y: (x, "a", y), a, c),
    st.builds(lambda x, q, y: (x, q, y), a, p, node),
    st.builds(lambda x, q, v: (x, q, v), a, d, lit),
    st.builds(lambda x, v: (x, "ex:d2", v), a, typed),
)


def aboxes(min_size=1, max_size=8):
    """Scene individuals' facts, as (subject, predicate, object) in the Turtle prefixes above."""
    return st.lists(abox_fact, min_size=min_size, max_size=max_size)
