"""Issue 25, your lab, not the paper's: a knowledge base holds the metaontology and the labs it
was given; lab files compile to what an OWL lab says (the IOC-Lab answers the same from
`ioc-lab.yaml` and `ioc-lab.ttl` for every command of both case studies); typos are refused
with line, key path and the close word; export round-trips; remembered files are never stale."""

import hashlib
import json
import os
import re
import shutil
from pathlib import Path

import pytest

from conftest import PREFIXES, SCENES, Run

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

# every command of both case studies (docs/case-study.md, the README's tour), as JSON
COMMANDS = [
    ["list", "objects"], ["list", "regions"], ["list", "arms"], ["list", "robots"], ["list", "sensors"], ["list", "tasks"],
    ["query", "spatial"], ["query", "features", "wineglass01"], ["query", "features", "can01"], ["query", "features", "box01"],
    ["query", "features", "cup01"], ["query", "placement", "wineglass01"], ["query", "placement", "cup01"],
    ["query", "constraints", "can01"], ["query", "constraints", "cup01"], ["query", "perception"],
    ["query", "perception", "--object", "wineglass01", "--without", "fixedCam"], ["query", "task", "serveWine"],
    ["query", "task", "serveCan"], ["feasible", "can01"], ["feasible", "wineglass01"], ["feasible", "cup01"],
    ["reach", "wineglass01"], ["reach", "cup01"], ["reach", "--arm", "yumi_left_arm", "--placement"],
    ["reach", "--arm", "yumi_right_arm", "--placement"], ["plan", "serve", "wineglass01", "--to", "PR5"],
    ["plan", "serve", "cup01", "--to", "PR5"], ["pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5"],
    ["query", "sparql", "SELECT ?a ?b WHERE { ?a pmk:on ?b } ORDER BY ?a ?b"],
]


def _scenes(tmp_path: Path) -> list[str]:
    """The case-study scenes without their `lab:` line, so that the KB's lab is the one given."""
    out = []
    for name in ("serve-wineglass", "serve-coffee"):
        path = tmp_path / f"{name}.yaml"
        path.write_text("".join(line for line in (SCENES / f"{name}.yaml").read_text().splitlines(True) if not line.startswith("lab:")))
        out.append(str(path))
    return out


def _pmk(*args: str):
    """A command that takes no knowledge base (`pmk lab check`, `pmk lab compile`)."""
    from typer.testing import CliRunner

    from pmk_cli.cli import app

    return CliRunner().invoke(app, list(args), catch_exceptions=False)


def _answers(kb: Path) -> dict[str, object]:
    run = Run(kb)
    out = {}
    for args in COMMANDS:
        result = run(*args, "--json")
        assert result.exit_code in (0, 1), (args, result.output)
        data = json.loads(result.stdout) if result.stdout.strip().startswith(("{", "[")) else result.stdout
        if isinstance(data, dict):
            data.pop("seconds", None)
        out[" ".join(args)] = data
    return out


@pytest.fixture(scope="module")
def case_study_both_ways(tmp_path_factory):
    """The two case studies on a KB of the lab file `ioc-lab` and on one of `ontology/ioc-lab.ttl`."""
    tmp = tmp_path_factory.mktemp("both")
    scenes = _scenes(tmp)
    lab, owl = tmp / "lab.kb", tmp / "owl.kb"
    assert Run(lab)("assert", "--lab", "ioc-lab", *scenes).exit_code == 0
    kept = os.environ.pop("PMK_LAB", None)  # the OWL KB must not get the lab file too
    try:
        assert Run(owl)("assert", "--ontology", str(ROOT / "ontology" / "ioc-lab.ttl"), *scenes).exit_code == 0
    finally:
        if kept is not None:
            os.environ["PMK_LAB"] = kept
    return lab, owl, scenes


def test_the_ioc_lab_file_answers_as_the_owl_file_for_every_command(case_study_both_ways):
    lab, owl, _ = case_study_both_ways
    from pmk_cli.storage.backends import open_read

    store = open_read(owl)
    try:
        names = [k["name"] for k in store.meta("ontologies")]
    finally:
        store.close()
    assert "ioc-lab" not in names and any(n.endswith("ioc-lab.ttl") for n in names), names  # the OWL KB has no lab file
    ours, theirs = _answers(lab), _answers(owl)
    assert ours == theirs
    assert ours["plan serve cup01 --to PR5"]["plan"] and ours["list robots"][0]["id"] == "yumi"  # answers, not errors, both ways


def test_export_round_trips_from_a_lab_and_from_an_owl_file(case_study_both_ways, tmp_path):
    lab, owl, scenes = case_study_both_ways
    expected = _answers(lab)
    for source in (lab, owl):
        exported = tmp_path / f"{source.stem}-export.yaml"
        done = Run(source)("lab", "export")
        assert done.exit_code == 0, done.output
        exported.write_text(done.stdout)
        again = tmp_path / f"{source.stem}-again.kb"
        assert Run(again)("assert", "--lab", str(exported), *scenes).exit_code == 0
        assert _answers(again) == expected, source


def test_compiling_is_deterministic_and_prints_turtle(tmp_path):
    from pmk_cli.lab.files import lab_source

    first, second = (lab_source(str(EXAMPLES / "shelf-lab.yaml")).triples for _ in range(2))
    assert first == second and len(first) > 50
    out = [_pmk("lab", "compile", str(EXAMPLES / "shelf-lab.yaml")).stdout for _ in range(2)]
    assert out[0] == out[1] and "@prefix shelf-lab: <https://w3id.org/pmk/lab/shelf-lab#> ." in out[0]
    import rdflib

    graph = rdflib.Graph().parse(data=out[0], format="turtle")  # Turtle other tools read
    assert len(graph) == len(set(first))


TYPOS = """pmk-lab: 1
lab: typo-lab
classes:
  Bottle: {parent: MovableObjekt, mass: 0.3, material: Glas, grasp: [{part: neck, width: 0.03, approach: sidee}]}
  Table: {parent: Furniture}
robots:
  panda:
    arms:
      panda_arm:
        payload: 3.0
        reach: [{name: front, min: [0.2, -0.6, -0.05], max: [0.85, 0.6, 0.8]}]
        gripper: {kind: parallel, max_apperture: 0.08}
        carries: [handCam]
furniture:
  shelf: {class: Table, pose: {position: [0.45, 0.5, 0.15]}, size: [0.3, 0.2, 0.3]}
  workTable: {class: Tabel, pose: {position: [0.5, 0.0, 1e308]}}
regions:
  S1: {on: shelff, min: [0.4, 0.45], max: [0.5, 0.55]}
  T1: {on: workTable, min: [0.4, -0.3], max: [0.3, -0.4]}
  K1: {on: shelf, min: [1.0, 0.45], max: [1.1, 0.55]}
objects:
  bottle01: {class: Bottle, regions: [S1, S2], positon: [0, 0, 0]}
tasks:
  shelve: {for: Bottle, steps: [FindObject, PickUpp]}
"""


def test_typos_are_refused_with_line_key_path_and_the_close_word(kb, tmp_path):
    lab = tmp_path / "typo-lab.yaml"
    lab.write_text(TYPOS)
    before = hashlib.sha256(kb.read_bytes()).hexdigest()
    for done in (_pmk("lab", "check", str(lab)), Run(kb)("assert", "--lab", str(lab))):
        assert done.exit_code == 2, done.output
        err = done.stderr
        expected = [
            "line 4, field 'classes.Bottle.parent': unknown class 'MovableObjekt' (did you mean 'MovableObject'?)",
            "field 'classes.Bottle.material': unknown Material 'Glas' (did you mean 'Glass'?)",
            "field 'classes.Bottle.grasp[0].approach': must be side or top, got 'sidee' (did you mean 'side'?)",
            "line 12, field 'robots.panda.arms.panda_arm.gripper.max_apperture': unknown key 'max_apperture' (did you mean 'max_aperture'?)",
            "field 'robots.panda.arms.panda_arm.carries': 'handCam' is not a sensor of this lab",
            "line 16, field 'furniture.workTable.class': unknown class 'Tabel' (did you mean 'Table'?)",
            "field 'furniture.workTable.pose.position[2]': 1e+308 m is outside what pmk accepts",
            "line 18, field 'regions.S1.on': 'shelff' is not a furniture or object of this lab (did you mean 'shelf'?)",
            "field 'regions.T1.max': max [0.3, -0.4] must be above min [0.4, -0.3]",
            "field 'objects.bottle01.regions': 'S2' is not a region of this lab (did you mean 'S1'?)",
            "line 20, field 'regions.K1': the rectangle x 1..1.1, y 0.45..0.55 is not on the top of shelf (x 0.3..0.6, y 0.4..0.6)",
            "field 'objects.bottle01.positon': unknown key 'positon' (did you mean 'pose'?)",
            "field 'tasks.shelve.steps[1]': unknown class 'PickUpp' (did you mean 'PickUp'?)",
        ]
        missing = [e for e in expected if e not in err]
        assert not missing, err
        assert f"refused: {len(expected)} problems found, nothing was changed" in err and "docs/lab-format.md" in err
    assert hashlib.sha256(kb.read_bytes()).hexdigest() == before


def test_a_kb_of_another_lab_has_nothing_of_the_ioc_lab(tmp_path, monkeypatch):
    monkeypatch.delenv("PMK_LAB")
    kb = tmp_path / "shelf.kb"
    run = Run(kb)
    assert run("assert", str(EXAMPLES / "shelf-scene.yaml")).exit_code == 0
    everything = json.dumps([run.json("list", kind) for kind in ("objects", "regions", "arms", "robots", "sensors", "tasks")])
    spatial = json.dumps(run.json("query", "spatial"))
    problem = run("pddl", "problem", "--task", "shelve", "--object", "bottle01", "--to", "S1").stdout
    picture = tmp_path / "p.svg"
    assert run("show", "--out", str(picture)).exit_code == 0
    for text in (everything, spatial, problem, picture.read_text(), run("kb", "export").stdout):
        assert not re.search(r"yumi|mainTable|smallTable|servingTable|\bPR[1-6]\b|IOCLab", text), text[:300]
    assert [r["id"] for r in run.json("list", "robots")] == ["panda"]
    plan = run.json("plan", "shelve", "bottle01", "--to", "S1")
    assert [s["action"] for s in plan["plan"]] == ["pick", "place"] and plan["robot"] == "panda"
    assert run.json("feasible", "bottle01", "--action", "pick")["actions"][0]["arms"] == ["panda_arm"]


def test_a_kb_with_no_lab_says_which_lab_defines_a_class_and_how_to_describe_a_robot(tmp_path, monkeypatch, scene_file):
    monkeypatch.delenv("PMK_LAB")
    run = Run(tmp_path / "bare.kb")
    scene = tmp_path / "glass.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: g1, class: Wineglass, pose: {position: [0.4, 0, 0.1]}}\n")
    done = run("assert", str(scene))
    assert done.exit_code == 2 and "the bundled lab ioc-lab defines it: add `lab: ioc-lab` to the scene" in done.stderr
    plain = tmp_path / "box.yaml"
    plain.write_text("pmk: 1\nobjects:\n  - {id: thing, class: MovableObject, pose: {position: [0.4, 0, 0.1]}, size: [0.1, 0.1, 0.1]}\n")
    assert run("assert", str(plain)).exit_code == 0
    assert [k["name"] for k in run.json("lab", "list") if k["held"]] == []  # the metaontology alone
    done = run("feasible", "thing")
    assert done.exit_code == 2 and "no robot" in done.stderr and "--lab FILE" in done.stderr
    monkeypatch.setenv("PMK_LAB", "ioc-lab")
    assert Run(tmp_path / "ioc.kb")("assert", str(scene)).exit_code == 0  # a new KB takes PMK_LAB's lab
    assert Run(tmp_path / "named.kb")("assert", scene_file("serve-wineglass")).exit_code == 0  # the scene's own `lab:`


def test_a_changed_lab_file_is_noticed_then_re_read(tmp_path):
    lab = tmp_path / "shelf-lab.yaml"
    shutil.copy(EXAMPLES / "shelf-lab.yaml", lab)
    run = Run(tmp_path / "k.kb")
    assert run("assert", "--lab", str(lab)).exit_code == 0
    assert run.json("query", "features", "bottle01")["mass"] == 0.3
    lab.write_text(lab.read_text().replace("mass: 0.30", "mass: 0.45"))
    read = run("query", "features", "bottle01", "--json")
    assert json.loads(read.stdout)["mass"] == 0.3 and f"{lab} changed since the knowledge base loaded it" in read.stderr
    empty = tmp_path / "empty.yaml"
    empty.write_text("pmk: 1\nobjects: []\n")
    write = run("assert", str(empty))
    assert write.exit_code == 0 and "re-read and re-reasoned" in write.stderr
    again = run("query", "features", "bottle01", "--json")
    assert json.loads(again.stdout)["mass"] == 0.45 and "changed" not in again.stderr


def test_owl_lab_typos_in_pmks_namespace_are_flagged(kb, tmp_path):
    onto = tmp_path / "typo.ttl"
    onto.write_text(PREFIXES + "@prefix ex: <https://example.org/t#> .\n"
                    "ex:g a pmk:ParallelGripper ; pmk:maxApperture 0.08 .\n")
    scene = tmp_path / "none.yaml"
    scene.write_text("pmk: 1\nobjects: []\n")
    done = Run(kb)("assert", "--ontology", str(onto), str(scene))
    assert done.exit_code == 0
    assert "pmk:maxApperture is not a term of pmk's metaontology (did you mean pmk:maxAperture?)" in done.stderr
    check = Run(kb)("ontology", "check", "--json")
    assert check.exit_code == 1
    assert json.loads(check.stdout)["unknown_pmk_terms"][0]["term"] == "https://w3id.org/pmk#maxApperture"


def test_the_server_asserts_with_a_lab(tmp_path, monkeypatch):
    from pmk_cli.service.server import Server

    monkeypatch.delenv("PMK_LAB")
    server = Server(str(tmp_path / "s.kb"))
    request = {"id": 1, "query": "assert", "args": {"lab": str(EXAMPLES / "shelf-lab.yaml"),
                                                      "scene": {"pmk": 1, "objects": [{"id": "bottle01", "pose": {"position": [0.35, -0.35, 0.125]}}]}}}
    assert "result" in server.handle(json.dumps(request))
    answer = server.handle(json.dumps({"id": 2, "query": "reach", "args": {"object": "bottle01"}}))
    assert answer["result"]["arms"] == ["panda_arm"]
    server.close()


# ---- symmetry and a grasp part's closing axis (the planner that turns objects over) -----------
def _target(kb: Path, obj: str):
    from pmk_cli.storage.reader import opened
    from pmk_cli.world.model import World
    from pmk_cli.world.objects import target

    with opened(str(kb)) as reader:
        return target(World.of(reader), obj)


def _shelf_lab(folder: Path, bottle: str) -> Path:
    """examples/shelf-lab.yaml and its scene in ``folder``, with the Bottle class's lines ``bottle``
    (grasp and what follows) and a subclass that says nothing of its own."""
    text = (EXAMPLES / "shelf-lab.yaml").read_text()
    old = "    grasp: [{part: neck, width: 0.03, approach: side}]\n"
    assert old in text
    text = text.replace(old, bottle + "  WineBottle: {parent: Bottle}\n")
    (folder / "shelf-lab.yaml").write_text(text)
    scene = (EXAMPLES / "shelf-scene.yaml").read_text() + "  - {id: bottle02, class: WineBottle, pose: {position: [0.38, -0.32, 0.125]}}\n"
    (folder / "shelf-scene.yaml").write_text(scene)
    return folder / "shelf-lab.yaml"


def test_symmetry_and_closing_axis_are_compiled_read_and_exported(tmp_path, monkeypatch):
    monkeypatch.delenv("PMK_LAB")
    lab = _shelf_lab(tmp_path, "    grasp: [{part: neck, width: 0.03, approach: side, axis: x}]\n    symmetry: cylinder\n")
    assert _pmk("lab", "check", str(lab)).exit_code == 0
    turtle = _pmk("lab", "compile", str(lab)).stdout
    assert "owl:onProperty pmk:symmetry ;\n    owl:hasValue \"cylinder\" ." in turtle and 'pmk:closingAxis "x"' in turtle
    kb = tmp_path / "k.kb"
    assert Run(kb)("assert", str(tmp_path / "shelf-scene.yaml")).exit_code == 0
    for obj in ("bottle01", "bottle02"):  # the class's and its subclass's members
        got = _target(kb, obj)
        assert got.symmetry == "cylinder" and [(g.label, g.axis) for g in got.grasp] == [("neck", "x")], got
    exported = Run(kb)("lab", "export")
    assert exported.exit_code == 0 and "symmetry: cylinder" in exported.stdout and "axis: x" in exported.stdout
    again = tmp_path / "again"
    again.mkdir()
    (again / "exported.yaml").write_text(exported.stdout)
    assert _pmk("lab", "check", str(again / "exported.yaml")).exit_code == 0  # the export is a lab file pmk accepts
    scene = (tmp_path / "shelf-scene.yaml").read_text().replace("lab: shelf-lab.yaml", "lab: exported.yaml")
    (again / "shelf-scene.yaml").write_text(scene)
    assert Run(again / "k.kb")("assert", str(again / "shelf-scene.yaml")).exit_code == 0
    assert _target(again / "k.kb", "bottle02") == _target(kb, "bottle02")


def test_a_lab_saying_cylinder_changes_the_target_with_no_code_change(tmp_path, monkeypatch):
    """Box unless the KB says otherwise: the same object, its class's lab file edited."""
    monkeypatch.delenv("PMK_LAB")
    lab = _shelf_lab(tmp_path, "    grasp: [{part: neck, width: 0.03, approach: side}]\n")
    kb = tmp_path / "k.kb"
    run = Run(kb)
    assert run("assert", str(tmp_path / "shelf-scene.yaml")).exit_code == 0
    before = _target(kb, "bottle02")
    assert before.symmetry == "box" and before.grasp[0].axis is None
    lab.write_text(lab.read_text().replace("  WineBottle: {parent: Bottle}\n", "  WineBottle: {parent: Bottle, symmetry: cylinder}\n"))
    assert run("assert", str(tmp_path / "shelf-scene.yaml")).exit_code == 0  # the next write re-reads the lab
    assert _target(kb, "bottle02").symmetry == "cylinder" and _target(kb, "bottle01").symmetry == "box"


def test_symmetry_and_axis_typos_are_refused_with_line_and_the_close_word(tmp_path):
    lab = _shelf_lab(tmp_path, "    grasp: [{part: neck, width: 0.03, approach: side, axis: X}, {part: body, width: 0.07, axis: 2}]\n"
                               "    symmetry: cilinder\n")
    text = lab.read_text().replace("  WineBottle: {parent: Bottle}\n", "  WineBottle: {parent: Bottle, symmetry: sphere, symetry: box}\n")
    lab.write_text(text)
    done = _pmk("lab", "check", str(lab))
    assert done.exit_code == 2
    for expected in ("line 11, field 'classes.Bottle.grasp[0].axis': must be x, y or z (an axis of the object's own box), "
                     "got 'X' (did you mean 'x'?)",
                     "field 'classes.Bottle.grasp[1].axis': must be x, y or z",
                     "line 12, field 'classes.Bottle.symmetry': must be box or cylinder, got 'cilinder' (did you mean 'cylinder'?)",
                     "line 13, field 'classes.WineBottle.symmetry': must be box or cylinder, got 'sphere'",
                     "field 'classes.WineBottle.symetry': unknown key 'symetry' (did you mean 'symmetry'?)"):
        assert expected in done.stderr, done.stderr
    assert "refused: 5 problems found" in done.stderr


def test_an_owl_files_symmetry_and_closing_axis_are_read(kb, tmp_path):
    onto = tmp_path / "cans.ttl"
    onto.write_text(PREFIXES + "@prefix ex: <https://example.org/cans#> .\n"
                    "ex:TallCan a owl:Class ; rdfs:subClassOf ioc:Can ,\n"
                    "    [ a owl:Restriction ; owl:onProperty pmk:symmetry ; owl:hasValue \"cylinder\" ] ,\n"
                    "    [ a owl:Restriction ; owl:onProperty pmk:hasGraspPart ; owl:hasValue ex:TallCanBody ] .\n"
                    "ex:TallCanBody a pmk:GraspPart ; rdfs:label \"tall body\" ; pmk:width 0.04 ; pmk:approach pmk:SideApproach ;\n"
                    "    pmk:closingAxis \"y\" .\n")
    scene = tmp_path / "cans.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: can07, class: TallCan, pose: {position: [0.40, 0.30, 0.075]}}\n"
                     "  - {id: can08, class: Can, pose: {position: [0.60, 0.30, 0.075]}}\n")
    done = Run(kb)("assert", "--ontology", str(onto), str(scene))
    assert done.exit_code == 0 and "not a term of pmk's metaontology" not in done.stderr, done.stderr
    tall, plain = _target(kb, "can07"), _target(kb, "can08")
    assert tall.symmetry == "cylinder" and plain.symmetry == "box"
    assert {(g.id, g.axis) for g in tall.grasp} == {("TallCanBody", "y"), ("CanBody", None)}
    check = Run(kb)("ontology", "check", "--json")
    assert check.exit_code == 0 and json.loads(check.stdout)["unknown_pmk_terms"] == [], check.stdout
    exported = Run(kb)("lab", "export")
    assert "symmetry: cylinder" in exported.stdout and "axis: y" in exported.stdout
    (tmp_path / "exported.yaml").write_text(exported.stdout)
    assert _pmk("lab", "check", str(tmp_path / "exported.yaml")).exit_code == 0
