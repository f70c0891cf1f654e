"""`pmk why` as users run it: the case study's answers (exact text for one), exit codes, names,
JSON, origins that point at lines holding what they say (the bundled lab, a user's Turtle file
and scene, a user's lab), the spatial rules agreeing with `pmk query spatial` on scenes with
objects on their sides, and after a retract."""

from __future__ import annotations

import importlib.resources
import json
import math
import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from why_check import check, leaves

from conftest import Run
from pmk_cli.explain.answer import answer, open_view
from pmk_cli.explain.origins import LAB_KEYS, snake
from pmk_cli.situation.relations import RELATIONS
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def case(run, scene_file) -> Run:
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    return run


def _shown(path: Path) -> str:
    """A file as the tree shows it: relative to the working directory when under it."""
    rel = os.path.relpath(path)
    return path.as_posix() if rel.startswith("..") else rel


def test_a_class_default_exactly(case, scene_file, monkeypatch):
    monkeypatch.chdir(ROOT)  # files under the working directory are shown relative to it
    result = case("why", "wineglass01", "mass", "0.15")
    assert result.exit_code == 0, result.output
    bundled = Path(str(importlib.resources.files("pmk_cli.ontology")))  # the installed lab (in a clone: ontology/)
    lab, scene = _shown(bundled / "labs" / "ioc-lab.yaml"), _shown(Path(scene_file("serve-wineglass")).resolve())
    assert result.stdout == (
        "wineglass01 mass 0.15  [cls-hv1]\n"
        "└─ wineglass01 a (mass value 0.15)  [cax-sco]\n"
        f"   ├─ wineglass01 a Wineglass  <- scene {scene}, line 9\n"
        f"   └─ Wineglass subClassOf (mass value 0.15)  [axiom]  <- lab {lab}, line 17 (a class default)\n")


def test_exit_codes_and_not(case):
    assert case("why", "wineglass01", "inside", "box01").exit_code == 0
    assert case("why", "--not", "wineglass01", "inside", "box01").exit_code == 1
    missing = case("why", "can01", "on", "box01")
    assert missing.exit_code == 1 and "does not hold" in missing.stdout and "fails by" in missing.stdout
    assert case("why", "--not", "can01", "on", "box01").exit_code == 0
    assert case("why", "can01 a MovableObject").exit_code == 0  # one argument of three words
    assert case("why", "ioc:can01", "rdf:type", "pmk:MovableObject").exit_code == 0
    assert case("why", "can01", "mass", "0.55").exit_code == 0  # a number, compared as one
    assert case("why", "can01", "mass", "0.550").exit_code == 0


def test_unknown_names_are_usage_errors_with_the_closest(case):
    result = case("why", "wineglas01", "a", "Wineglass")
    assert result.exit_code == 2 and "wineglass01" in result.output
    result = case("why", "wineglass01", "a", "Wineglas")
    assert result.exit_code == 2 and "Wineglass" in result.output
    assert case("why", "wineglass01", "a").exit_code == 2


def test_why_not_names_the_missing_premise(case):
    data = case.json("why", "--not", "can01", "hasMaterial", "Glass")
    assert data["holds"] is False
    rules = {m["rule"] for m in data["missing"]}
    assert "cls-hv1" in rules and "pmk:single-valued" in rules
    text = case("why", "--not", "wineglass01", "on", "smallTable").stdout
    assert "on needs the gap within 0.01 m" in text


def test_json_has_full_iris_and_checks_with_owlrl(case):
    doc = case.json("why", "wineglass01", "a", "WSubject")
    assert doc["fact"] == [t.IOC + "wineglass01", t.RDF + "type", t.PMK + "WSubject"] and doc["holds"] is True
    assert check(doc) == []
    every = case.json("why", "--all", "--max", "3", "wineglass01", "a", "Artifact")
    assert 1 <= len(every["derivations"]) <= 3
    for d in every["derivations"]:
        assert check(d) == []


def _words(triple: list) -> set[str]:
    s, p, o = triple
    local = p.rsplit("#", 1)[-1]
    words = {snake(local), local, *LAB_KEYS.get(f"<{p}>", ()), snake(local).removeprefix("has_")}
    if isinstance(o, dict):
        words |= {o["lexical"], str(o["value"])}
    elif not o.startswith("_:"):
        words.add(o.rsplit("#", 1)[-1])
        words.add(snake(o.rsplit("#", 1)[-1]).removeprefix("has_"))  # owl:onProperty pmk:hasSize: the lab's `size:`
    return words - {"type", "a", "first", "rest", "nil", "Restriction"}


def _says(origin: dict, leaf: dict) -> bool:
    """The origin's line holds what the leaf says: a key, the value or the subject's name (a
    class expression: its property or value); a default not in the file says so."""
    if "not in the file" in origin.get("note", ""):
        return True
    line = Path(origin["file"]).read_text().splitlines()[origin["line"] - 1]
    words = set().union(*(_words(tr) for tr in leaf.get("axiom") or [leaf["fact"]]))
    s = leaf["fact"][0]
    words |= {s.rsplit("#", 1)[-1]} if origin["kind"] != "scene" else {"id:", "position", "orientation", "rpy"}
    return any(w and w in line for w in words)


def _all_origins(run: Run, facts: list[list[str]]) -> list[tuple[dict, list]]:
    out = []
    for fact in facts:
        doc = run.json("why", *fact)
        assert doc["holds"], fact  # (the derivations themselves are checked with owlrl in test_why.py)
        out += [(leaf["origin"], leaf) for leaf in leaves(doc)]
    return out


def test_origins_point_at_lines_that_hold_what_they_say(case, scene_file):
    assert case("assert", scene_file("serve-coffee")).exit_code == 0
    facts = [["wineglass01", "a", "WSubject"], ["cup01", "inside", "box01"], ["can01", "hasMaterial", "Metal"],
             ["box01", "contains", "cup01"], ["wineglass01", "on", "smallTable"], ["yumi_left_arm", "a", "Arm"],
             ["can01", "friction", "0.3"], ["servingTable", "above", "mainTable"], ["can01", "occupies", "PR3"]]
    found = _all_origins(case, facts)
    with_lines = [(o, f) for o, f in found if "line" in o]
    assert len(with_lines) >= 30 and {o["kind"] for o, _f in with_lines} >= {"scene", "lab", "ontology"}
    wrong = [(o, f) for o, f in with_lines if not _says(o, f)]
    assert wrong == []


def test_a_users_turtle_file_and_lab_file(tmp_path):
    run = Run(tmp_path / "kitchen.kb")
    assert run("assert", "--ontology", str(ROOT / "examples" / "kitchen.ttl"), str(ROOT / "examples" / "mugs.yaml")).exit_code == 0
    found = _all_origins(run, [["mug01", "mass", "0.3"], ["mug01", "a", "MovableObject"], ["mug01", "hasGraspPart", "MugHandle"]])
    assert all(_says(o, f) for o, f in found if "line" in o) and any("kitchen.ttl" in o.get("file", "") for o, _f in found)
    shelf = Run(tmp_path / "shelf.kb")
    assert shelf("assert", str(ROOT / "examples" / "shelf-scene.yaml")).exit_code == 0
    found = _all_origins(shelf, [["bottle01", "mass", "0.3"], ["bottle01", "on", "workTable"], ["bottle01", "occupies", "T1"]])
    assert all(_says(o, f) for o, f in found if "line" in o) and any("shelf-lab.yaml" in o.get("file", "") for o, _f in found)


def test_a_retracted_fact_and_its_premises_are_gone(case):
    assert case("why", "wineglass01", "inside", "box01").exit_code == 0
    assert case("retract", "wineglass01").exit_code == 0
    assert case("why", "wineglass01", "inside", "box01").exit_code in (1, 2)  # gone: no box, or not an individual any more


def test_the_server_answers_why(case):
    line = json.dumps({"id": 1, "query": "why", "args": {"fact": ["wineglass01", "a", "MovableObject"]}})
    result = case("serve", input=line + "\n")
    answer = json.loads(result.stdout.splitlines()[0])
    assert answer["result"]["rule"] == "cax-sco" and answer["result"]["holds"] is True


# ---- the spatial rules against `pmk query spatial`, objects on their sides too ------------------

# no coordinate a tolerance away from another face (relations.md: a tie may fall either way)
box = st.tuples(st.sampled_from([0.3013, 0.4237, 0.5519]), st.sampled_from([-0.2071, -0.0833, 0.0519, 0.2087]), st.sampled_from([0.0513, 0.1229, 0.2011]),
                st.sampled_from([(0, 0, 0), (math.pi / 2, 0, 0), (0, math.pi / 2, 0.3), (0, 0, math.pi / 4)]),
                st.sampled_from([(0.08, 0.08, 0.1), (0.2, 0.2, 0.12), (0.1, 0.05, 0.3)]))


@settings(max_examples=5, deadline=None, database=None, phases=[Phase.explicit, Phase.generate],  # shrinking takes minutes
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(box, min_size=2, max_size=4))
def test_spatial_answers_agree_with_query_spatial(tmp_path_factory, boxes):
    folder = tmp_path_factory.mktemp("boxes")
    objects = [{"id": f"b{k}", "class": "Box", "pose": {"position": list(b[:3]), "rpy": list(b[3])}, "size": list(b[4])}
               for k, b in enumerate(boxes)]
    (folder / "scene.json").write_text(json.dumps({"pmk": 1, "objects": objects}))
    run = Run(folder / "pmk.kb")
    assert run("assert", str(folder / "scene.json")).exit_code == 0
    stored = {(f["subject"], f["relation"], f["object"]) for f in run.json("query", "spatial")}
    names = [o["id"] for o in objects]
    store = backends.open_read(folder / "pmk.kb")
    view = open_view(store)  # the core, as `pmk why` calls it: one view for the 100-odd questions
    for a in names:
        for b in names:
            for rel in RELATIONS if a != b else ():
                doc = answer(view, [a, rel, b]).data
                assert doc["holds"] == ((a, rel, b) in stored), (a, rel, b)
                if doc["holds"]:
                    conds = doc["figures"]["conditions"]
                    assert doc["rule"] == f"pmk:{rel}" and all(c["holds"] for c in conds)
                else:
                    assert any(m.get("failing_by", 0) > 0 and m.get("test") for m in doc["missing"]), (a, rel, b, doc)
    store.close()


def test_schema_facts_and_names_read_as_a_scene_reads_classes(case):
    """`Artifact` names pmk's class and IEEE 1872's; as a scene's `class: Artifact` does, it is pmk's."""
    doc = case.json("why", "Wineglass", "subClassOf", "Artifact")
    assert doc["rule"] == "scm-sco" and doc["fact"][2] == t.PMK + "Artifact" and check(doc) == []
    assert case.json("why", "Artifact", "subClassOf", "WSubject")["rule"] is None  # stated in pmk.ttl
    text = case("why", "--not", "Wineglass", "subClassOf", "Can").stdout
    assert "no chain of subClassOf" in text and "MovableObject" in text
    assert case.json("why", "yumi_left_arm", "armOf", "yumi")["rule"] == "prp-inv2"
