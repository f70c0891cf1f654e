"""Uncertain poses (uncertainty.md): probabilities that are calibrated against the world the
observations came from, better than the crisp answer at the mean, the same from a Detection3D
dump as from the equivalent scene, gating reach at --min-prob; values checked like every value,
and every answer without --prob what it was."""

from __future__ import annotations

import json
import math
import random

import pytest
from typer.testing import CliRunner

from conftest import Run, asserted
from pmk_cli.cli import app
from pmk_cli.situation.likely import probabilities
from pmk_cli.situation.relations import RELATIONS, Box, relations
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t

SIGMA, SIGMA_YAW = 0.01, 0.1
CUP = (0.08, 0.08, 0.10)


def _scene(rnd: random.Random, n: int) -> list[tuple[str, float, float, float]]:
    """n cups standing on the main table (z exact: on a surface its height is known), close
    enough together that their relations are in doubt: (id, x, y, yaw) of the true poses."""
    return [(f"c{k}", rnd.uniform(0.25, 0.55), rnd.uniform(-0.55, -0.25), rnd.uniform(-math.pi, math.pi)) for k in range(n)]


def _quat(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def _observe(tmp_path, k: int, truth, rnd: random.Random) -> Run:
    objects = [{"id": i, "class": "Cup", "size": list(CUP),
                "pose": {"position": [x + rnd.gauss(0, SIGMA), y + rnd.gauss(0, SIGMA), 0.05], "orientation": _quat(yaw + rnd.gauss(0, SIGMA_YAW)),
                         "sigma": [SIGMA, SIGMA, 0.0], "sigma_yaw": SIGMA_YAW}} for i, x, y, yaw in truth]
    scene = tmp_path / f"observed{k}.json"
    scene.write_text(json.dumps({"pmk": 1, "objects": objects}))
    run = Run(tmp_path / f"k{k}.kb")
    assert run("assert", str(scene)).exit_code == 0
    return run


def _calibration(tmp_path, scenes: int, seed: int = 1) -> dict[str, float]:
    rnd = random.Random(seed)
    facts: list[tuple[float, int, int]] = []  # (probability, crisp answer at the mean, truth)
    for k in range(scenes):
        truth = _scene(rnd, 6)
        run = _observe(tmp_path, k, truth, rnd)
        store = backends.open_read(run.kb)
        try:
            found = {(t.local_name(s), r, t.local_name(o)): p for s, r, o, p in probabilities(store, 0.01, 1000, 0)}
            from pmk_cli.situation.layout import boxes

            furniture = [b for b in boxes(store) if not b.id.startswith("c")]
        finally:
            store.close()
        crisp = {(f["subject"], f["relation"], f["object"]) for f in run.json("query", "spatial")}
        true_boxes = furniture + [Box(i, (x, y, 0.05), CUP, tuple(_quat(yaw))) for i, x, y, yaw in truth]
        held = {(f.subject, f.relation, f.object) for f in relations(true_boxes)}
        names = [b.id for b in true_boxes]
        for a in names:
            for b in names:
                if a == b or not (a.startswith("c") or b.startswith("c")):
                    continue  # two certain objects: nothing in doubt
                for r in RELATIONS:
                    key = (a, r, b)
                    facts.append((found.get(key, 0.0), int(key in crisp), int(key in held)))
    bins: dict[int, list[tuple[float, int]]] = {}
    for p, _c, y in facts:
        bins.setdefault(min(int(p * 10), 9), []).append((p, y))
    ece = sum(len(v) / len(facts) * abs(sum(p for p, _ in v) / len(v) - sum(y for _, y in v) / len(v)) for v in bins.values())
    brier = sum((p - y) ** 2 for p, _c, y in facts) / len(facts)
    crisp_brier = sum((c - y) ** 2 for _p, c, y in facts) / len(facts)
    doubtful = [(p, y) for p, _c, y in facts if 0.02 < p < 0.98]  # the facts in doubt alone (most are sure either way)
    halves = [[(p, y) for p, y in doubtful if (p >= 0.5) == upper] for upper in (False, True)]
    ece_doubt = sum(len(v) / len(doubtful) * abs(sum(p for p, _ in v) / len(v) - sum(y for _, y in v) / len(v)) for v in halves if v)
    return {"facts": len(facts), "doubtful": len(doubtful), "ece": ece, "ece_doubtful": ece_doubt, "brier": brier, "crisp": crisp_brier}


@pytest.mark.parametrize("scenes", [pytest.param(8, id="quick"), pytest.param(40, id="long", marks=pytest.mark.long)])
def test_probabilities_are_calibrated_and_beat_the_crisp_answer(tmp_path, scenes):
    got = _calibration(tmp_path, scenes)
    assert got["facts"] >= 2000 * scenes / 8 and got["doubtful"] >= 100, got
    assert got["ece"] <= 0.05 and got["ece_doubtful"] <= 0.1, got
    assert got["brier"] <= 0.85 * got["crisp"], got


UNCERTAIN = ("pmk: 1\nlab: ioc-lab\nobjects:\n"
             "  - {id: mugA, class: Cup, pose: {position: [0.40, 0.10, 0.05], sigma: [0.01, 0.01, 0.0], sigma_yaw: 0.1}}\n"
             "  - {id: mugB, class: Cup, pose: {position: [0.40, 0.19, 0.05], sigma: 0.01}}\n"
             "  - {id: mugF, class: Cup, pose: {position: [0.74, -0.3, 0.05], sigma: [0.02, 0.02, 0.0]}}\n")


@pytest.fixture
def uncertain(tmp_path) -> Run:
    return asserted(tmp_path, "u", UNCERTAIN)


def test_without_prob_every_answer_is_the_mean_poses(uncertain, tmp_path):
    plain = tmp_path / "plain.yaml"
    plain.write_text("pmk: 1\nlab: ioc-lab\nobjects:\n  - {id: mugA, class: Cup, pose: {position: [0.40, 0.10, 0.05]}}\n"
                     "  - {id: mugB, class: Cup, pose: {position: [0.40, 0.19, 0.05]}}\n"
                     "  - {id: mugF, class: Cup, pose: {position: [0.74, -0.3, 0.05]}}\n")
    certain = Run(tmp_path / "c.kb")
    assert certain("assert", str(plain)).exit_code == 0
    for args in (["query", "spatial"], ["reach", "mugF"], ["feasible", "mugA"], ["query", "placement", "mugA"]):
        assert uncertain.json(*args) == certain.json(*args), args


def test_reproducible_and_gated(uncertain):
    first = uncertain.json("query", "spatial", "--prob", "--subject", "mugB")
    assert first == uncertain.json("query", "spatial", "--prob", "--subject", "mugB")
    other = uncertain.json("query", "spatial", "--prob", "--subject", "mugB", "--seed", "7")
    assert {(f["relation"], f["object"]) for f in other} == {(f["relation"], f["object"]) for f in first}
    on = next(f["probability"] for f in first if f["relation"] == "on" and f["object"] == "mainTable")
    assert 0.6 < on < 0.78  # z noise of 1 cm against the 1 cm tolerance: P(|N(0, 1)| <= 1) = 0.68
    reach = uncertain.json("reach", "mugF", "--prob")
    assert 0.5 < reach["probability"]["yumi_right_arm"] < 0.9 and reach["arms"] == ["yumi_right_arm"]
    assert uncertain.json("reach", "mugF", "--prob", "--min-prob", "0.95")["arms"] == []
    assert uncertain.json("reach", "mugF", "--min-prob", "0.5")["arms"] == ["yumi_right_arm"]


@pytest.mark.parametrize("pose, field", [
    ("{position: [0.4, 0.1, 0.05], sigma: 2.0}", "pose.sigma"),
    ("{position: [0.4, 0.1, 0.05], sigma: [0.01, -0.01, 0]}", "pose.sigma"),
    ("{position: [0.4, 0.1, 0.05], sigma_yaw: 4.0}", "pose.sigma_yaw"),
    ("{position: [0.4, 0.1, 0.05], covariance: [1, 2, 3]}", "pose.covariance"),
    ("{position: [0.4, 0.1, 0.05], covariance: [" + ", ".join(["0.0001" if i == 1 else "0" for i in range(36)]) + "]}", "pose.covariance"),
    ("{position: [0.4, 0.1, 0.05], covariance: [" + ", ".join(["-0.0001" if i == 0 else "0" for i in range(36)]) + "]}", "pose.covariance"),
])
def test_bad_uncertainty_is_refused_with_object_and_field(tmp_path, pose, field):
    scene = tmp_path / "bad.yaml"
    scene.write_text(f"pmk: 1\nlab: ioc-lab\nobjects:\n  - {{id: mugA, class: Cup, pose: {pose}}}\n")
    result = Run(tmp_path / "b.kb")("assert", str(scene))
    assert result.exit_code == 2 and "object 'mugA'" in result.output and field in result.output, result.output
    assert not (tmp_path / "b.kb").exists()


DUMP = """header:
  stamp: {{sec: 1700000000, nanosec: 0}}
  frame_id: fixed_cam_optical_frame
detections:
- header:
    stamp: {{sec: 1700000000, nanosec: 0}}
    frame_id: fixed_cam_optical_frame
  results:
  - hypothesis: {{class_id: cup, score: 0.9}}
    pose:
      pose: {{position: {{x: 0.0, y: 0.0, z: 0.0}}, orientation: {{x: 0.0, y: 0.0, z: 0.0, w: 1.0}}}}
      covariance: [{cov}]
  bbox:
    center:
      position: {{x: 0.1, y: -0.5, z: 0.9}}
      orientation: {{x: 1.0, y: 0.0, z: 0.0, w: 0.0}}
    size: {{x: 0.08, y: 0.08, z: 0.1}}
  id: mug_7
"""


def test_a_detection3d_covariance_gives_the_scenes_numbers(tmp_path):
    """fixedCam looks down (180 degrees about x): the camera's y and z are the world's -y and -z,
    so a camera covariance with an x-y term has the opposite term in the world."""
    camera = [0.0] * 36
    camera[0], camera[7], camera[1], camera[6], camera[35] = 1e-4, 4e-4, 1e-4, 1e-4, 0.01
    (tmp_path / "dump.txt").write_text(DUMP.format(cov=", ".join(map(str, camera))))
    seen = Run(tmp_path / "seen.kb")
    assert seen("assert", str(tmp_path / "dump.txt"), "--lab", "ioc-lab").exit_code == 0
    mug = seen.json("query", "features", "mug_7")
    world = list(camera)
    for i in range(6):
        for j in range(6):
            sign = (-1 if i % 3 in (1, 2) else 1) * (-1 if j % 3 in (1, 2) else 1)
            world[6 * i + j] = sign * camera[6 * i + j]
    scene = {"pmk": 1, "lab": "ioc-lab", "objects": [{"id": "mug_7", "class": "Cup", "size": [0.08, 0.08, 0.1],
                                                      "pose": {"position": mug["position"], "orientation": mug["orientation"], "covariance": world}}]}
    (tmp_path / "same.json").write_text(json.dumps(scene))
    said = Run(tmp_path / "said.kb")
    assert said("assert", str(tmp_path / "same.json")).exit_code == 0
    ask = ["query", "spatial", "--prob", "--subject", "mug_7", "--min-prob", "0"]
    assert seen.json(*ask) == said.json(*ask) and seen.json(*ask)
    assert seen.json("reach", "mug_7", "--prob") == said.json("reach", "mug_7", "--prob")


def test_the_kb_keeps_the_uncertainty_through_export_and_import(uncertain, tmp_path):
    assert uncertain("kb", "export", "--out", str(tmp_path / "u.nq")).exit_code == 0
    copy = Run(tmp_path / "copy.kb")
    assert copy("kb", "import", str(tmp_path / "u.nq")).exit_code == 0
    ask = ["query", "spatial", "--prob", "--min-prob", "0"]
    assert copy.json(*ask) == uncertain.json(*ask)
    lab = uncertain("lab", "export")
    assert lab.exit_code == 0 and "covariance" not in lab.stdout and "sigma" not in lab.stdout  # a lab holds no perception


def test_the_server_answers_with_probabilities(uncertain):
    lines = [json.dumps({"id": 1, "query": "spatial", "args": {"subject": "mugB", "prob": True}}),
             json.dumps({"id": 2, "query": "reach", "args": {"object": "mugF", "min_prob": 0.9}})]
    answers = [json.loads(line) for line in uncertain("serve", input="\n".join(lines) + "\n").stdout.splitlines()]
    assert answers[0]["result"] == uncertain.json("query", "spatial", "--prob", "--subject", "mugB")
    assert answers[1]["result"]["arms"] == []


@pytest.fixture
def far_glass(tmp_path) -> Run:
    """The case study's wineglass 5 cm from the edge of the right arm's reach, 5 cm uncertain."""
    scene = tmp_path / "far.yaml"
    scene.write_text("pmk: 1\nlab: ioc-lab\nobjects:\n  - {id: wineglass01, pose: {position: [0.70, -0.3, 0.09], sigma: [0.05, 0.05, 0.0]}}\n"
                     "  - {id: can01, pose: {position: [0.40, -0.06, 0.175], sigma: [0.03, 0.03, 0.0]}}\n")
    run = Run(tmp_path / "far.kb")
    assert run("assert", str(scene)).exit_code == 0
    return run


def test_plans_and_problems_are_gated_at_min_prob(far_glass):
    assert far_glass("plan", "serve", "wineglass01", "--to", "PR5").exit_code == 0  # at the mean pose, reached
    gated = far_glass.json("plan", "serve", "wineglass01", "--to", "PR5", "--min-prob", "0.9")
    assert gated["plan"] == [] and any("with probability 0.8" in r and "below --min-prob 0.9" in r for r in gated["reasons"]), gated
    assert far_glass.json("plan", "serve", "wineglass01", "--to", "PR5", "--min-prob", "0.5")["plan"]
    strict = far_glass.json("pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5", "--min-prob", "0.9")
    loose = far_glass.json("pddl", "problem", "--task", "serve", "--object", "wineglass01", "--to", "PR5")
    gone = {tuple(f) for f in loose["init"]} - {tuple(f) for f in strict["init"]}
    assert gone == {("reaches", "yumi_right_arm", "start-wineglass01")} or all(f[0] == "reaches" for f in gone), gone
    assert far_glass("plan", "--goal", "x.yaml", "--min-prob", "0.9").exit_code == 2  # a goal's plan is not gated (yet): said


def test_feasible_and_placement_with_probabilities(far_glass):
    pick = far_glass.json("feasible", "wineglass01", "--action", "pick", "--prob")["actions"][0]
    assert 0.75 < pick["probability"]["yumi_right_arm"] < 0.92 and pick["arms"] == ["yumi_right_arm"]
    assert far_glass("feasible", "wineglass01", "--action", "pick", "--min-prob", "0.95").exit_code == 1
    assert far_glass("feasible", "wineglass01", "--action", "pick").exit_code == 0
    regions = {r["region"]: r for r in far_glass.json("query", "placement", "wineglass01", "--prob")["regions"]}
    assert 0.05 < regions["PR3"]["probability_free"] < 0.5 and regions["PR5"]["probability_free"] == 1.0  # can01 may stand on PR3
    assert far_glass.json("query", "placement", "wineglass01")["regions"][1]["free"] is False  # at the mean it does


@pytest.mark.long_on("virtuoso")
def test_a_server_kb_keeps_the_uncertainty_and_answers_alike(url, tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(UNCERTAIN)
    file_kb = Run(tmp_path / "f.kb")
    runner = CliRunner()

    def on_server(*args):
        result = runner.invoke(app, [*args, "--json", "--kb", url], catch_exceptions=False)
        assert result.exit_code in (0, 1), result.output
        return json.loads(result.stdout)

    assert file_kb("assert", str(scene)).exit_code == 0
    on_server("assert", str(scene))
    for ask in (["query", "spatial", "--prob", "--min-prob", "0"], ["reach", "mugF", "--prob"], ["feasible", "mugA", "--prob"]):
        assert on_server(*ask) == file_kb.json(*ask), ask
