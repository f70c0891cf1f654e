"""Benchmarks (not tests): each figure against its baseline, run side by side, ratios of medians.

    python bench/run.py            # read path + 1,000-object assert vs owlrl (slow: owlrl ~1 min)
    python bench/run.py --quick    # skip the owlrl baseline
"""

import json
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PMK = [sys.executable, "-m", "pmk_cli"]
ROOT = Path(__file__).resolve().parents[1]


def timed(cmd, n=1, **kw):
    out = []
    for _ in range(n):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, **kw)
        out.append(time.perf_counter() - start)
    return out


def alternate(a, b, n):
    ta, tb = [], []
    for _ in range(n):
        ta += timed(a)
        tb += timed(b)
    return statistics.median(ta), statistics.median(tb)


def scene(n, seed=1):
    rng = random.Random(seed)
    objs = [{"id": f"o{i}", "class": rng.choice(["Wineglass", "Can", "Cup", "Box"]),
             "pose": {"position": [round(rng.uniform(0.2, 0.7), 3), round(rng.uniform(-0.7, 0.7), 3), round(rng.uniform(0, 0.3), 3)]}}
            for i in range(n)]
    return json.dumps({"pmk": 1, "objects": objs})


def main():
    quick = "--quick" in sys.argv
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        kb = tmp / "cs.kb"
        subprocess.run(PMK + ["assert", str(ROOT / "scenes/serve-wineglass.yaml"), "--kb", str(kb)], check=True, stdout=subprocess.DEVNULL)
        a, b = alternate(PMK + ["query", "spatial", "--json", "--kb", str(kb)], [sys.executable, "-c", "import rdflib, numpy"], 15)
        rows.append(("query spatial --json (serve-wineglass)", a, "python -c 'import rdflib, numpy'", b, "<= 0.75"))
        template = tmp / "t.kb"
        subprocess.run(PMK + ["kb", "init", "--kb", str(template)], check=True, stdout=subprocess.DEVNULL)
        big = tmp / "big.json"
        big.write_text(scene(1000))
        incr = []
        for i in range(3):
            k = tmp / f"i{i}.kb"
            shutil.copy(template, k)
            incr += timed(PMK + ["assert", str(big), "--kb", str(k)])
        if not quick:
            k = tmp / "owl.kb"
            shutil.copy(template, k)
            full = timed(PMK + ["assert", str(big), "--kb", str(k), "--reasoner", "owlrl"])
            rows.append(("assert 1,000 objects (incremental)", statistics.median(incr), "owlrl full closure, same input", full[0], ">= 50x faster"))
        else:
            rows.append(("assert 1,000 objects (incremental)", statistics.median(incr), "(owlrl skipped)", float("nan"), ""))
    print(f"{'measure':42} {'pmk':>9} {'baseline':>9} {'ratio':>7}  goal    baseline command")
    for name, a, base, b, goal in rows:
        print(f"{name:42} {a*1000:8.0f}ms {b*1000:8.0f}ms {a/b:7.3f}  {goal:7} {base}")


if __name__ == "__main__":
    main()
