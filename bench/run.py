"""Benchmarks (not tests): each figure against its baseline, run side by side, ratios of medians.

    python bench/run.py            # read path, and 1,000-object asserts vs owlrl (slow: owlrl ~1 min)
    python bench/run.py --quick    # skip the owlrl baselines

The read path's ratio is pmk / baseline (lower is better); the asserts' is baseline / pmk, how
many times faster pmk is. The second assert row loads the IEEE 1872 OWL files from
../shared/data beside pmk's own ontology, when they are there.
"""

import json
import os
import random
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PMK = [sys.executable, "-m", "pmk_cli"]
ROOT = Path(__file__).resolve().parents[1]


def timed(cmd, n=1, cpu=None, **kw):
    """Whole-process wall time of each of n runs; ``cpu`` (a list) collects their CPU time
    (user + system), which a busy shared machine disturbs less than the wall clock."""
    out = []
    for _ in range(n):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, **kw)
        out.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if cpu is not None:
            cpu.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    return out


def alternate(a, b, n):
    ta, tb = [], []
    for _ in range(n):
        ta += timed(a, env=ENV)
        tb += timed(b, env=ENV)
    return statistics.median(ta), statistics.median(tb)


def scene(n, seed=1):
    rng = random.Random(seed)
    objs = [{"id": f"o{i}", "class": rng.choice(["Wineglass", "Can", "Cup", "Box"]),
             "pose": {"position": [round(rng.uniform(0.2, 0.7), 3), round(rng.uniform(-0.7, 0.7), 3), round(rng.uniform(0, 0.3), 3)]}}
            for i in range(n)]
    return json.dumps({"pmk": 1, "objects": objs})


IEEE = ROOT.parent / "shared" / "data" / "ieee1872-owl"
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}  # time cached bytecode, as installed
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab


def assert_row(tmp, label, ontology_args, quick):
    """pmk assert of the 1,000-object scene (median of 7: single runs vary by up to 2x on a
    shared machine) against one owlrl closure of the same input."""
    template = tmp / f"{label}.kb"
    subprocess.run(PMK + ["kb", "init", "--kb", str(template)] + ontology_args, check=True, stdout=subprocess.DEVNULL, env=ENV)
    big = tmp / "big.json"
    big.write_text(scene(1000))
    runs, cpu = [], []
    for i in range(8):  # the first run writes bytecode caches; it is not counted
        k = tmp / f"{label}{i}.kb"
        shutil.copy(template, k)
        runs += timed(PMK + ["assert", str(big), "--kb", str(k)], cpu=cpu, env=ENV)
    pmk, pmk_cpu = statistics.median(runs[1:]), statistics.median(cpu[1:])
    name = f"assert 1,000 objects ({label})"
    if quick:
        return [(name, pmk, "(owlrl skipped: --quick)", float("nan"), "")]
    base_cpu: list[float] = []
    base = timed([sys.executable, str(ROOT / "bench" / "owlrl_closure.py"), str(tmp / f"{label}1.kb")], cpu=base_cpu, env=ENV)[0]
    served = served_assert(tmp, template, big)
    return [(name, pmk, "owlrl closure of the same input", base, ">= 50x"),
            ("  the same, CPU time (user + system)", pmk_cpu, "owlrl closure, CPU time", base_cpu[0], ">= 50x"),
            ("  the same through a running `pmk serve`", served, "owlrl closure of the same input", base, "(no start-up)")]


def served_assert(tmp, template, scene_file, n=5):
    """The 1,000-object assert as a request to a `pmk serve` already running (median of n, a
    fresh KB each): what a perception loop that keeps pmk open pays. Each server first asserts
    one object, so its imports are done, as they would be in a long-running process."""
    one = tmp / "one.json"
    one.write_text(json.dumps({"pmk": 1, "objects": [{"id": "warm", "class": "Cup", "pose": {"position": [0.3, 0.9, 0.1]}}]}))
    times = []
    for i in range(n):
        k = tmp / f"served{i}.kb"
        shutil.copy(template, k)
        proc = subprocess.Popen(PMK + ["serve", "--kb", str(k)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True, env=ENV)

        def ask(files):
            proc.stdin.write(json.dumps({"id": 1, "query": "assert", "args": {"files": [str(files)]}}) + "\n")
            proc.stdin.flush()
            return json.loads(proc.stdout.readline())

        assert "result" in ask(one)
        start = time.perf_counter()
        reply = ask(scene_file)
        times.append(time.perf_counter() - start)
        assert "result" in reply, reply
        proc.stdin.close()
        proc.wait()
    return statistics.median(times)


def main():
    quick = "--quick" in sys.argv
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        kb = tmp / "cs.kb"
        subprocess.run(PMK + ["assert", str(ROOT / "scenes/serve-wineglass.yaml"), "--kb", str(kb)], check=True,
                       stdout=subprocess.DEVNULL, env=ENV)
        base = [sys.executable, "-c", "import rdflib, numpy"]
        for label, args in (("query spatial --json", ["query", "spatial"]), ("query features can01 --json", ["query", "features", "can01"]),
                            ("feasible can01 --json", ["feasible", "can01"]), ("reach wineglass01 --json", ["reach", "wineglass01"])):
            a, b = alternate(PMK + args + ["--json", "--kb", str(kb)], base, 11)
            rows.append((f"{label} (serve-wineglass)", a, "python -c 'import rdflib, numpy'", b, "<= 0.6"))
        if IEEE.is_dir():
            ieee_kb = tmp / "ieee.kb"
            subprocess.run(PMK + ["kb", "init", "--kb", str(ieee_kb)] + [x for f in sorted(IEEE.glob("*.owl")) for x in ("--ontology", str(f))],
                           check=True, stdout=subprocess.DEVNULL, env=ENV)
            subprocess.run(PMK + ["assert", str(ROOT / "scenes/serve-wineglass.yaml"), "--kb", str(ieee_kb)], check=True,
                           stdout=subprocess.DEVNULL, env=ENV)
            query = "SELECT ?r WHERE { ?r a <http://purl.org/ieee1872-owl/cora-bare#Robot> }"
            a, b = alternate(PMK + ["query", "sparql", query, "--json", "--kb", str(ieee_kb)], base, 11)
            rows.append(("query sparql, IEEE 1872 union KB", a, "python -c 'import rdflib, numpy'", b, "<= 0.6"))
            rows.append(("query sparql, IEEE 1872 union KB", a, "SWI-Prolog semweb, the issue's figure", 0.23, "beat it"))
        rows += assert_row(tmp, "bundled ontology", [], quick)
        if IEEE.is_dir():
            ieee = [a for f in sorted(IEEE.glob("*.owl")) for a in ("--ontology", str(f))]
            rows += assert_row(tmp, "+ IEEE 1872 union", ieee, quick)
        for name in ("chain", "spatial-rules"):  # user ontologies on the complete path (docs/reasoning.md)
            rows += assert_row(tmp, f"complete path, {name}.ttl", ["--ontology", str(ROOT / "bench" / "ontologies" / f"{name}.ttl")], quick)
    print(f"{'measure':44} {'pmk':>9} {'baseline':>9} {'ratio':>7}  goal     baseline")
    rows = [(n, a, base, b, goal.replace(">= 50x", ">= 50x (issue 2), >= 100x (issue 6)")) for n, a, base, b, goal in rows]
    for name, a, base, b, goal in rows:
        ratio = f"{a / b:7.3f}" if goal.startswith("<") or goal == "beat it" else f"{b / a:6.1f}x"
        print(f"{name:44} {a * 1000:7.0f}ms {b * 1000:7.0f}ms {ratio:>7}  {goal:8} {base}")


if __name__ == "__main__":
    main()
