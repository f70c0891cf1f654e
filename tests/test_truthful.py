"""Issue 24, nothing lies and nothing crashes: an interrupt's message matches the knowledge base
at every stage of a big assert; values no lab has are refused everywhere; numbers read as
written; a missing KB directory is refused; errors, no-plan reasons, JSON and CSV say what is so."""

import csv
import hashlib
import io
import json
import os
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from conftest import PMK, PREFIXES

HERE = Path(__file__).parent
ROOT = HERE.parent


def pmk(*args: str, cwd=None, env=None, input: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([PMK, *args], capture_output=True, text=True, cwd=cwd, env={**os.environ, **(env or {})},
                          input=input, timeout=180)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# ---- an interrupt says what the knowledge base holds ---------------------------------------
STAGES = ("parsing", "reasoning", "situation", "writing", "committing", "committed", "rendering")


@pytest.mark.long
def test_an_interrupt_at_every_stage_of_a_5000_object_assert_tells_the_truth(kb, scene_file, tmp_path):
    """A real SIGINT (tests/interrupting.py sends it to pmk itself while the stage runs): before
    the commit the file is byte for byte as it was and pmk says so; from the commit on it holds
    the 5,000 objects and pmk says that. (tests/test_environment.py checks that a pipe gets a count.)"""
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    objects = [{"id": f"o{i}", "class": "Cup", "pose": {"position": [2 + (i % 70) * 0.2, (i // 70) * 0.2 - 7, 0.05]}}
               for i in range(5000)]
    scene = tmp_path / "big5000.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": objects}))
    before, known = digest(kb), len(json.loads(pmk("list", "objects", "--json", "--kb", str(kb)).stdout))
    runs = {}
    for stage in STAGES:
        copy = tmp_path / f"{stage}.kb"
        copy.write_bytes(kb.read_bytes())
        harness = [sys.executable, str(HERE / "interrupting.py"), stage, "pmk"]
        runs[stage] = (copy, subprocess.Popen([*harness, "assert", str(scene), "--kb", str(copy)], stdout=subprocess.PIPE,
                                              stderr=subprocess.PIPE, text=True))
    for stage, (copy, proc) in runs.items():
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 130, (stage, err)
        assert "Traceback" not in err and err.count("\n") == 1, (stage, err)
        listed = json.loads(pmk("list", "objects", "--json", "--kb", str(copy)).stdout)
        if stage in ("parsing", "reasoning", "situation", "writing"):
            assert err == "pmk: interrupted; the knowledge base is unchanged\n", (stage, err)
            assert digest(copy) == before and len(listed) == known, stage
        else:
            assert err == f"pmk: interrupted after the write was committed: {copy} holds this command's changes\n", (stage, err)
            assert len(listed) == known + 5000, stage


# ---- values no lab has ---------------------------------------------------------------------
@pytest.mark.parametrize(("name", "text", "field"), [
    ("s.json", '{"pmk": 1, "objects": [{"id": "c", "class": "Cup", "pose": {"position": [1e308, 0, 0]}}]}', "pose.position"),
    ("s.yaml", "pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [1.0e+308, 0, 0]}}\n", "pose.position"),
    ("s.yaml", "pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, size: [0.1, 1e-9, 0.1]}\n", "size"),
    ("s.yaml", "pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, mass: 2e6}\n", "mass"),
    ("s.yaml", "pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [0, 0, 0]}, tag: 99999999999}\n", "tag"),
    ("s.yaml", "pmk: 1\nstamp: 1e300\nobjects: []\n", "stamp"),
    ("s.yaml", "pmk: 1\nframe: fixedCam\nobjects:\n  - {id: c, class: Cup, pose: {position: [999.9, 0, 0]}}\n", "pose.position"),
])
def test_values_no_lab_has_are_refused_with_file_object_field(kb, tmp_path, name, text, field):
    path = tmp_path / name
    path.write_text(text)
    before = digest(kb)
    done = pmk("assert", str(path), "--kb", str(kb))
    assert done.returncode == 2 and f"field '{field}'" in done.stderr and "outside what pmk accepts" in done.stderr, done.stderr
    assert str(path) in done.stderr and digest(kb) == before


ALVAR = """header:
  seq: 1
  stamp: {secs: 10, nsecs: 0}
  frame_id: /fixed_cam_optical_frame
markers:
  - header: {seq: 0, stamp: {secs: 10, nsecs: 0}, frame_id: /fixed_cam_optical_frame}
    id: 1
    confidence: 0
    pose:
      header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: ''}
      pose:
        position: {x: X, y: 0.1, z: 0.8}
        orientation: {x: 1.0, y: 0.0, z: 0.0, w: 0.0}
"""


def test_detections_and_bags_with_values_no_lab_has_are_refused(kb, scene_file, tmp_path):
    import importlib.util

    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    before = digest(kb)
    dump = tmp_path / "markers.txt"
    dump.write_text(ALVAR.replace("X", "1e308"))
    done = pmk("assert", str(dump), "--kb", str(kb))
    assert done.returncode == 2 and "'markers[0].pose.pose.position.x': 1e+308 m is outside" in done.stderr, done.stderr
    spec = importlib.util.spec_from_file_location("make_run_bag", ROOT / "examples" / "make_run_bag.py")
    maker = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(maker)
    from rosbags.rosbag1 import Writer

    bag = tmp_path / "far.bag"
    store = maker.typestore(False)
    with Writer(bag) as writer:
        conn = writer.add_connection("/ar_pose_marker", maker.ALVAR, typestore=store)
        writer.write(conn, 20 * 10**9, store.serialize_ros1(maker.markers(store, 20, [(1, (-0.12, 5e9, 0.77))]), maker.ALVAR))
    done = pmk("assert", str(bag), "--kb", str(kb))
    assert done.returncode == 2 and "position.y': 5,000,000,000 m is outside" in done.stderr, done.stderr
    assert digest(kb) == before


def test_ontology_values_and_options_out_of_bounds_are_refused(kb, tmp_path):
    onto = tmp_path / "far.ttl"
    onto.write_text(PREFIXES + "@prefix ex: <https://example.org/far#> .\n"
                    "ex:Big a owl:Class ; rdfs:subClassOf pmk:MovableObject , "
                    "[ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 3e9 ] .\n"
                    "ex:tableFar a ioc:Table ; pmk:hasPose ex:farPose . ex:farPose a pmk:Pose ; pmk:x 1e308 .\n")
    scene = tmp_path / "none.yaml"
    scene.write_text("pmk: 1\nobjects: []\n")
    before = digest(kb)
    done = pmk("assert", "--ontology", str(onto), str(scene), "--kb", str(kb))
    assert done.returncode == 2 and "refused: 2 values" in done.stderr, done.stderr
    assert "Big's default, mass: 3,000,000,000 kg" in done.stderr and "farPose, x: 1e+308 m" in done.stderr
    assert digest(kb) == before
    for args, what in ((["query", "spatial", "--eps", "nan"], "--eps: nan is not finite"),
                       (["query", "spatial", "--eps", "5"], "--eps: 5 m is outside"),
                       (["query", "temporal", "--at", "1e300"], "--at: 1e+300 s is outside"),
                       (["assert", str(scene), "--max-distance", "1e12"], "--max-distance: 1,000,000,000,000 m is outside"),
                       (["assert", str(scene), "--mount-pose", "1e308,0,0"], "--mount-pose: 1e+308 m is outside")):
        done = pmk(*args, "--kb", str(kb))
        assert done.returncode == 2 and what in done.stderr, (args, done.stderr)


def test_exponents_are_numbers_as_the_user_wrote_them(kb, tmp_path):
    scene = tmp_path / "e.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: [1.0e-1, 1e-1, 5E-2]}, size: [8e-2, 8.0e-2, 1e-1]}\n")
    assert pmk("assert", str(scene), "--kb", str(kb)).returncode == 0
    features = json.loads(pmk("query", "features", "c", "--json", "--kb", str(kb)).stdout)
    assert features["position"] == [0.1, 0.1, 0.05] and features["size"] == [0.08, 0.08, 0.1]
    scene.write_text("pmk: 1\nobjects:\n  - {id: c, class: Cup, pose: {position: ['1e3', 0, 0]}}\n")
    done = pmk("assert", str(scene), "--kb", str(kb))
    assert done.returncode == 2 and "'1e3' is a string; numbers are never quoted" in done.stderr


# ---- the knowledge base's place ------------------------------------------------------------
def test_a_kb_in_a_missing_directory_is_refused_unless_parents(scene_file, tmp_path):
    target = tmp_path / "nope" / "sub" / "lab.kb"
    for args in (["assert", scene_file("serve-wineglass")], ["kb", "init"]):
        done = pmk(*args, "--kb", str(target))
        assert done.returncode == 2 and f"no directory {target.parent}" in done.stderr and "--parents" in done.stderr, done.stderr
        assert not (tmp_path / "nope").exists()
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(target), "--parents").returncode == 0
    backup = tmp_path / "b.nq"
    assert pmk("kb", "export", "--kb", str(target), "--out", str(backup)).returncode == 0
    again = tmp_path / "other" / "x.kb"
    assert pmk("kb", "import", str(backup), "--kb", str(again)).returncode == 2
    assert pmk("kb", "import", str(backup), "--kb", str(again), "--parents").returncode == 0


# ---- the name on the package index -------------------------------------------------------------
def test_the_distribution_is_pmk_cli_and_every_hint_says_so():
    from pmk_cli.errors import install_hint

    assert 'name = "pmk-cli"' in (ROOT / "pyproject.toml").read_text()
    assert install_hint("fd") == 'pip install "pmk-cli[fd]" (from a clone of the repository: pip install ".[fd]")'
    stale = [f"{p.relative_to(ROOT)}" for p in [*ROOT.glob("pmk_cli/**/*.py"), *ROOT.glob("docs/*.md"), ROOT / "README.md"]
             if '"pmk[' in p.read_text() or "install pmk " in p.read_text()]
    assert not stale


# ---- plans -------------------------------------------------------------------------------------
def test_a_goal_that_already_holds_is_an_empty_plan_and_says_so(kb, scene_file, tmp_path):
    assert pmk("assert", scene_file("serve-wineglass"), str(ROOT / "examples" / "wineglass-on-pr5.yaml"), "--kb", str(kb)).returncode == 0
    done = pmk("plan", "serve", "wineglass01", "--to", "PR5", "--kb", str(kb))
    assert done.returncode == 0 and "the goal already holds: wineglass01 is on PR5" in done.stdout
    data = json.loads(pmk("plan", "serve", "wineglass01", "--to", "PR5", "--kb", str(kb), "--json").stdout)
    assert data["plan"] == [] and "already holds" in data["note"]
    shown = pmk("show", "--plan", "serve", "wineglass01", "--to", "PR5", "--out", str(tmp_path / "p.svg"), "--kb", str(kb), "--json")
    assert shown.returncode == 0 and "already holds" in json.loads(shown.stdout)["note"]


BLOCKERS = PREFIXES + """@prefix ex: <https://example.org/blockers#> .
ex:Tumbler a owl:Class ; rdfs:subClassOf pmk:MovableObject ,
    [ a owl:Restriction ; owl:onProperty pmk:hasGraspPart ; owl:hasValue ex:TumblerBody ] ,
    [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 0.1 ] ,
    [ a owl:Restriction ; owl:onProperty pmk:friction ; owl:hasValue 0.3 ] .
ex:TumblerBody a pmk:GraspPart ; rdfs:label "body" ; pmk:width 0.03 ; pmk:approach pmk:SideApproach .
ex:SodaCan a owl:Class ; rdfs:subClassOf pmk:MovableObject ,
    [ a owl:Restriction ; owl:onProperty pmk:hasPushRegion ; owl:hasValue ex:SodaBand ] ,
    [ a owl:Restriction ; owl:onProperty pmk:mass ; owl:hasValue 0.3 ] ,
    [ a owl:Restriction ; owl:onProperty pmk:friction ; owl:hasValue 0.3 ] ,
    [ a owl:Restriction ; owl:onProperty pmk:hasPlacementRegion ; owl:hasValue ioc:PR5 ] .
ex:SodaBand a pmk:PushRegion ; rdfs:label "band" .
"""


@pytest.mark.parametrize(("blocker", "cls", "reason"), [
    ("mycup", "Tumbler", "PR5 is occupied by mycup, which has nowhere to go: no placement region is tagged for it "
                          "(a lab gives them with the object's `regions:` or its class's `placement:`; an ontology with pmk:hasPlacementRegion)"),
    ("sodacan", "SodaCan", "PR5 is occupied by sodacan, which can be pushed but has nowhere to go: "
                           "its placement regions are PR5 (where it is)"),
])
def test_no_plan_names_the_blocker_of_the_asked_region(kb, tmp_path, blocker, cls, reason):
    onto = tmp_path / "blockers.ttl"
    onto.write_text(BLOCKERS)
    scene = tmp_path / "blocked.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: wineglass01, class: Wineglass, pose: {position: [0.40, -0.35, 0.11]}}\n"
                     f"  - {{id: {blocker}, class: {cls}, pose: {{position: [0.33, 0.45, 0.1]}}, size: [0.06, 0.06, 0.1]}}\n")
    assert pmk("assert", "--ontology", str(onto), str(scene), "--kb", str(kb)).returncode == 0
    done = pmk("plan", "serve", "wineglass01", "--to", "PR5", "--kb", str(kb), "--json")
    assert done.returncode == 1
    assert json.loads(done.stdout)["reasons"] == [reason]


# ---- errors in every form ------------------------------------------------------------------
def test_usage_errors_are_pmk_errors_not_boxes():
    for args, first in ((["plan", "serve"], "pmk: error: missing argument 'OBJ'"),
                        (["reach", "--bogus"], "pmk: error: no such option: --bogus"),
                        (["query", "spatial", "--relation", "ontop"], "pmk: error: invalid value for '--relation'"),
                        (["nope"], "pmk: error: no such command 'nope'")):
        done = pmk(*args)
        lines = done.stderr.splitlines()
        assert done.returncode == 2 and lines[0].startswith(first), done.stderr
        assert len(lines) == 2 and lines[1].startswith("hint: `pmk") and "usage: pmk" in lines[1] and "╭" not in done.stderr


def test_sparql_is_read_only_and_its_errors_point_at_the_text(kb, scene_file):
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    done = pmk("query", "sparql", "PREFIX ex: <x:> DELETE WHERE { ?s ?p ?o }", "--kb", str(kb))
    assert done.returncode == 2 and "read-only: it answers SELECT and ASK, not DELETE" in done.stderr and "pmk assert" in done.stderr
    query = "SELECT ?a WHERE { ?a pmk:on ?b ) }"
    done = pmk("query", "sparql", query, "--kb", str(kb))
    column = int(done.stderr.split("column ")[1].split(" ")[0])
    assert done.returncode == 2 and query[column - 1] == ")" and "(at ')')" in done.stderr, done.stderr
    done = pmk("query", "sparql", "SELECT ?a WHERE {\n  ?a pmk:on ?b .\n  ?a foo:bar ?c }", "--kb", str(kb))
    assert "line 3, column 6: undeclared prefix 'foo:' (at 'foo:bar')" in done.stderr, done.stderr


def test_sparql_json_has_numbers_and_booleans_and_tables_the_users_prefixes(kb, tmp_path):
    examples = ROOT / "examples"
    assert pmk("assert", "--ontology", str(examples / "kitchen.ttl"), str(examples / "mugs.yaml"), "--kb", str(kb)).returncode == 0
    rows = json.loads(pmk("query", "sparql", 'SELECT (COUNT(*) AS ?n) (1.5 AS ?d) (true AS ?b) ("x" AS ?s) '
                          "WHERE { ?a a pmk:Pose }", "--json", "--kb", str(kb)).stdout)
    assert isinstance(rows[0]["n"], int) and rows[0]["n"] > 0 and rows[0]["d"] == 1.5 and rows[0]["b"] is True and rows[0]["s"] == "x"
    table = pmk("query", "sparql", "SELECT ?c WHERE { ?c rdfs:subClassOf kit:Mug }", "--kb", str(kb)).stdout
    assert "kit:TeaMug" in table and "https://example.org" not in table, table


def test_csv_has_empty_cells_and_a_column_per_axis(kb, scene_file):
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    rows = list(csv.DictReader(io.StringIO(pmk("list", "objects", "--csv", "--kb", str(kb)).stdout)))
    can = next(r for r in rows if r["id"] == "can01")
    assert (float(can["position_x"]), float(can["position_y"]), float(can["position_z"])) == (0.40, -0.06, 0.175)
    sensors = list(csv.DictReader(io.StringIO(pmk("list", "sensors", "--csv", "--kb", str(kb)).stdout)))
    assert next(r for r in sensors if r["id"] == "fixedCam")["mounted on"] == ""
    assert "-" not in pmk("reach", "wineglass01", "--csv", "--kb", str(kb)).stdout.split(",")


def test_a_conflicting_default_is_told_once_with_names(kb, tmp_path):
    onto = tmp_path / "cupcan.ttl"
    onto.write_text(PREFIXES + "<https://example.org/cc#CupCan> a owl:Class ; rdfs:subClassOf ioc:Cup , ioc:Can .\n")
    scene = tmp_path / "cc.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: b1, class: CupCan, pose: {position: [0.3, 0.25, 0.3]}}\n")
    warned = pmk("assert", "--ontology", str(onto), str(scene), "--kb", str(kb)).stderr.splitlines()
    assert len(warned) == len(set(warned)) == 4, warned
    assert "pmk: warning: b1: hasMaterial: classes give Ceramic, Metal; using Ceramic" in warned


def test_docs_and_figures_agree_with_the_tool(kb, scene_file, tmp_path):
    assert "../shared" not in pmk("ontology", "check", "-h").stdout
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    table = pmk("feasible", "can01", "--kb", str(kb)).stdout
    assert "1.62 N of the 5 N push force" in table
    push = json.loads(pmk("feasible", "can01", "--json", "--kb", str(kb)).stdout)["actions"][1]
    assert push["checks"][0]["force"] == 1.61865 and push["figures"] == ["1.62 N of the 5 N push force"]
    assert "1.62 N of the 5 N push force" in (ROOT / "docs" / "case-study.md").read_text()
    backup, restored = tmp_path / "b.nq", tmp_path / "r.kb"
    assert pmk("assert", "--ontology", str(ROOT / "examples" / "kitchen.ttl"), str(ROOT / "examples" / "mugs.yaml"),
               "--kb", str(kb)).returncode == 0
    assert pmk("kb", "export", "--kb", str(kb), "--out", str(backup)).returncode == 0
    assert pmk("kb", "import", str(backup), "--kb", str(restored)).returncode == 0
    names = [r["name"] for r in json.loads(pmk("ontology", "check", "--json", "--kb", str(restored)).stdout)["ontologies"]]
    assert all(names) and any(n.endswith("kitchen.ttl") for n in names), names
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200 and "| measure |" not in readme
    assert "| measure |" in (ROOT / "docs" / "benchmarks.md").read_text()


# ---- pmk serve over HTTP: statuses ---------------------------------------------------------------
def test_http_errors_have_their_status(kb, scene_file, tmp_path):
    from pmk_cli.service.server import http_status

    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    server = subprocess.Popen([PMK, "serve", "--http", "0", "--kb", str(kb)], stderr=subprocess.PIPE, text=True,
                              env={**os.environ, "PMK_LOCK_TIMEOUT": "0.2"})
    try:
        port = int(server.stderr.readline().split("127.0.0.1:")[1].split("/")[0])
        base = f"http://127.0.0.1:{port}"

        def post(body: str) -> tuple[int, list[dict]]:
            request = urllib.request.Request(base + "/", data=body.encode(), method="POST")
            try:
                with urllib.request.urlopen(request, timeout=60) as answer:
                    return answer.status, [json.loads(x) for x in answer.read().splitlines()]
            except urllib.error.HTTPError as exc:
                return exc.code, [json.loads(x) for x in exc.read().splitlines()]

        assert post('{"id": 1, "query": "reach", "args": {"object": "wineglass01"}}')[0] == 200
        status, answers = post('{"id": 2, "query": "reach", "args": {"object": "wineglas01"}}')
        assert status == 404 and answers[0]["error"]["type"] == "NotFoundError"
        assert post('{"id": 3, "query": "reach", "args": {}}')[0] == 400
        assert post("not json")[0] == 400
        from pmk_cli.storage.lock import write_lock

        with write_lock(kb):
            status, answers = post('{"id": 4, "query": "retract", "args": {"ids": ["can01"]}}')
        assert status == 409 and answers[0]["error"]["type"] == "Busy", answers
        try:
            urllib.request.urlopen(base + "/show?object=nope", timeout=60)
            raise AssertionError("expected 404")
        except urllib.error.HTTPError as exc:
            assert exc.code == 404 and json.loads(exc.read())["type"] == "NotFoundError"
    finally:
        server.terminate()
        server.wait(timeout=30)
    assert http_status([{"error": {"code": 3, "type": "InternalError"}}, {"error": {"code": 2, "type": "UsageError"}}]) == 500
