"""Goal planning benchmarks (not tests): `pmk plan --goal` on generated tidy-ups of the example
tidy lab (examples/tidy-lab.yaml), on pairs of tests/data/tidy-pairs, and what objects the goal
does not involve cost, side by side with the case study alone.

    python bench/goals.py            # 5-, 10-, 20-object goals, five tidy pairs, 1,000 bystanders
    python bench/goals.py --quick    # no 20-object rows, no 1,000-object KB

Rows: "tidy N" moves N mugs from the front half of the table to places on the back half;
"cycle N" sends each mug to the next one's place (one waits on a free spot first); "laid on
its side" also turns each mug (a turn about its grasp's axis). Times are the search ("seconds"
in the JSON) and the whole command (wall), medians of 3.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PMK = [sys.executable, "-m", "pmk_cli"]
ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "PMK_LAB")}
XS, FRONT, BACK = [0.25, 0.37, 0.49, 0.61, 0.73], [-0.70, -0.58, -0.46, -0.34], [0.10, 0.22, 0.34, 0.46]


def pmk(args: list[str], env=ENV) -> subprocess.CompletedProcess:
    return subprocess.run(PMK + args, capture_output=True, text=True, env=env)


def timed(args: list[str], env=ENV) -> tuple[float, float, int]:
    """(planner seconds, wall seconds, steps), medians of 3."""
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        out = pmk(args + ["--json"], env)
        wall = time.perf_counter() - start
        if out.returncode != 0:
            raise SystemExit(f"pmk {' '.join(args)}: exit {out.returncode}: {out.stderr.strip() or out.stdout[:300]}")
        data = json.loads(out.stdout)
        runs.append((data["seconds"], wall, len(data["plan"])))
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs), runs[0][2]


def tidy_kb(tmp: Path, n: int) -> Path:
    objs = [{"id": f"m{k}", "class": "Mug", "pose": {"position": [XS[k % 5], FRONT[k // 5], 0.05]}} for k in range(n)]
    scene = tmp / f"scene{n}.json"
    scene.write_text(json.dumps({"pmk": 1, "lab": str(ROOT / "examples" / "tidy-lab.yaml"), "objects": objs}))
    kb = tmp / f"tidy{n}.kb"
    out = pmk(["assert", str(scene), "--kb", str(kb)])
    assert out.returncode == 0, out.stderr
    return kb


def goal_file(tmp: Path, name: str, items: list[dict]) -> Path:
    path = tmp / f"{name}.json"
    path.write_text(json.dumps({"pmk-goal": 1, "goal": items}))
    return path


def goal_rows(tmp: Path, sizes: list[int]) -> list[tuple[str, float, float, int]]:
    rows = []
    for n in sizes:
        kb = tidy_kb(tmp, n)
        start = [[XS[k % 5], FRONT[k // 5], 0.05] for k in range(n)]
        tidy = goal_file(tmp, f"tidy{n}", [{"object": f"m{k}", "position": [XS[k % 5], BACK[k // 5], 0.05]} for k in range(n)])
        cycle = goal_file(tmp, f"cycle{n}", [{"object": f"m{k}", "position": start[(k + 1) % n]} for k in range(n)])
        # each mug laid on its side at its place: a turn about the grasp's axis (mugs are 0.08 x 0.08 x 0.10)
        turned = goal_file(tmp, f"turned{n}", [{"object": f"m{k}", "position": [XS[k % 5], BACK[k // 5], 0.04],
                                                "rpy": [1.5708, 0, 0]} for k in range(n)])
        rows.append((f"tidy {n}", *timed(["plan", "--goal", str(tidy), "--kb", str(kb)])))
        rows.append((f"cycle {n}", *timed(["plan", "--goal", str(cycle), "--kb", str(kb)])))
        rows.append((f"tidy {n}, each laid on its side", *timed(["plan", "--goal", str(turned), "--kb", str(kb)])))
    return rows


def pair_rows(tmp: Path) -> list[tuple[str, float, float, int]]:
    """tests/data/tidy-pairs: 44 initial -> target pairs of household objects (1 to 12 items)."""
    pairs = ROOT / "tests" / "data" / "tidy-pairs" / "pairs"
    rows = []
    for name in ("p05_shampoo_stand", "p24_books_holder", "p34_bowl_in_plate_footprint", "p43_goal10", "p44_goal12"):
        kb = tmp / f"{name}.kb"
        assert pmk(["assert", str(pairs / name / "initial.yaml"), "--kb", str(kb)]).returncode == 0
        rows.append((name, *timed(["plan", "--goal", str(pairs / name / "target.yaml"), "--kb", str(kb)])))
    return rows


def beside_rows(tmp: Path) -> list[tuple[str, float, float, int]]:
    """The case study's task and its goal, alone and beside 1,000 objects on other tables."""
    env = {**ENV, "PMK_LAB": "ioc-lab"}
    small, big = tmp / "case.kb", tmp / "case1000.kb"
    for kb in (small, big):
        assert pmk(["assert", str(ROOT / "scenes" / "serve-wineglass.yaml"), "--kb", str(kb)], env).returncode == 0
    extra = tmp / "extra.json"
    extra.write_text(json.dumps({"pmk": 1, "objects": [{"id": f"o{i}", "class": "Cup", "pose": {
        "position": [3.0 + 0.15 * (i % 40), -2.0 + 0.15 * (i // 40), 0.05]}} for i in range(1000)]}))
    assert pmk(["assert", str(extra), "--kb", str(big)], env).returncode == 0
    region = goal_file(tmp, "region", [{"object": "wineglass01", "region": "PR5"}])
    rows = []
    for name, args in (("plan serve wineglass01 --to PR5", ["plan", "serve", "wineglass01", "--to", "PR5"]),
                       ("plan --goal {wineglass01 in PR5}", ["plan", "--goal", str(region)])):
        for label, kb in (("case study", small), ("+1,000 objects", big)):
            rows.append((f"{name}, {label}", *timed(args + ["--kb", str(kb)], env)))
    return rows


def main() -> None:
    quick = "--quick" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        rows = goal_rows(Path(tmp), [5, 10] if quick else [5, 10, 20]) + pair_rows(Path(tmp))
        beside = [] if quick else beside_rows(Path(tmp))
    print(f"{'goal':44} {'search s':>10} {'wall s':>8} {'steps':>6}")
    for name, secs, wall, steps in rows:
        print(f"{name:44} {secs:10.3f} {wall:8.2f} {steps:6d}")
    if beside:
        print()
        print(f"{'beside 1,000 other objects':44} {'planner s':>10} {'wall s':>8} {'ratio':>6}")
        for k in range(0, len(beside), 2):
            (name, _, alone, _), (name2, secs, wall, _) = beside[k], beside[k + 1]
            print(f"{beside[k][0]:44} {beside[k][1]:10.3f} {alone:8.2f}")
            print(f"{name2:44} {secs:10.3f} {wall:8.2f} {wall / alone:5.2f}x  (goal <= 2x)")


if __name__ == "__main__":
    main()
