"""Reach maps from real URDFs (example-robot-data, in the test extra): build time and memory for
a 7-joint and a 6-joint arm, query time, and agreement with an independent check: for random
points, a numerical inverse-kinematics solve of the same chain (damped least squares with the
analytic Jacobian, restarts from random configurations, joint limits kept) against the map.

    python bench/reach_map.py            # Panda (7 joints), UR5 (6), xArm7 (7); 1,000 points each
    python bench/reach_map.py --quick    # 200 points, fewer restarts

Each build runs in a fresh process (its time and peak memory are the process's); the cache is
a temporary folder, so nothing is kept from an earlier run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ARMS = [("Panda", "panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp"),
        ("UR5", "ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
        ("xArm7", "xarm_description/urdf/xarm7.urdf", "link_base", "link_eef")]


def robots() -> Path:
    import site

    for root in site.getsitepackages():
        found = Path(root) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if found.is_dir():
            return found
    sys.exit("example-robot-data is not installed: pip install example-robot-data (the test extra has it)")


BUILD = """
import json, resource, sys, time
import numpy as np
from pmk_cli.kinematics.urdf import parse
from pmk_cli.kinematics.reachmap import build
path, base, tip = sys.argv[1:4]
data = open(path, "rb").read()
start = time.perf_counter()
m = build(parse(path, data), base, tip, np.eye(4))
seconds = time.perf_counter() - start
print(json.dumps({"seconds": seconds, "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "voxels": m.count(), "map": m.to_json()}))
"""


def ik_reachable(chain, targets, restarts: int, iterations: int, seed: int = 7) -> np.ndarray:
    """Whether some configuration within the limits puts the tip within 2 mm of each target."""
    from pmk_cli.kinematics.urdf import forward, limits, moving

    lo, hi = limits(chain)
    rng = np.random.default_rng(seed)
    kinds = [j.type for j in moving(chain)]
    found = np.zeros(len(targets), dtype=bool)
    for _ in range(restarts):
        todo = np.flatnonzero(~found)
        if not len(todo):
            break
        goal = targets[todo]
        q = rng.uniform(lo, hi, size=(len(todo), len(lo)))
        for _ in range(iterations):
            tip, axes, origins = forward(chain, q, None, frames=True)
            err = goal - tip
            jac = np.where(np.array(kinds)[None, :, None] == "prismatic", axes, np.cross(axes, tip[:, None, :] - origins))  # (n, dof, 3)
            jac = np.transpose(jac, (0, 2, 1))  # (n, 3, dof)
            damp = 0.05 ** 2 * np.eye(3)
            step = np.einsum("nij,nj->ni", np.transpose(jac, (0, 2, 1)), np.linalg.solve(jac @ np.transpose(jac, (0, 2, 1)) + damp, err[..., None])[..., 0])
            q = np.clip(q + np.clip(step, -0.3, 0.3), lo, hi)
        tip = forward(chain, q, None)
        found[todo[np.linalg.norm(goal - tip, axis=1) < 0.002]] = True
    return found


def near_boundary(m, point) -> bool:
    """Whether the point's voxel has a neighbour (26-neighbourhood) of the other state."""
    r = m.resolution
    inside = m.contains(point)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                if m.contains((point[0] + dx * r, point[1] + dy * r, point[2] + dz * r)) != inside:
                    return True
    return False


def cli_ratio(root: Path, cache: Path, n: int = 15) -> str:
    """`pmk reach` on a KB whose arm has a reach map (the Panda's) against the case study's
    box areas, alternated, medians of whole processes."""
    import statistics

    pmk = [str(Path(sys.executable).with_name("pmk"))]
    env = {**os.environ, "XDG_CACHE_HOME": str(cache), "PMK_PACKAGE_PATH": str(root.parents[1])}
    work = cache / "cli"
    work.mkdir()
    lab = work / "lab.yaml"
    lab.write_text("pmk-lab: 1\nlab: cell\nrobots:\n  panda:\n    arms:\n      arm:\n"
                   "        urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf\n"
                   "        base_link: panda_link0\n        tip_link: panda_hand_tcp\n        payload: 3.0\n"
                   "objects:\n  jar: {class: MovableObject, pose: {position: [0.5, 0.1, 0.06]}, size: [0.07, 0.07, 0.12]}\n")
    root_dir = Path(__file__).resolve().parents[1]
    subprocess.run(pmk + ["assert", "--lab", str(lab), "--kb", str(work / "urdf.kb")], check=True, env=env, stdout=subprocess.DEVNULL)
    subprocess.run(pmk + ["assert", str(root_dir / "scenes/serve-wineglass.yaml"), "--kb", str(work / "box.kb")], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    a, b = [], []
    for _ in range(n):
        for args, out in (([*pmk, "reach", "jar", "--kb", str(work / "urdf.kb"), "--json"], a),
                          ([*pmk, "reach", "wineglass01", "--kb", str(work / "box.kb"), "--json"], b)):
            start = time.perf_counter()
            subprocess.run(args, check=True, env=env, stdout=subprocess.DEVNULL)
            out.append(time.perf_counter() - start)
    ma, mb = statistics.median(a), statistics.median(b)
    return f"pmk reach, URDF arm {ma * 1000:.0f} ms, box areas {mb * 1000:.0f} ms: ratio {ma / mb:.2f} (goal <= 1.2)"


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    n, restarts, iterations = (200, 6, 120) if args.quick else (1000, 12, 200)
    from pmk_cli.kinematics.reachmap import ReachMap
    from pmk_cli.kinematics.urdf import parse

    root = robots()
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "XDG_CACHE_HOME": cache}
        for label, rel, base, tip in ARMS:
            path = root / rel
            done = subprocess.run([sys.executable, "-c", BUILD, str(path), base, tip], capture_output=True, text=True, env=env, check=True)
            built = json.loads(done.stdout)
            m = ReachMap.from_json(built["map"])
            chain = parse(str(path), path.read_bytes()).chain(base, tip)
            rng = np.random.default_rng(11)
            lo = np.array(m.origin) + 0.5
            hi = np.array(m.origin) + np.array(m.shape) * m.resolution - 0.5
            points = rng.uniform(lo, hi, size=(n, 3))
            start = time.perf_counter()
            answers = np.array([m.contains(p) for p in points])
            per_query = (time.perf_counter() - start) / n
            start = time.perf_counter()
            truth = ik_reachable(chain, points, restarts, iterations)
            ik_seconds = time.perf_counter() - start
            wrong = np.flatnonzero(answers != truth)
            boundary = sum(near_boundary(m, points[k]) for k in wrong)
            rows.append({"arm": label, "joints": len([j for j in chain if j.type != "fixed"]), "build_s": round(built["seconds"], 2),
                         "peak_mb": round(built["peak_mb"]), "voxels": built["voxels"], "map_kb": round(len(built["map"]) / 1024, 1),
                         "query_us": round(per_query * 1e6, 1), "points": n, "reachable_by_ik": int(truth.sum()),
                         "agree": round(1 - len(wrong) / n, 4), "disagree": len(wrong), "within_one_voxel_of_boundary": int(boundary),
                         "map_says_yes_ik_no": int(np.sum(answers & ~truth)), "ik_seconds": round(ik_seconds, 1)})
            print(json.dumps(rows[-1]), flush=True)
        print(cli_ratio(root, Path(cache)), flush=True)
    print()
    print("| arm | joints | build | peak memory | map | query | points (IK-reachable) | agreement | disagreements within one voxel of the boundary |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['arm']} | {r['joints']} | {r['build_s']} s | {r['peak_mb']} MB | {r['voxels']:,} voxels, {r['map_kb']} KB | "
              f"{r['query_us']} us | {r['points']} ({r['reachable_by_ik']}) | {r['agree'] * 100:.1f}% | "
              f"{r['within_one_voxel_of_boundary']} of {r['disagree']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
