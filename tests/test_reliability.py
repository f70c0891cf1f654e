"""Reliability and safety: concurrent writers, kill -9 during a large assert, the write lock's
message, unsafe input (YAML tags, XML entities, URLs, injection through ids), backup and
restore, and fuzzed scene and detection files."""

import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import Run


def _pmk(args, cwd, env=None, **kw):
    return subprocess.Popen([sys.executable, "-m", "pmk_cli", *args], cwd=cwd, env={**os.environ, **(env or {})},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _asserted(kb) -> set[str]:
    """The asserted individuals (not their pose and size nodes)."""
    names = {r["s"].rsplit("#", 1)[-1] for r in Run(kb).json(
        "query", "sparql", "SELECT DISTINCT ?s WHERE { GRAPH <https://w3id.org/pmk/graph/asserted> { ?s a ?c } }")}
    return {n for n in names if not n.endswith((".pose", ".size"))}


@pytest.mark.long
def test_six_writers_ten_asserts_each_lose_nothing(kb, tmp_path):
    scenes = []
    for w in range(6):
        for k in range(10):
            path = tmp_path / f"w{w}_{k}.yaml"
            path.write_text(f"pmk: 1\nobjects:\n  - {{id: w{w}_{k}, class: Cup, pose: {{position: [{0.2 + 0.05 * k}, {-0.6 + 0.2 * w}, 0.05]}}}}\n")
            scenes.append(path)
    writers = [subprocess.Popen(["bash", "-c", " && ".join(f"{sys.executable} -m pmk_cli assert {scenes[w * 10 + k]} --kb {kb} > /dev/null"
                                                           for k in range(10))], cwd=tmp_path,
                                stderr=subprocess.PIPE, text=True) for w in range(6)]
    errors = [p.communicate(timeout=600)[1] for p in writers]
    assert all(p.returncode == 0 for p in writers), errors
    assert {f"w{w}_{k}" for w in range(6) for k in range(10)} <= _asserted(kb)
    assert Run(kb).json("kb", "check")["ok"] is True


@pytest.mark.long
def test_kill_9_at_many_points_leaves_the_old_or_the_new_state(kb, tmp_path):
    rng = random.Random(2)
    objs = [{"id": f"k{i}", "class": rng.choice(["Cup", "Can", "Box"]),
             "pose": {"position": [round(rng.uniform(0.2, 0.7), 3), round(rng.uniform(-0.7, 0.7), 3), round(rng.uniform(0, 0.3), 3)]}}
            for i in range(1500)]
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"pmk": 1, "objects": objs}))
    small = tmp_path / "s.yaml"
    small.write_text("pmk: 1\nobjects:\n  - {id: earlier, class: Cup, pose: {position: [0.3, 0.3, 0.05]}}\n")
    assert Run(kb)("assert", str(small)).exit_code == 0
    old = _asserted(kb)
    survived = 0
    for delay in (0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.7, 0.9):
        proc = _pmk(["assert", str(big), "--kb", str(kb)], tmp_path)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        now = _asserted(kb)
        assert now in (old, old | {o["id"] for o in objs}), f"partial state after kill at {delay} s"
        assert Run(kb).json("kb", "check")["ok"] is True
        survived += 1
        if now != old:  # it finished before the kill: start again from the old state
            assert Run(kb)("retract", *[o["id"] for o in objs]).exit_code == 0
    assert survived == 8


def test_a_held_lock_times_out_naming_its_holder(kb, tmp_path, scene_file):
    from pmk_cli.storage.lock import write_lock

    with write_lock(kb):
        proc = _pmk(["assert", scene_file("serve-wineglass"), "--kb", str(kb)], tmp_path, env={"PMK_LOCK_TIMEOUT": "0.5"})
        _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert f"is being written by pid {os.getpid()}" in err and "gave up after 0.5 s" in err


def test_yaml_tags_that_run_code_are_refused(run, kb, tmp_path):
    before = kb.read_bytes()
    evil = tmp_path / "evil.yaml"
    evil.write_text('pmk: 1\nobjects: !!python/object/apply:os.system ["touch pwned"]\n')
    result = run("assert", str(evil))
    assert result.exit_code == 2 and "not valid YAML" in result.stderr
    assert not (tmp_path / "pwned").exists() and kb.read_bytes() == before


LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY a "ha">
 <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
 <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
 <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
 <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
 <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
 <!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">
 <!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">
 <!ENTITY i "&h;&h;&h;&h;&h;&h;&h;&h;&h;&h;">
]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">
 <rdf:Description rdf:about="urn:x"><rdfs:label>&i;</rdfs:label></rdf:Description>
</rdf:RDF>
"""


@pytest.mark.parametrize("text, why", [
    (LAUGHS, "an entity that refers to other entities"),
    (LAUGHS.split("<!ENTITY b")[0] + ' <!ENTITY x SYSTEM "file:///etc/passwd">\n]>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/>\n',
     "an external entity"),
])
def test_xml_entities_are_refused_quickly(run, kb, tmp_path, text, why):
    onto = tmp_path / "laughs.owl"
    onto.write_text(text)
    (tmp_path / "x.yaml").write_text("pmk: 1\nobjects: []\n")
    before = kb.read_bytes()
    start = time.perf_counter()
    result = run("assert", "--ontology", str(onto), str(tmp_path / "x.yaml"))
    assert time.perf_counter() - start < 10
    assert result.exit_code == 2 and why in result.stderr
    assert kb.read_bytes() == before


def test_plain_namespace_entities_are_accepted(run, tmp_path):
    onto = tmp_path / "protege.owl"
    onto.write_text("""<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [ <!ENTITY owl "http://www.w3.org/2002/07/owl#" > <!ENTITY ex "https://example.org/e#" > ]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">
 <rdf:Description rdf:about="&ex;Teacup"><rdf:type rdf:resource="&owl;Class"/>
  <rdfs:subClassOf rdf:resource="https://w3id.org/pmk/ioc-lab#Cup"/></rdf:Description>
</rdf:RDF>
""")
    scene = tmp_path / "s.yaml"
    scene.write_text("pmk: 1\nobjects:\n  - {id: tc, class: Teacup, pose: {position: [0.3, 0.3, 0.05]}}\n")
    assert run("assert", "--ontology", str(onto), str(scene)).exit_code == 0
    assert run.json("query", "features", "tc")["class"] == "Teacup"


def test_urls_are_never_fetched(run):
    result = run("assert", "--ontology", "http://example.org/evil.owl", "-", input="pmk: 1\nobjects: []\n")
    assert result.exit_code == 2 and "does not fetch URLs" in result.stderr


@pytest.mark.parametrize("name", ["x' OR '1'='1", 'x> } INSERT DATA { <a> <b> <c> } #', "wineglass01; DROP TABLE quads", "../../etc/passwd"])
def test_ids_never_reach_sql_or_sparql_as_code(run, kb, scene_file, name):
    run("assert", scene_file("serve-wineglass"))
    before = kb.read_bytes()
    for args in (("query", "features", name), ("feasible", name), ("reach", name), ("retract", name)):
        result = run(*args)
        assert result.exit_code == 2 and "Traceback" not in result.output
    assert kb.read_bytes() == before
    bad = f"pmk: 1\nobjects:\n  - {{id: {json.dumps(name)}, class: Cup, pose: {{position: [0.3, 0.3, 0.05]}}}}\n"
    assert run("assert", "-", input=bad).exit_code == 2 and kb.read_bytes() == before


def test_export_import_round_trip(run, scene_file, tmp_path):
    run("assert", scene_file("serve-coffee"))
    backup = tmp_path / "kb.nq"
    assert run("kb", "export", "--out", str(backup)).exit_code == 0
    restored = Run(tmp_path / "restored.kb")
    assert restored("kb", "import", str(backup)).exit_code == 0
    for args in (("query", "spatial"), ("query", "features", "cup01"), ("feasible", "wineglass01"), ("query", "placement", "cup01")):
        assert restored.json(*args) == run.json(*args)
    assert restored("kb", "import", str(backup)).exit_code == 2  # never over an existing KB
    assert "TriG" in run("kb", "export", "--help").stdout
    trig = run("kb", "export", "--format", "trig")
    assert trig.exit_code == 0 and "GRAPH" not in trig.stdout and "{" in trig.stdout


def test_check_finds_damage(run, kb, scene_file):
    import sqlite3

    run("assert", scene_file("serve-wineglass"))
    assert run.json("kb", "check")["ok"] is True
    conn = sqlite3.connect(kb)
    conn.execute("DELETE FROM quads WHERE g = 2 AND p = '<https://w3id.org/pmk#x>'")
    conn.commit()
    conn.close()
    result = run("kb", "check", "--json")
    assert result.exit_code == 1 and "its pose lacks x, y or z" in result.stdout


# ---- fuzzing: never a traceback, exit 0 or 2, the KB unchanged on 2 -------------------------
json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=10), children, max_size=5),
    max_leaves=30)
keys = st.sampled_from(["pmk", "objects", "frame", "stamp", "scene", "id", "class", "pose", "position", "orientation",
                        "rpy", "size", "mass", "filled", "tag", "markers", "header", "detections", "transforms"])
scene_like = st.fixed_dictionaries({"pmk": st.sampled_from([1, 1, 2, "1", True, None]),
                                    "objects": st.lists(st.dictionaries(keys, json_values, max_size=6), max_size=4)})
CASES = {"tried": 0}


def _check_fuzz(run, kb, text: str, name: str) -> None:
    before = kb.read_bytes()
    CASES["tried"] += 1
    path = kb.parent / name
    path.write_text(text, encoding="utf-8")
    result = run("assert", str(path))
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output and "internal error" not in result.stderr, result.stderr
    if result.exit_code == 2:
        assert result.stderr.startswith("pmk: error:") and kb.read_bytes() == before


# 30 examples each in the quick suite, 300 in the long runs (pytest -m long, as .ci/run runs it)
QUICK, LONG = (settings(max_examples=n, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]) for n in (30, 300))
scenes_fuzzed = given(st.one_of(scene_like, json_values))
dumps_fuzzed = given(st.dictionaries(keys, json_values, min_size=1, max_size=5), st.sampled_from(["markers", "detections", "transforms"]))


def _fuzz_scene(run, kb, doc):
    _check_fuzz(run, kb, json.dumps(doc, allow_nan=True), "fuzz.json")


def _fuzz_dump(run, kb, doc, kind):
    import yaml

    doc.setdefault(kind, doc.pop(kind, []))
    _check_fuzz(run, kb, yaml.safe_dump(doc, allow_unicode=True) + "---\n", "fuzz.txt")


@QUICK
@scenes_fuzzed
def test_fuzzed_scene_files(run, kb, doc):
    _fuzz_scene(run, kb, doc)


@pytest.mark.long
@LONG
@scenes_fuzzed
def test_fuzzed_scene_files_at_length(run, kb, doc):
    _fuzz_scene(run, kb, doc)


@QUICK
@dumps_fuzzed
def test_fuzzed_detection_dumps(run, kb, doc, kind):
    _fuzz_dump(run, kb, doc, kind)


@pytest.mark.long
@LONG
@dumps_fuzzed
def test_fuzzed_detection_dumps_at_length(run, kb, doc, kind):
    _fuzz_dump(run, kb, doc, kind)


@pytest.mark.parametrize("text", ["[" * 5000 + "]" * 5000, "a:\n" + "".join("  " * i + "- \n" for i in range(3000)),
                                  "pmk: 1\nobjects:\n" + "  - {id: x, class: Cup, pose: {position: [1e400, 0, 0]}}\n",
                                  "\x00\xff\xfe garbage", "pmk: 1\nobjects: [" + ", ".join(["{}"] * 20000) + "]\n"])
def test_deep_huge_and_binary_inputs(run, kb, text):
    _check_fuzz(run, kb, text, "edge.yaml")


def test_an_older_schema_is_refused_but_can_be_exported_and_imported(run, kb, scene_file, tmp_path):
    import sqlite3

    run("assert", scene_file("serve-wineglass"))
    conn = sqlite3.connect(kb)
    conn.execute("UPDATE meta SET value = '3' WHERE key = 'schema_version'")
    conn.commit()
    conn.close()
    refused = run("query", "spatial")
    assert refused.exit_code == 2 and "pmk kb export --kb OLD" in refused.stderr
    backup = tmp_path / "old.nq"
    assert run("kb", "export", "--out", str(backup)).exit_code == 0
    new = Run(tmp_path / "new.kb")
    assert new("kb", "import", str(backup)).exit_code == 0
    assert {"subject": "wineglass01", "relation": "inside", "object": "box01"} in new.json("query", "spatial")


def test_a_schema_4_file_is_read_as_it_is_and_marked_5_by_a_delta(run, kb, scene_file, tmp_path, monkeypatch):
    """Schema 5 only adds the packed parts' delta rows: a schema-4 KB answers unchanged, and the
    first delta written marks it 5, so that a pmk for schema 4 refuses what it cannot read."""
    import sqlite3

    from pmk_cli.situation import stored as situation

    run("assert", scene_file("serve-wineglass"))
    before = run.json("query", "spatial")

    def schema():
        conn = sqlite3.connect(kb)
        try:
            return conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0]
        finally:
            conn.close()

    conn = sqlite3.connect(kb)
    conn.execute("UPDATE meta SET value = '4' WHERE key = 'schema_version'")
    conn.commit()
    conn.close()
    assert run.json("query", "spatial") == before and schema() == "4"
    monkeypatch.setattr(situation, "INCREMENTAL_SHARE", 1.0)
    monkeypatch.setattr(situation, "DELTA_SHARE", 10.0)
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - {id: cup01, class: Cup, pose: {position: [0.33, 0.45, 0.10]}}\n")
    assert run("assert", str(moved)).exit_code == 0
    assert schema() == "5"


def test_a_read_only_directory_gives_a_clear_error(run, kb, scene_file, tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes anywhere: permissions cannot be tested")
    run("assert", scene_file("serve-wineglass"))
    shelf = tmp_path / "shelf"
    shelf.mkdir()
    target = shelf / "ro.kb"
    target.write_bytes(kb.read_bytes())
    shelf.chmod(0o555)
    try:
        result = Run(target)("assert", scene_file("serve-coffee"))
        assert result.exit_code == 2 and "write permission" in result.stderr
        assert Run(target)("query", "spatial").exit_code == 0  # reading still works
    finally:
        shelf.chmod(0o755)


def test_an_unwritable_lock_file_gives_a_clear_error(run, kb, scene_file):
    run("assert", scene_file("serve-wineglass"))
    lock = kb.with_name(kb.name + ".lock")
    lock.unlink(missing_ok=True)
    lock.mkdir()  # what cannot be opened as the lock file, even by root
    try:
        result = run("assert", scene_file("serve-coffee"))
        assert result.exit_code == 2 and "lock file" in result.stderr and "Traceback" not in result.output
        assert run("query", "spatial").exit_code == 0
    finally:
        lock.rmdir()
