"""Kept ontology closures: the one shipped for the bundled ontology is what owlrl computes
today, a user ontology's closure is kept for the next knowledge base, and a damaged or
unwritable cache only costs a recomputation."""

import json
import os

from conftest import PREFIXES, Run
from pmk_cli.assertion.ontologies import closure_of, plan_ontology, read_sources
from pmk_cli.reasoning import cache
from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t


def _blank_free(triples):
    return {tr for tr in map(tuple, triples) if not any(map(t.is_bnode, tr))}


def test_the_shipped_closures_are_owlrls_of_the_metaontology_and_the_bundled_labs_today():
    """Fails when ontology/pmk.ttl, a bundled lab or the compiler changed and the closures were
    not regenerated: run `python -m pmk_cli.lab.shipped`."""
    from pmk_cli.lab.shipped import shipped_sets

    sets = shipped_sets()
    assert [[s.name for s in sources] for sources in sets] == [["pmk.ttl"], ["pmk.ttl", "ioc-lab"]]
    for sources in sets:
        key = cache.key_of([s.sha256 for s in sources], onto.ENGINE_VERSION)
        shipped = cache.load(key)
        assert shipped is not None, "ontology/closures/ is stale: run `python -m pmk_cli.lab.shipped`"
        source = {s.name: [tuple(tr) for tr in shipped["source"][s.sha256]] for s in sources}
        fresh = onto.parse_all(sources)
        for s in sources:  # the same triples as a fresh parse (or compile), up to blank-node labels
            assert len(set(source[s.name])) == len(set(fresh[s.name]))
            assert _blank_free(source[s.name]) == _blank_free(fresh[s.name])
        recomputed = onto.materialise(source)  # pmk's engine, over the shipped parse (same labels)
        assert set(recomputed.inferred) == {tuple(tr) for tr in shipped["inferred"]}
        assert recomputed.tbox.to_json() == TBox.from_json(shipped["tbox"]).to_json()


def test_the_shipped_compiled_labs_are_what_their_yaml_compiles_to_today():
    """Fails when a bundled lab or the compiler changed and the compiled forms were not
    regenerated (`python -m pmk_cli.lab.shipped`): a new KB would get yesterday's lab."""
    from pmk_cli.lab.files import bundled_lab, bundled_labs, source

    for name in bundled_labs():
        shipped = bundled_lab(name)
        fresh = source(name, shipped.data, bundled=True)
        assert shipped.triples is not None and set(shipped.triples) == set(fresh.triples or ()), \
            "ontology/closures/ is stale: run `python -m pmk_cli.lab.shipped`"
        assert shipped.prefixes == fresh.prefixes and shipped.sha256 == fresh.sha256


def test_a_user_ontology_closure_is_kept_for_the_next_kb(tmp_path):
    user = tmp_path / "user.ttl"
    user.write_text(PREFIXES + "@prefix ex: <https://example.org/kept#> .\nex:Mug rdfs:subClassOf ioc:Cup .\n")
    plan = plan_ontology(None, read_sources([str(user)]))
    changed, listing = plan.changed, plan.listing
    first = closure_of(None, changed, None, listing)
    second = closure_of(None, changed, None, listing)
    assert not first.cached and second.cached
    assert set(first.inferred) == set(second.inferred) and first.tbox.to_json() == second.tbox.to_json()
    assert Run(tmp_path / "a.kb")("kb", "init", "--ontology", str(user)).exit_code == 0


def test_a_damaged_or_unwritable_cache_costs_only_a_recomputation(tmp_path, monkeypatch):
    user = tmp_path / "user.ttl"
    user.write_text(PREFIXES + "@prefix ex: <https://example.org/damaged#> .\nex:Jar rdfs:subClassOf ioc:Cup .\n")
    plan = plan_ontology(None, read_sources([str(user)]))
    changed, listing = plan.changed, plan.listing
    closure_of(None, changed, None, listing)
    key = cache.key_of([str(k["sha256"]) for k in listing], onto.ENGINE_VERSION)
    entry = cache.cache_dir() / f"{key}.json"
    entry.write_text(json.dumps({"key": key, "source": "damaged"})[:20])
    assert not closure_of(None, changed, None, listing).cached
    locked = tmp_path / "ro"
    locked.mkdir()
    os.chmod(locked, 0o500)
    monkeypatch.setenv("XDG_CACHE_HOME", str(locked / "sub"))
    if os.access(locked, os.W_OK):  # root writes anywhere: nothing to check
        return
    assert Run(tmp_path / "b.kb")("kb", "init", "--ontology", str(user)).exit_code == 0
