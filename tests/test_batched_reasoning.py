"""The fast paths of the reasoner give exactly what the slow ones give.

- entail_individuals (one representative per shape of individual, the rest renamed) against
  one joint entail over the whole batch;
- the situation's per-property entailment against owlrl's closure over the same facts.
"""

import json
import random

from owl_reference import differences, kb_view

from conftest import Run, without_provenance
from pmk_cli.assertion import scenes as kbmod
from pmk_cli.perception import scene as scenes
from pmk_cli.reasoning import engine as reasoner
from pmk_cli.reasoning import shapes
from pmk_cli.reasoning.individuals import KBContext
from pmk_cli.reasoning.tbox import load_tbox
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G
from pmk_cli.storage.reader import Reader

# A user ontology whose rules read literal values (hasValue on filled) and chain through
# shared nodes (a transitive part-of): the renaming must not be fooled by either.
RULES = """@prefix pmk: <https://w3id.org/pmk#> . @prefix ioc: <https://w3id.org/pmk/ioc-lab#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix ex: <https://example.org/rules#> .
ex:FullThing owl:equivalentClass [ a owl:Restriction ; owl:onProperty pmk:filled ; owl:hasValue true ] .
ex:Heavy owl:equivalentClass [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 0.5 ] .
"""
CHAIN = """@prefix pmk: <https://w3id.org/pmk#> . @prefix owl: <http://www.w3.org/2002/07/owl#> .
pmk:componentOf a owl:TransitiveProperty .
"""


def _scene(n: int, seed: int) -> str:
    rng = random.Random(seed)
    objects = []
    for i in range(n):
        obj = {"id": f"o{i}", "class": rng.choice(["Wineglass", "Can", "Cup", "Box"]),
               "pose": {"position": [rng.uniform(0.2, 0.7), rng.uniform(-0.7, 0.7), rng.uniform(0.0, 0.3)]}}
        if rng.random() < 0.3:
            obj["filled"] = rng.random() < 0.5
        if rng.random() < 0.3:
            obj["mass"] = rng.choice([0.5, 0.25])
        if rng.random() < 0.3:
            obj["tag"] = rng.randrange(100)
        objects.append(obj)
    return json.dumps({"pmk": 1, "objects": objects})


def _batch(kb, tmp_path, n=60):
    path = tmp_path / "gen.json"
    path.write_text(_scene(n, seed=3))
    store = backends.open_read(kb)
    tb = load_tbox(store)
    plan = kbmod._plan_scene(Reader(store), tb, scenes.parse_scene(str(path), path.read_bytes()), [])
    individuals = {t.local_name(x): triples for x, triples in plan.items()}
    return store, tb, individuals


def _compare(store, tb, individuals, monkeypatch):
    """How many individuals each entail call of the fast path reasoned over, and whether it
    gave an answer (None: the individuals interact, the caller closes them together)."""
    calls = []
    real = reasoner.entail
    monkeypatch.setattr(shapes, "entail", lambda tb, delta, ctx=None: calls.append(len({d[3] for d in delta})) or real(tb, delta, ctx))
    fast = shapes.entail_individuals(tb, individuals, KBContext(store, tb))
    joint = real(tb, [(s, p, o, src) for src, triples in individuals.items() for s, p, o in triples], KBContext(store, tb))
    if fast is not None:
        assert set(fast.triples) == set(joint.triples)
        assert set(fast.errors) == set(joint.errors)
    return calls, fast


def _init(tmp_path, text):
    onto = tmp_path / "user.ttl"
    onto.write_text(text)
    kb = tmp_path / "user.kb"
    assert Run(kb)("kb", "init", "--ontology", str(onto)).exit_code == 0
    return kb


def test_renamed_entailments_equal_the_joint_closure(tmp_path, monkeypatch):
    kb = _init(tmp_path, RULES)
    store, tb, individuals = _batch(kb, tmp_path)
    calls, fast = _compare(store, tb, individuals, monkeypatch)
    assert fast is not None
    # the fast path was taken: one individual per call, one call per shape, fewer than 60
    assert set(calls) == {1} and 4 <= len(calls) < 60
    full = [x for x, triples in individuals.items() if (f"<{t.KB}{x}>", t.pmk("filled"), t.boolean(True)) in triples]
    assert full, "the generated scene has filled objects"


def test_a_transitive_property_through_shared_nodes_takes_the_joint_path(tmp_path, monkeypatch):
    kb = _init(tmp_path, CHAIN)
    store, tb, individuals = _batch(kb, tmp_path, n=20)
    _calls, fast = _compare(store, tb, individuals, monkeypatch)
    assert fast is None  # they interact: the caller closes them together


NEAR = """@prefix pmk: <https://w3id.org/pmk#> . @prefix ioc: <https://w3id.org/pmk/ioc-lab#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix ex: <https://example.org/near#> .
pmk:left rdfs:subPropertyOf ex:beside . pmk:right rdfs:subPropertyOf ex:beside .
pmk:on rdfs:subPropertyOf ex:touches . ex:touches a owl:SymmetricProperty .
"""
STACKED = NEAR + """ex:OnSomething owl:equivalentClass [ a owl:Restriction ; owl:onProperty pmk:on ; owl:someValuesFrom ioc:Table ] .
"""


def _situation_vs_owlrl(kb, tmp_path, text, scene_file):
    """The KB after asserting the case-study scene under ``text``, against owlrl's closure of
    the same input (ontology, asserted triples, computed spatial facts); pmk's union view."""
    onto = tmp_path / "near.ttl"
    onto.write_text(text)
    assert Run(kb)("assert", "--ontology", str(onto), scene_file("serve-wineglass")).exit_code == 0
    assert differences(kb) == {}
    return kb_view(kb)[0]


def test_situation_entailments_per_property_equal_owlrl(kb, tmp_path, scene_file):
    ours = _situation_vs_owlrl(kb, tmp_path, NEAR, scene_file)
    beside = t.iri("https://example.org/near#beside")
    touches = t.iri("https://example.org/near#touches")
    assert any(p == beside for _s, p, _o in ours) and any(p == touches for _s, p, _o in ours)
    store = backends.open_read(kb)
    assert not any(src == "#abox" for _g, _s, _p, _o, src in store.quads((G.INFERRED,)))  # the fast path: no rule reads them
    store.close()


def test_situation_entailments_through_a_restriction_equal_owlrl(kb, tmp_path, scene_file):
    ours = _situation_vs_owlrl(kb, tmp_path, STACKED, scene_file)
    assert ("<https://w3id.org/pmk/ioc-lab#can01>", t.TYPE, t.iri("https://example.org/near#OnSomething")) in ours


def test_a_reassert_under_rules_on_the_spatial_properties_is_written_whole(tmp_path, template_kb, scene_file, monkeypatch):
    """A restriction on pmk:on reads the situation: cup9 stands on can01, a movable object, so
    it is OnSomething;
    moving the can from under it must take that away, though cup9 itself did not move (a
    delta of the moved boxes' facts would keep it). The whole write does."""
    import shutil
    from pathlib import Path

    from pmk_cli.situation import stored as situation

    monkeypatch.setattr(situation, "INCREMENTAL_SHARE", 1.0)
    monkeypatch.setattr(situation, "DELTA_SHARE", 10.0)
    onto = tmp_path / "stacked.ttl"
    onto.write_text(NEAR + """ex:OnSomething owl:equivalentClass [ a owl:Restriction ; owl:onProperty pmk:on ;
      owl:someValuesFrom pmk:MovableObject ] .
""")
    stack = tmp_path / "stack.yaml"
    stack.write_text("pmk: 1\nobjects:\n  - {id: cup9, class: Cup, pose: {position: [0.40, -0.06, 0.30]}}\n")
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - {id: can01, class: Can, pose: {position: [0.40, 0.06, 0.175]}}\n")
    final = tmp_path / "final.yaml"  # the same end state in one first assert: computed whole
    final.write_text(Path(scene_file("serve-wineglass")).read_text().replace("[0.40, -0.06, 0.175]", "[0.40, 0.06, 0.175]"))
    kbs = {"moved": tmp_path / "moved.kb", "fresh": tmp_path / "fresh.kb"}
    for kb in kbs.values():
        shutil.copy(template_kb, kb)
    on_something = ("<https://w3id.org/pmk/kb#cup9>", t.TYPE, t.iri("https://example.org/near#OnSomething"))
    assert Run(kbs["moved"])("assert", "--ontology", str(onto), scene_file("serve-wineglass"), str(stack)).exit_code == 0
    assert on_something in kb_view(kbs["moved"])[0]
    assert Run(kbs["moved"])("assert", str(moved)).exit_code == 0
    assert Run(kbs["fresh"])("assert", "--ontology", str(onto), str(final), str(stack)).exit_code == 0
    for g in (G.SITUATION, G.INFERRED):
        assert _part(kbs["moved"], g) == _part(kbs["fresh"], g)
    assert _view(kbs["moved"]) == _view(kbs["fresh"])
    assert on_something not in kb_view(kbs["moved"])[0]


def _view(kb):
    return {tr for tr in without_provenance(kb_view(kb)[0]) if not any(map(t.is_bnode, tr))}


def _part(kb, g):
    """One packed part's triples (blank nodes left out: their labels differ per KB)."""
    store = backends.open_read(kb)
    try:
        return {tr for tr in store.situation_triples(g) if not any(map(t.is_bnode, tr))}
    finally:
        store.close()


TAGGED = """@prefix ioc: <https://w3id.org/pmk/ioc-lab#> . @prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix ex: <https://example.org/tagged#> . @prefix kb: <https://w3id.org/pmk/kb#> .
ex:Tagged a owl:Class . kb:u0 a ex:Tagged .
ex:TaggedCup owl:equivalentClass [ owl:intersectionOf ( ioc:Cup ex:Tagged ) ] .
"""


def test_an_individual_the_kb_knows_is_not_renamed(tmp_path, monkeypatch):
    """u0's stored type (Tagged) and its new class (Cup) make it a TaggedCup; fresh cups of the
    same shape must not be, whichever of them is reasoned over first."""
    kb = _init(tmp_path, TAGGED)
    store = backends.open_read(kb)
    tb = load_tbox(store)
    cup = t.iri("https://w3id.org/pmk/ioc-lab#Cup")
    for order in (["u0", "u1", "u2"], ["u1", "u2", "u0"]):
        individuals = {x: [(t.kb(x), t.TYPE, cup)] for x in order}
        _calls, fast = _compare(store, tb, individuals, monkeypatch)
        tagged = {t.local_name(s) for s, p, o in fast.triples if p == t.TYPE and o == t.iri("https://example.org/tagged#TaggedCup")}
        assert tagged == {"u0"}
    store.close()
