"""Issue 15's figures, each beside its baseline from the same run (whole processes, medians):

    python bench/speed.py            # F1, F2, F3, F5
    python bench/speed.py --quick    # without the 10,000-object KB (F3) and the IEEE union (F2)

F1  the first assert into a fresh KB, case-study scene, against `python -c "import rdflib, numpy"`
F2  a fresh KB with the IEEE 1872 union (cold: no kept closure; warm: kept), against owlrl's
    closure of the union alone
F3  `pmk query sparql` on a 10,000-object KB (a COUNT, a three-way join): the first query
    after the write (it makes the partial index of the quads it reads, or the whole index) and
    the next ones, time and peak memory (bench/sparql_after_write.py --first: beside a baseline)
F5  asserting a 10,000-object scene given as YAML against the same scene as JSON
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from scale import warehouse  # noqa: E402

PMK = [sys.executable, "-m", "pmk_cli"]
IEEE = ROOT.parent / "shared" / "data" / "ieee1872-owl"
FLOOR = [sys.executable, "-c", "import rdflib, numpy"]


def timed(cmd, env=None, **kw) -> tuple[float, float]:
    """Wall time (s) and this child's peak RSS (MB)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, env=env, **kw)
    _pid, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"failed: {' '.join(map(str, cmd))}")
    return time.perf_counter() - start, usage.ru_maxrss / 1024


def median(cmd, n=7, before=None, **kw) -> tuple[float, float]:
    runs = []
    for _ in range(n):
        if before:
            before()
        runs.append(timed(cmd, **kw))
    return statistics.median(r[0] for r in runs), max(r[1] for r in runs)


def row(name, value, base_name, base, goal, unit="ratio"):
    ratio = value / base if unit == "ratio" else base / value
    print(f"{name:58} {value * 1000:8.0f} ms  {base_name:38} {base * 1000:8.0f} ms  {ratio:6.2f}  {goal}")


def main() -> None:
    quick = "--quick" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        env = dict(os.environ, XDG_CACHE_HOME=str(tmp / "cache"), PMK_LAB="ioc-lab")  # the case study's lab
        scene = ROOT / "scenes" / "serve-wineglass.yaml"
        floor, _ = median(FLOOR)
        kb = tmp / "f1.kb"
        first, _ = median(PMK + ["assert", str(scene), "--kb", str(kb)], before=lambda: kb.unlink(missing_ok=True), env=env)
        row("F1 first assert, fresh KB, serve-wineglass", first, "import rdflib, numpy", floor, "<= 2.5")
        if not quick and IEEE.is_dir():
            ontologies = [a for f in sorted(IEEE.glob("*.owl")) for a in ("--ontology", str(f))]
            ieee = tmp / "ieee.kb"
            owlrl, _ = median([sys.executable, "-c", "import owlrl, rdflib, glob; g = rdflib.Graph(); "
                               f"[g.parse(f) for f in sorted(glob.glob('{IEEE}/*.owl'))]; "
                               "owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(g)"], n=3)

            def cold():
                ieee.unlink(missing_ok=True)
                shutil.rmtree(tmp / "cache", ignore_errors=True)
            cold_t, _ = median(PMK + ["kb", "init", "--kb", str(ieee), *ontologies], n=3, before=cold, env=env)
            warm_t, _ = median(PMK + ["kb", "init", "--kb", str(ieee), *ontologies], n=5, before=lambda: ieee.unlink(missing_ok=True), env=env)
            row("F2 fresh KB + IEEE union, no kept closure", cold_t, "owlrl closure of the union alone", owlrl, "<= 0.3")
            row("F2 fresh KB + IEEE union, closure kept", warm_t, "owlrl closure of the union alone", owlrl, "<= 0.3")
        doc = warehouse(10_000)
        as_json, as_yaml = tmp / "w.json", tmp / "w.yaml"
        as_json.write_text(json.dumps(doc))
        as_yaml.write_text(yaml.safe_dump(doc, sort_keys=False))
        template = tmp / "t.kb"
        subprocess.run(PMK + ["kb", "init", "--kb", str(template)], check=True, stdout=subprocess.DEVNULL, env=env)
        results = {}
        for label, path in (("json", as_json), ("yaml", as_yaml)):
            k = tmp / f"{label}.kb"
            results[label], _ = median(PMK + ["assert", str(path), "--kb", str(k), "--max-distance", "3"], n=3,
                                       before=lambda k=k: shutil.copy(template, k), env=env)
        row("F5 assert 10,000 objects as YAML", results["yaml"], "the same scene as JSON", results["json"], "<= 1.3")
        if not quick:
            big = tmp / "big.kb"  # 10,000 objects, every pair's relations (1.2 million quads)
            shutil.copy(template, big)
            subprocess.run(PMK + ["assert", str(as_json), "--kb", str(big)], check=True, stdout=subprocess.DEVNULL, env=env)
            count = "SELECT (COUNT(*) AS ?n) WHERE { ?s <https://w3id.org/pmk#on> ?o }"
            join = ("SELECT ?a ?b ?c WHERE { ?a <https://w3id.org/pmk#on> ?b . ?b <https://w3id.org/pmk#on> ?c . "
                    "?c a <https://w3id.org/pmk/ioc-lab#Table> } LIMIT 50")
            for label, query in (("COUNT", count), ("3-way join", join)):
                shutil.rmtree(tmp / "big.kb.sparql", ignore_errors=True)
                build, build_mb = timed(PMK + ["query", "sparql", query, "--kb", str(big)], env=env)
                steady, mb = median(PMK + ["query", "sparql", query, "--kb", str(big)], env=env)
                row(f"F3 sparql {label}, 10,000 objects (first query: {build:.1f} s, {build_mb:.0f} MB)", steady,
                    "import rdflib, numpy", floor, f"<= 3, {mb:.0f} MB (<= 200)")


if __name__ == "__main__":
    main()
