"""The command line end to end, through CliRunner: outputs, JSON shapes, exit codes."""

import json

import pytest

from conftest import golden
from pmk_cli.storage import backends
from pmk_cli.storage.protocol import G


def test_assert_prints_the_asserted_ids_and_the_kb(run, scene_file):
    data = run.json("assert", scene_file("serve-wineglass"))
    assert data["asserted"] == ["can01", "wineglass01"]
    assert data["kb"] == str(run.kb)


def test_spatial_serve_wineglass_matches_golden(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    facts = run.json("query", "spatial")
    assert facts == golden("serve-wineglass.spatial.json")
    # the paper's answers (ioc-lab.md)
    for fact in (("box01", "on", "mainTable"), ("wineglass01", "inside", "box01"),
                 ("can01", "on", "smallTable"), ("smallTable", "left", "box01")):
        assert dict(zip(("subject", "relation", "object"), fact)) in facts


def test_spatial_serve_coffee_matches_golden(run, scene_file):
    run("assert", scene_file("serve-coffee"))
    facts = run.json("query", "spatial")
    assert facts == golden("serve-coffee.spatial.json")
    assert {"subject": "cup01", "relation": "inside", "object": "box01"} in facts
    assert {"subject": "wineglass01", "relation": "on", "object": "smallTable"} in facts


def test_features_match_golden(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    assert run.json("query", "features", "wineglass01") == golden("serve-wineglass.wineglass01.json")
    assert run.json("query", "features", "can01") == golden("serve-wineglass.can01.json")


def test_filled_cup_weighs_its_coffee(run, scene_file):
    run("assert", scene_file("serve-coffee"))
    cup = run.json("query", "features", "cup01")
    assert cup["mass"] == 0.25 and cup["filled"] is True and cup["material"] == "ceramic"
    assert cup["size"] == [0.08, 0.08, 0.1]


def test_spatial_filters(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    assert run.json("query", "spatial", "--relation", "inside") == [
        {"subject": "wineglass01", "relation": "inside", "object": "box01"}]
    assert run.json("query", "spatial", "--subject", "can01", "--relation", "on") == [
        {"subject": "can01", "relation": "on", "object": "smallTable"}]
    objects = {f["subject"] for f in run.json("query", "spatial", "--object", "box01")}
    assert objects == {"can01", "mainTable", "servingTable", "smallTable", "wineglass01"}


def test_spatial_eps_recomputes(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    # with a 3 cm tolerance box01's side meets can01's: box01 is no longer right of it
    right = {"subject": "box01", "relation": "right", "object": "can01"}
    assert right in run.json("query", "spatial", "--subject", "box01")
    assert right not in run.json("query", "spatial", "--subject", "box01", "--eps", "0.03")
    # and the glass's bottom (0.02 m up) is within it of the main table's top, yet the glass
    # rests in box01, which stands on the table (relations.md: what rests in a container)
    assert {"subject": "wineglass01", "relation": "inside", "object": "box01"} in \
        run.json("query", "spatial", "--subject", "wineglass01", "--eps", "0.03")
    assert {"subject": "wineglass01", "relation": "on", "object": "mainTable"} not in \
        run.json("query", "spatial", "--subject", "wineglass01", "--eps", "0.03")


def test_ndjson_is_one_object_per_line(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    out = run("query", "spatial", "--relation", "on", "--ndjson").stdout.splitlines()
    assert [json.loads(line)["subject"] for line in out] == ["box01", "can01", "servingTable", "smallTable"]


def test_table_in_a_pipe_is_plain_and_complete(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    lines = run("query", "spatial").stdout.splitlines()
    assert lines[0].split() == ["subject", "relation", "object"]
    assert len(lines) == 1 + len(golden("serve-wineglass.spatial.json"))
    assert "wineglass01   inside    box01" in lines


def test_assert_from_stdin(run, scene_file):
    text = open(scene_file("serve-coffee")).read()
    data = run.json("assert", "-", input=text)
    assert data["asserted"] == ["cup01", "wineglass01"]


def test_reassert_replaces_the_previous_assertion(run, tmp_path):
    first = tmp_path / "a.yaml"
    first.write_text("pmk: 1\nobjects:\n  - {id: mug1, class: Cup, pose: {position: [0.4, 0.45, 0.1]}, mass: 0.9}\n")
    second = tmp_path / "b.yaml"
    second.write_text("pmk: 1\nobjects:\n  - {id: mug1, pose: {position: [0.4, 0.45, 0.1]}}\n")
    run("assert", str(first))
    assert run.json("query", "features", "mug1")["mass"] == 0.9
    run("assert", str(second))
    mug = run.json("query", "features", "mug1")
    assert mug["mass"] == 0.15 and mug["class"] == "Cup"


def test_moving_furniture_changes_the_situation(run, tmp_path, scene_file):
    run("assert", scene_file("serve-wineglass"))
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - {id: box01, pose: {position: [0.40, 0.45, 0.11]}}\n")
    run("assert", str(moved))
    facts = run.json("query", "spatial", "--subject", "box01", "--relation", "on")
    assert facts == [{"subject": "box01", "relation": "on", "object": "servingTable"}]


def test_retract(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    assert run.json("retract", "can01") == {"retracted": ["can01"]}
    subjects = {f["subject"] for f in run.json("query", "spatial")}
    assert "can01" not in subjects and "wineglass01" in subjects
    result = run("retract", "can01")
    assert result.exit_code == 2 and "not asserted: can01" in result.stderr


def test_unknown_object_is_exit_2_naming_it(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    result = run("query", "features", "teapot7")
    assert result.exit_code == 2
    assert "unknown object 'teapot7'" in result.stderr and result.stdout == ""


def test_missing_kb_is_exit_2_with_a_hint(tmp_path):
    from conftest import Run

    result = Run(tmp_path / "none.kb")("query", "spatial")
    assert result.exit_code == 2 and "no knowledge base" in result.stderr and "pmk assert" in result.stderr


def test_sparql_select_and_ask(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    rows = run.json("query", "sparql", "PREFIX pmk: <https://w3id.org/pmk#> "
                    "SELECT ?s WHERE { ?s pmk:inside ?o } ORDER BY ?s")
    assert rows == [{"s": "https://w3id.org/pmk/ioc-lab#wineglass01"}]
    # one mass per object in the default graph, the instance's own winning
    masses = run.json("query", "sparql", "PREFIX ioc: <https://w3id.org/pmk/ioc-lab#> PREFIX pmk: <https://w3id.org/pmk#> "
                      "SELECT ?m WHERE { ioc:can01 pmk:mass ?m }")
    assert masses == [{"m": 0.55}]  # a typed number is a JSON number (issue 24)
    yes = run("query", "sparql", "ASK { ?s <https://w3id.org/pmk#on> <https://w3id.org/pmk/ioc-lab#smallTable> }")
    assert yes.exit_code == 0 and yes.stdout.strip().endswith("true")
    no = run("query", "sparql", "ASK { ?s <https://w3id.org/pmk#inside> <https://w3id.org/pmk/ioc-lab#smallTable> }", "--json")
    assert no.exit_code == 1 and json.loads(no.stdout) is False
    bad = run("query", "sparql", "SELECT WHERE {")
    assert bad.exit_code == 2 and "SPARQL" in bad.stderr


def test_usage_errors_are_exit_2(run):
    assert run("query", "spatial", "--relation", "under").exit_code == 2
    assert run("frobnicate").exit_code == 2


def test_ontology_check_on_the_kb(run):
    data = run.json("ontology", "check")
    assert data["consistent"] is True
    standard = {a["class"]: a["standard"] for a in data["alignment"]}
    assert standard["Robot"] == "http://purl.org/ieee1872-owl/cora-bare#Robot"
    assert standard["Artifact"] == "http://purl.org/ieee1872-owl/sumo-cora#Artifact"


def test_every_command_has_an_example_in_its_help():
    from typer.testing import CliRunner

    from pmk_cli.cli import app

    def leaves(group, path):  # every command of the app, found from the app itself
        for name, cmd in group.commands.items():
            if hasattr(cmd, "commands"):
                yield from leaves(cmd, [*path, name])
            else:
                yield [*path, name]

    import typer

    commands = list(leaves(typer.main.get_command(app), []))
    assert len(commands) >= 21
    for args in commands:
        result = CliRunner().invoke(app, [*args, "--help"])
        assert result.exit_code == 0 and "Example:" in result.stdout and "pmk " in result.stdout, args


def test_read_commands_import_neither_rdflib_owlrl_nor_numpy(run, scene_file, tmp_path):
    import os
    import subprocess
    import sys

    run("assert", scene_file("serve-wineglass"))
    for args in (["query", "spatial"], ["query", "spatial", "--subject", "can01"], ["query", "features", "can01"],
                 ["feasible", "can01"], ["reach", "wineglass01"], ["query", "placement", "wineglass01"],
                 ["query", "constraints", "cup01"], ["query", "perception"], ["query", "task", "serveWine"],
                 ["query", "temporal"]):
        out = subprocess.run([sys.executable, "-X", "importtime", "-m", "pmk_cli", *args, "--kb", str(run.kb)],
                             capture_output=True, text=True, cwd=tmp_path, env={**os.environ})
        assert out.returncode == 0, out.stderr
        imported = {line.rsplit("|", 1)[-1].strip().split(".")[0] for line in out.stderr.splitlines() if line.startswith("import time:")}
        assert not imported & {"rdflib", "owlrl", "numpy", "pyoxigraph"}, (args, imported & {"rdflib", "owlrl", "numpy", "pyoxigraph"})


def test_the_process_exits_with_the_commands_status_and_all_its_output(run, scene_file, tmp_path):
    """main() leaves with os._exit: the status, every byte of stdout and the error must still
    get out, and a reader that goes away early (| head) is no error."""
    import os
    import subprocess
    import sys

    run("assert", scene_file("serve-wineglass"))
    pmk = [sys.executable, "-m", "pmk_cli"]
    full = subprocess.run(pmk + ["query", "spatial", "--json", "--kb", str(run.kb)], capture_output=True, text=True, cwd=tmp_path)
    assert full.returncode == 0 and json.loads(full.stdout) == run.json("query", "spatial")
    bad = subprocess.run(pmk + ["query", "features", "nosuch", "--kb", str(run.kb)], capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and "unknown object 'nosuch'" in bad.stderr and not bad.stdout
    head = subprocess.run(f"{sys.executable} -m pmk_cli query spatial --kb {run.kb} | head -1", shell=True,
                          capture_output=True, text=True, cwd=tmp_path, env={**os.environ})
    assert head.returncode == 0 and head.stdout.startswith("subject") and "Error" not in head.stderr, head.stderr


def test_spatial_subject_filter_reads_the_same_facts(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    every = run.json("query", "spatial")
    for name in ("box01", "can01", "mainTable", "wineglass01"):
        assert run.json("query", "spatial", "--subject", name) == [f for f in every if f["subject"] == name]


def test_reasserting_a_few_objects_gives_the_full_recomputation(run, scene_file, tmp_path, template_kb, monkeypatch):
    """The incremental situation (only the moved boxes' relations recomputed) equals a fresh one."""
    import shutil

    from pmk_cli.situation import stored as situation

    calls = []
    real = situation._store_delta
    monkeypatch.setattr(situation, "INCREMENTAL_SHARE", 1.0)  # this small scene takes the incremental path too
    monkeypatch.setattr(situation, "DELTA_SHARE", 10.0)  # and stores deltas, however much of it moved
    monkeypatch.setattr(situation, "_store_delta", lambda *a: calls.append(real(*a)) or calls[-1])

    run("assert", scene_file("serve-wineglass"))
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - {id: can01, class: Can, pose: {position: [0.40, 0.06, 0.175]}}\n"
                     "  - {id: cup01, class: Cup, pose: {position: [0.33, 0.45, 0.10]}}\n")
    run("assert", str(moved))
    run("retract", "wineglass01")
    fresh = tmp_path / "fresh.kb"
    shutil.copy(template_kb, fresh)
    both = tmp_path / "both.yaml"
    both.write_text("pmk: 1\nobjects:\n  - {id: can01, class: Can, pose: {position: [0.40, 0.06, 0.175]}}\n"
                    "  - {id: cup01, class: Cup, pose: {position: [0.33, 0.45, 0.10]}}\n")
    from conftest import Run

    Run(fresh)("assert", str(both))
    assert run.json("query", "spatial") == Run(fresh).json("query", "spatial")
    assert run.json("query", "placement", "cup01") == Run(fresh).json("query", "placement", "cup01")
    assert {"subject": "can01", "relation": "on", "object": "smallTable"} in run.json("query", "spatial", "--subject", "can01")
    assert len(calls) >= 2 and None not in calls  # the re-assert and the retract were stored as deltas
    assert run.json("kb", "check")["ok"] is True


@pytest.mark.parametrize("delta_share, chunk", [(0.0, None), (10.0, None), (10.0, 50)])
def test_incremental_situation_on_a_generated_scene(tmp_path, template_kb, monkeypatch, delta_share, chunk):
    """Re-asserts and a retract, as deltas (10.0: one delta grown over three writes; with chunks
    of 50 triples, subjects' runs cross chunk borders) or folded into whole writes (0.0)."""
    import json
    import random
    import shutil

    from conftest import Run
    from pmk_cli.situation import stored as situation
    from pmk_cli.storage import packed

    monkeypatch.setattr(situation, "DELTA_SHARE", delta_share)
    if chunk:
        monkeypatch.setattr(packed, "CHUNK", chunk)

    rng = random.Random(5)
    objs = [{"id": f"o{i}", "class": rng.choice(["Wineglass", "Can", "Cup", "Box"]),
             "pose": {"position": [round(rng.uniform(0.2, 0.7), 2), round(rng.uniform(-0.7, 0.7), 2), round(rng.uniform(0.0, 0.3), 2)]}}
            for i in range(120)]
    kb, fresh = tmp_path / "a.kb", tmp_path / "b.kb"
    shutil.copy(template_kb, kb)
    shutil.copy(template_kb, fresh)
    (tmp_path / "all.json").write_text(json.dumps({"pmk": 1, "objects": objs}))
    Run(kb)("assert", str(tmp_path / "all.json"))
    for o in objs[:9]:
        o["pose"]["position"][1] = round(o["pose"]["position"][1] + 0.05, 2)
    (tmp_path / "moved.json").write_text(json.dumps({"pmk": 1, "objects": objs[:9]}))
    Run(kb)("assert", str(tmp_path / "moved.json"))
    for o in objs[5:12]:  # some of them again, and others
        o["pose"]["position"][0] = round(o["pose"]["position"][0] - 0.04, 2)
    (tmp_path / "again.json").write_text(json.dumps({"pmk": 1, "objects": objs[5:12]}))
    Run(kb)("assert", str(tmp_path / "again.json"))
    Run(kb)("retract", "o100", "o101")
    (tmp_path / "final.json").write_text(json.dumps({"pmk": 1, "objects": [o for o in objs if o["id"] not in ("o100", "o101")]}))
    Run(fresh)("assert", str(tmp_path / "final.json"))
    with_delta = backends.open_read(kb)
    try:
        assert (with_delta.situation_delta(G.SITUATION) is not None) == (delta_share > 0)
    finally:
        with_delta.close()
    assert Run(kb).json("query", "spatial") == Run(fresh).json("query", "spatial")
    for name in ("o0", "o5", "o8", "o11", "o99"):  # moved once, twice, and never
        assert Run(kb).json("query", "spatial", "--subject", name) == Run(fresh).json("query", "spatial", "--subject", name)
    assert Run(kb).json("query", "placement", "o5") == Run(fresh).json("query", "placement", "o5")
    assert Run(kb).json("kb", "check")["triples"] == Run(fresh).json("kb", "check")["triples"]
    assert Run(kb).json("query", "sparql", "SELECT (COUNT(*) AS ?n) WHERE { GRAPH <https://w3id.org/pmk/graph/inferred> { ?s ?p ?o } }") == \
        Run(fresh).json("query", "sparql", "SELECT (COUNT(*) AS ?n) WHERE { GRAPH <https://w3id.org/pmk/graph/inferred> { ?s ?p ?o } }")


def test_situation_stored_in_chunks_reads_the_same(run, scene_file, monkeypatch):
    """Chunks of 7 triples: every subject's run crosses chunk borders somewhere."""
    from pmk_cli.storage import packed

    monkeypatch.setattr(packed, "CHUNK", 7)
    run("assert", scene_file("serve-wineglass"))
    every = run.json("query", "spatial")
    assert len(every) > 21
    for name in ("box01", "can01", "mainTable", "smallTable", "wineglass01"):
        assert run.json("query", "spatial", "--subject", name) == [f for f in every if f["subject"] == name]
    assert run.json("query", "placement", "wineglass01")["regions"][1]["occupied_by"] == ["can01"]
    assert run.json("query", "perception", "--object", "wineglass01")["sensors"][0]["sensor"] == "fixedCam"


def test_a_distance_limit_on_the_stored_situation(run, scene_file, tmp_path, template_kb, monkeypatch):
    """`assert --max-distance D` stores only pairs at most D apart; queries still answer exactly."""
    import shutil

    from conftest import Run
    from pmk_cli.situation import stored as situation
    from pmk_cli.storage import backends
    from pmk_cli.storage.protocol import G

    monkeypatch.setattr(situation, "INCREMENTAL_SHARE", 1.0)
    plain = tmp_path / "plain.kb"
    shutil.copy(template_kb, plain)
    Run(plain)("assert", scene_file("serve-wineglass"))
    assert run("assert", scene_file("serve-wineglass"), "--max-distance", "0.1").exit_code == 0

    def stored(kb):
        store = backends.open_read(kb)
        try:
            return len(store.situation_triples(G.SITUATION))
        finally:
            store.close()

    assert stored(run.kb) < stored(plain)
    limited = run.json("query", "spatial", "--max-distance", "0.1")  # served from the store
    assert limited == Run(plain).json("query", "spatial", "--max-distance", "0.1")
    assert run.json("query", "spatial") == Run(plain).json("query", "spatial")  # no limit asked: exact, recomputed
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - {id: can01, class: Can, pose: {position: [0.40, 0.06, 0.175]}}\n")
    run("assert", str(moved))  # the limit stays; the incremental path honours it
    Run(plain)("assert", str(moved))
    assert run.json("query", "spatial", "--max-distance", "0.1") == Run(plain).json("query", "spatial", "--max-distance", "0.1")
    assert run("assert", str(moved), "--max-distance", "none").exit_code == 0
    assert stored(run.kb) == stored(plain)
    assert run("assert", str(moved), "--max-distance", "far").exit_code == 2


def test_every_top_level_command_is_found_where_the_lazy_start_up_looks():
    """`pmk CMD` loads only CMD's module (cli/__init__.py's HOME): a command added elsewhere
    must be listed there, or `pmk CMD` would not find it."""
    import typer.main

    from pmk_cli import cli

    everything = typer.main.get_command(cli._app())
    assert set(everything.commands) == set(cli.HOME) | {"query"}
    for name in cli.HOME:
        alone = typer.main.get_command(cli._app(name))
        assert list(alone.commands) == [name]
        assert alone.commands[name].get_help(_context(alone, name)) == everything.commands[name].get_help(_context(everything, name))


def _context(group, name):
    parent = group.context_class(group, info_name="pmk")  # typer's own click, whichever it carries
    return group.context_class(group.commands[name], info_name=name, parent=parent)
