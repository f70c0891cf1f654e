"""Issue 18, `pmk show`: both case studies drawn as SVG and PNG, the drawing checked against
the knowledge base (every box where the KB puts it, under one transform per view), the ids,
the legend, the plan's numbered steps, and that moving one object changes only its element."""

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from conftest import PMK, SCENES  # noqa: E402

SVG = "{http://www.w3.org/2000/svg}"


def text(element: ET.Element) -> str:
    return " ".join("".join(element.itertext()).split())


def elements(svg: bytes | str) -> dict[str, ET.Element]:
    root = ET.fromstring(svg)
    return {e.get("id"): e for e in root.iter() if e.get("id")}


def path_centre(element: ET.Element) -> tuple[float, float]:
    """The centre of the bounding box of a drawn outline (a box's projection is symmetric
    about its centre, so this is where its centre was drawn)."""
    d = next(e for e in element.iter(f"{SVG}path")).get("d")
    nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", d)]
    us, vs = nums[0::2], nums[1::2]
    return (min(us) + max(us)) / 2, (min(vs) + max(vs)) / 2


def fit(pairs: list[tuple[float, float]]) -> tuple[float, float, float]:
    """Least squares svg = a * world + b; returns (a, b, worst residual)."""
    n = len(pairs)
    mx, my = sum(w for w, _ in pairs) / n, sum(s for _, s in pairs) / n
    a = sum((w - mx) * (s - my) for w, s in pairs) / sum((w - mx) ** 2 for w, _ in pairs)
    b = my - a * mx
    return a, b, max(abs(a * w + b - s) for w, s in pairs)


@pytest.fixture(params=["serve-wineglass", "serve-coffee"])
def case(request, run):
    run("assert", str(SCENES / f"{request.param}.yaml"))
    return run


@pytest.mark.parametrize("view, axes", [("top", (1, 0)), ("side", (0, 2)), ("front", (1, 2))])
def test_every_box_is_drawn_where_the_kb_puts_it(case, tmp_path, view, axes):
    out = tmp_path / "scene.svg"
    done = case("show", "--view", view, "--out", str(out), "--json")
    assert done.exit_code == 0, done.stderr
    drawn = elements(out.read_bytes())
    objects = case.json("list", "objects")
    assert len(objects) >= 6
    horizontal = fit([(o["position"][axes[0]], path_centre(drawn[o["id"]])[0]) for o in objects])
    vertical = fit([(o["position"][axes[1]], path_centre(drawn[o["id"]])[1]) for o in objects])
    assert horizontal[2] < 0.5 and vertical[2] < 0.5  # one transform for all, to half a pixel
    assert abs(abs(horizontal[0]) - abs(vertical[0])) < 0.01 * abs(vertical[0])  # equal scales
    assert vertical[0] < 0  # up the page is +x (top) or +z
    assert (horizontal[0] < 0) == (view != "side")  # y to the robot's left is drawn to the left


def test_ids_and_legend(case, tmp_path):
    out = tmp_path / "scene.svg"
    data = json.loads(case("show", "--out", str(out), "--json").stdout)
    drawn = elements(out.read_bytes())
    names = {o["id"] for o in case.json("list", "objects")} | {r["id"] for r in case.json("list", "regions")}
    names |= {"left", "middle", "right", "fixedCam", "yumi"}  # areas, the fixed sensor, the robot's base
    assert names <= set(drawn) and names <= set(data["elements"])
    assert "attachedCam" not in drawn  # it moves with its arm: no fixed place to draw
    legend = text(drawn["legend"])
    for entry in ("furniture", "object", "free placement region", "occupied region (by what)", "reach of yumi_left_arm",
                  "reach of yumi_right_arm", "fixed sensor (range)", "robot base"):
        assert entry in legend
    occupied = {r["region"]: r for r in case.json("query", "placement", "wineglass01")["regions"]}
    for region, info in occupied.items():  # occupancy drawn as `pmk query placement` answers it
        label = text(drawn[f"{region}.label"])
        assert (("(" in label) == bool(info["occupied_by"])) and all(o in label for o in info["occupied_by"])


def test_the_plan_numbered_as_pmk_plan_answers(run, tmp_path):
    run("assert", str(SCENES / "serve-wineglass.yaml"))
    out = tmp_path / "plan.svg"
    done = run("show", "--plan", "serve", "wineglass01", "--to", "PR5", "--out", str(out), "--json")
    assert done.exit_code == 0, done.stderr
    steps = run.json("plan", "serve", "wineglass01", "--to", "PR5")["plan"]
    drawn = elements(out.read_bytes())
    for k, step in enumerate(steps, 1):
        label = text(drawn[f"step{k}.label"])
        assert label.startswith(f"{k} {step['action']} {step['object']}") and f"({step['arm']})" in label
        assert text(drawn[f"step{k}.number"]) == str(k)
    assert "2 push can01 PR3 -> PR4 (yumi_left_arm)" in [text(drawn[f"step{k}.label"]) for k in range(1, 6)]
    assert json.loads(done.stdout)["plan"] == steps


def test_no_plan_still_draws_and_exits_1(run, tmp_path):
    run("assert", str(SCENES / "serve-wineglass.yaml"))
    out = tmp_path / "plan.svg"
    done = run("show", "--plan", "serve", "wineglass01", "--to", "PR2", "--out", str(out))
    assert done.exit_code == 1 and out.exists() and "no plan" in done.stderr


def test_moving_an_object_changes_only_its_element(run, tmp_path):
    run("assert", str(SCENES / "serve-wineglass.yaml"))
    first, second = tmp_path / "a.svg", tmp_path / "b.svg"
    run("show", "--out", str(first))
    moved = tmp_path / "moved.yaml"
    moved.write_text("pmk: 1\nobjects:\n  - id: wineglass01\n    pose:\n      position: [0.41, -0.34, 0.11]\n")
    assert run("assert", str(moved)).exit_code == 0
    run("show", "--out", str(second))
    before, after = elements(first.read_bytes()), elements(second.read_bytes())
    assert before.keys() == after.keys()
    changed = {i for i in before if ET.tostring(before[i]) != ET.tostring(after[i])}
    # a container (the figure, the axes) differs when something it holds does: keep the innermost
    innermost = {i for i in changed if not any(j != i and any(e.get("id") == j for e in after[i].iter()) for j in changed)}
    assert innermost == {"wineglass01", "wineglass01.label"}


def test_png_and_pdf(case, tmp_path):
    png, pdf = tmp_path / "scene.png", tmp_path / "scene.pdf"
    assert case("show", "--view", "front", "--out", str(png)).exit_code == 0
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert 900 < width < 1400 and 400 < height < 1100  # 10 in at 110 dpi, trimmed to what is drawn
    assert case("show", "--out", str(pdf)).exit_code == 0 and pdf.read_bytes()[:5] == b"%PDF-"


def test_bad_requests_exit_2(run, tmp_path):
    run("assert", str(SCENES / "serve-wineglass.yaml"))
    for args, says in ((["--out", str(tmp_path / "x.gif")], ".svg, .png and .pdf"),
                       (["--out", str(tmp_path / "x.svg"), "--plan", "serve", "wineglass01"], "go together"),
                       (["--out", str(tmp_path / "x.svg"), "--object", "wineglas01"], "did you mean wineglass01?"),
                       (["--out", str(tmp_path / "no" / "such" / "dir.svg")], "cannot write")):
        done = run("show", *args)
        assert done.exit_code == 2 and says in done.stderr, (args, done.stderr)


def test_without_the_extra_the_message_says_how_to_get_it(kb, tmp_path):
    blocked = tmp_path / "blocked" / "matplotlib"
    blocked.mkdir(parents=True)
    (blocked / "__init__.py").write_text("raise ImportError('matplotlib is not installed here')\n")
    env = {**os.environ, "PYTHONPATH": str(blocked.parent)}
    subprocess.run([PMK, "assert", str(SCENES / "serve-wineglass.yaml"), "--kb", str(kb)], env=env, check=True, capture_output=True)
    done = subprocess.run([PMK, "show", "--out", str(tmp_path / "x.svg"), "--kb", str(kb)], env=env, capture_output=True, text=True)
    assert done.returncode == 2 and 'pip install "pmk-cli[show]"' in done.stderr and 'pip install ".[show]"' in done.stderr and "Traceback" not in done.stderr


def test_a_robot_from_an_ontology_file_is_drawn(run, tmp_path):
    """The TIAGo of examples/tiago.ttl: its base and its arm's areas, no code change."""
    examples = Path(__file__).resolve().parents[1] / "examples"
    run("assert", str(SCENES / "serve-wineglass.yaml"), "--ontology", str(examples / "tiago.ttl"))
    out = tmp_path / "two.svg"
    assert run("show", "--out", str(out)).exit_code == 0
    drawn = elements(out.read_bytes())
    assert {"yumi", "tiago"} <= set(drawn)
    assert "servingSide" in drawn  # tiago_arm's reachability area, from the file
    assert "tiago_arm" in text(drawn["servingSide.label"])


def test_the_server_answers_show(run, tmp_path):
    from pmk_cli.service.server import Server

    run("assert", str(SCENES / "serve-wineglass.yaml"))
    server = Server(str(run.kb))
    try:
        answer = server.handle(json.dumps({"id": 1, "query": "show", "args": {"plan": {"task": "serve", "object": "wineglass01", "to": "PR5"}}}))
    finally:
        server.close()
    drawn = elements(answer["result"]["svg"])
    assert "step5.label" in drawn and "wineglass01" in drawn and answer["answer"] is True


def test_the_readme_pictures_script(tmp_path):
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, str(root / "docs" / "make_pictures.py"), str(tmp_path)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    made = sorted(p.name for p in tmp_path.glob("*.png"))
    assert made == sorted(p.name for p in (root / "docs" / "pictures").glob("*.png")) and len(made) == 3
    assert all((tmp_path / m).read_bytes()[:4] == b"\x89PNG" for m in made)
