"""Scale benchmarks (not tests), issue "performance at scale": each figure beside its baseline.

    python bench/scale.py            # 1,000 and 10,000 objects
    python bench/scale.py --big      # and 100,000 (minutes; several GB)

The scenes are a warehouse floor at constant density (tables 2 m apart, 8 objects on each), so
a bigger scene is a bigger floor, not a more crowded table. Directional relations have no
distance limit (relations.md), so their number grows faster than N there: both the time's and
the facts' growth exponents are printed.
"""

import json
import math
import os
import random
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PMK = [sys.executable, "-m", "pmk_cli"]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab


def warehouse(n: int, seed: int = 1) -> dict:
    rng = random.Random(seed)
    tables = max(1, math.ceil(n / 8))
    side = math.ceil(math.sqrt(tables))
    objs = [{"id": f"t{t}", "class": "Table", "pose": {"position": [(t % side) * 2.0, (t // side) * 2.0, 0.375]},
             "size": [1.2, 0.8, 0.75]} for t in range(tables)]
    kinds = [("Wineglass", 0.18), ("Can", 0.15), ("Cup", 0.10), ("Box", 0.12)]
    for i in range(n):
        t, k = i % tables, i // tables
        cls, h = rng.choice(kinds)
        objs.append({"id": f"o{i}", "class": cls, "pose": {"position": [
            round((t % side) * 2.0 - 0.45 + (k % 4) * 0.3, 3), round((t // side) * 2.0 - 0.2 + (k // 4 % 2) * 0.4, 3),
            round(0.75 + h / 2, 3)]}})
    return {"pmk": 1, "objects": objs}


def run(args, **kw):
    """Wall time and peak memory (max RSS, MB) of one pmk process."""
    start = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run(PMK + args, check=True, stdout=subprocess.DEVNULL, env=ENV, **kw)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return time.perf_counter() - start, max(peak, before) / 1024


def relations_time(n: int, max_distance: float | None = None) -> tuple[float, int]:
    from pmk_cli.situation.relations import Box, relation_pairs

    doc = warehouse(n)
    sizes = {"Wineglass": (0.07, 0.07, 0.18), "Can": (0.10, 0.10, 0.15), "Cup": (0.08, 0.08, 0.10), "Box": (0.20, 0.20, 0.12)}
    boxes = [Box(o["id"], tuple(o["pose"]["position"]), tuple(o.get("size") or sizes[o["class"]]), (0.0, 0.0, 0.0, 1.0))
             for o in doc["objects"]]
    best, facts = math.inf, 0
    for _ in range(5 if n <= 10000 else 1):  # best of 5: a 1,000-object figure is milliseconds
        start = time.perf_counter()
        pairs = relation_pairs(boxes, max_distance=max_distance)
        best = min(best, time.perf_counter() - start)
        facts = sum(len(i) for i, _ in pairs.values())
    return best, facts


def main():
    sizes = [1000, 10000] + ([100000] if "--big" in sys.argv else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        template = tmp / "t.kb"
        subprocess.run(PMK + ["kb", "init", "--kb", str(template)], check=True, stdout=subprocess.DEVNULL, env=ENV)
        rel, near = {}, {}
        for n in sizes:
            rel[n] = relations_time(n)
            near[n] = relations_time(n, 1.0)
            scene = tmp / f"w{n}.json"
            scene.write_text(json.dumps(warehouse(n)))
            kb = tmp / f"w{n}.kb"
            kb.write_bytes(template.read_bytes())
            secs, mb = run(["assert", str(scene), "--kb", str(kb)])
            rows.append((f"assert {n:,} objects (+{math.ceil(n / 8):,} tables)", f"{secs:.2f} s", f"peak {mb:,.0f} MB",
                         f"{rel[n][1]:,} facts, KB {kb.stat().st_size / 1e6:,.0f} MB"))
            moved = tmp / f"moved{n}.json"
            doc = warehouse(n)
            few = [o for o in doc["objects"] if o["id"].startswith("o")][:10]
            for o in few:
                o["pose"]["position"][0] += 0.05
            moved.write_text(json.dumps({"pmk": 1, "objects": few}))
            again, _ = run(["assert", str(moved), "--kb", str(kb)])
            rows.append((f"re-assert 10 moved of {n:,}", f"{again:.2f} s", f"{again / secs:.2f} of the first assert", ""))
            query, _ = run(["query", "spatial", "--subject", "o5", "--json", "--kb", str(kb)])
            rows.append((f"query spatial --subject o5 ({n:,})", f"{query * 1000:.0f} ms", "", ""))
        for n in sizes:
            rows.append((f"relations of {n:,} objects (in-process)", f"{rel[n][0]:.3f} s", f"{rel[n][1]:,} facts", ""))
        if 10000 in rel:
            t_exp = math.log(rel[10000][0] / rel[1000][0]) / math.log(10)
            f_exp = math.log(rel[10000][1] / rel[1000][1]) / math.log(10)
            rows.append(("growth 1,000 -> 10,000", f"time N^{t_exp:.2f}", f"facts N^{f_exp:.2f}", "goal: time <= N^1.3, <= 2 s"))
            for n in sizes:
                rows.append((f"relations of {n:,}, --max-distance 1 m", f"{near[n][0]:.3f} s", f"{near[n][1]:,} facts", ""))
            t_exp = math.log(near[10000][0] / near[1000][0]) / math.log(10)
            f_exp = math.log(near[10000][1] / near[1000][1]) / math.log(10)
            rows.append(("growth with the 1 m limit", f"time N^{t_exp:.2f}", f"facts N^{f_exp:.2f}", "`pmk assert --max-distance 1` stores these"))
    width = max(len(r[0]) for r in rows)
    for r in rows:
        print(f"{r[0]:{width}}  {r[1]:>12}  {r[2]:24}  {r[3]}")


if __name__ == "__main__":
    main()
