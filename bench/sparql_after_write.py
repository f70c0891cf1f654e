"""`pmk query sparql` right after a write against the same query warm, beside a baseline tree
run the same way (not a test):

    python bench/sparql_after_write.py                              # 1,000 objects
    python bench/sparql_after_write.py --baseline /work/baseline    # the same loop on that tree too
    python bench/sparql_after_write.py --big                        # and 10,000 objects (fewer rounds)
    python bench/sparql_after_write.py --jump                       # moved objects land anywhere
    python bench/sparql_after_write.py --first --baseline /work/base07   # the first query after a big assert

Each tree runs with PYTHONPATH=that tree, on a KB it made itself. Each round moves 10 objects (a
scene of them moved, asserted: nudged by up to 3 cm, as a perception stream sees objects being
handled; with --jump, anywhere on their table, so that most of their relations change), times
`pmk query sparql COUNT` right after the write, then the same query again (warm: no write
before). 1,000 objects: bench/run.py's scene; 10,000: bench/scale.py's warehouse. Medians of
whole processes, wall clock and CPU time (user + system: less disturbed by a shared machine);
"after/warm" is the goal's ratio (<= 2).

--first (issue 36): the first `pmk query sparql` right after asserting 10,000 objects into a
fresh KB (no index of any state yet: today's whole build, 3.1 million quads), a COUNT of pmk:on
and bench/speed.py F3's three-way join, each on its own copy of the asserted KB, then the same
query warm, beside `python -c "import rdflib, numpy"` (the goal: <= 3x it, peak <= 200 MB) and
the assert itself (the index's cost paid at write time: <= 1.3x). Wall and CPU time (user +
system, os.wait4: the machine may be shared), medians, the trees taking turns each round.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from run import scene  # noqa: E402
from scale import warehouse  # noqa: E402

PMK = [sys.executable, "-m", "pmk_cli"]
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?a <https://w3id.org/pmk#on> ?b }"
JOIN = ("SELECT ?a ?b ?c WHERE { ?a <https://w3id.org/pmk#on> ?b . ?b <https://w3id.org/pmk#on> ?c . "
        "?c a <https://w3id.org/pmk/ioc-lab#Table> } LIMIT 50")  # bench/speed.py F3's
FLOOR = [sys.executable, "-c", "import rdflib, numpy"]


def env_for(tree: Path, tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}  # cached bytecode, as installed
    return dict(env, PYTHONPATH=str(tree), PMK_LAB="ioc-lab", XDG_CACHE_HOME=str(tmp / "cache"))


CPU: dict[str, list[float]] = {}  # CPU seconds (user + system) of each timed command, by its first words


def timed(args: list[str], env: dict[str, str], what: str = "") -> float:
    # run from / : `python -m` puts the working directory first on sys.path, before PYTHONPATH's tree
    wall, cpu, _peak = measured(PMK + args, env)
    if what:
        CPU.setdefault(what, []).append(cpu)
    return wall


def moved(objects: list[dict], rng: random.Random, jump: bool) -> dict:
    """10 of the objects, moved: nudged by up to 3 cm, or (jump) anywhere within 0.25 m."""
    out = []
    for obj in rng.sample(objects, 10):
        x, y, z = obj["pose"]["position"]
        reach = 0.25 if jump else 0.03
        obj["pose"]["position"] = [round(x + rng.uniform(-reach, reach), 3), round(y + rng.uniform(-reach, reach), 3), z]
        out.append(obj)
    return {"pmk": 1, "objects": out}


def loop(tree: Path, tmp: Path, n: int, rounds: int, jump: bool) -> dict[str, float]:
    """Medians (s) of the write, the query right after it, and the query warm."""
    env = env_for(tree, tmp)
    doc = json.loads(scene(n)) if n <= 1000 else warehouse(n)
    objects = [o for o in doc["objects"] if o["class"] != "Table"]
    start, kb = tmp / "start.json", tmp / f"{tree.name}-{n}.kb"
    start.write_text(json.dumps(doc))
    timed(["assert", str(start), "--kb", str(kb)], env)
    timed(["query", "sparql", COUNT, "--kb", str(kb)], env)  # the first index, and bytecode caches
    rng = random.Random(7)  # the same moves for every tree
    writes, after, warm = [], [], []
    for k in range(rounds):
        step = tmp / f"move{k}.json"
        step.write_text(json.dumps(moved(objects, rng, jump)))
        writes.append(timed(["assert", str(step), "--kb", str(kb)], env, f"{tree}/{n}/write"))
        after.append(timed(["query", "sparql", COUNT, "--kb", str(kb)], env, f"{tree}/{n}/after"))
        warm.append(timed(["query", "sparql", COUNT, "--kb", str(kb)], env, f"{tree}/{n}/warm"))
    return {"write": statistics.median(writes), "after": statistics.median(after), "warm": statistics.median(warm),
            **{f"{key} CPU": statistics.median(CPU[f"{tree}/{n}/{key}"]) for key in ("write", "after", "warm")}}


def measured(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, float, float]:
    """(wall s, CPU s: user + system, peak RSS MB) of one whole process."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, env=env, cwd="/")
    _pid, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"failed: {' '.join(cmd)}")
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def first(trees: list[Path], rounds: int) -> None:
    """The first query after a 10,000-object assert, per tree (see the module's docstring)."""
    import shutil

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene_file = tmp / "w.json"
        scene_file.write_text(json.dumps(warehouse(10_000)))
        envs = [env_for(tree, tmp / f"t{k}") for k, tree in enumerate(trees)]
        runs: dict[tuple[int, str], list] = {}
        templates = []
        for k, env in enumerate(envs):  # a fresh KB per tree, then its assert timed on copies of it
            empty = tmp / f"empty{k}.kb"
            subprocess.run(PMK + ["kb", "init", "--kb", str(empty)], check=True, stdout=subprocess.DEVNULL, env=env, cwd="/")
            templates.append((empty, tmp / f"asserted{k}.kb"))
        for r in range(rounds):
            for k, env in enumerate(envs):
                empty, asserted = templates[k]
                shutil.copy(empty, asserted)
                runs.setdefault((k, "assert"), []).append(measured(PMK + ["assert", str(scene_file), "--kb", str(asserted)], env))
                for label, query in (("COUNT", COUNT), ("join", JOIN)):
                    kb = tmp / f"q{k}.kb"
                    shutil.rmtree(tmp / f"q{k}.kb.sparql", ignore_errors=True)
                    shutil.copy(asserted, kb)  # right after the assert: no index of any state
                    runs.setdefault((k, f"first {label}"), []).append(measured(PMK + ["query", "sparql", query, "--kb", str(kb)], env))
                    for _ in range(2):
                        runs.setdefault((k, f"warm {label}"), []).append(measured(PMK + ["query", "sparql", query, "--kb", str(kb)], env))
                runs.setdefault((-1, "floor"), []).append(measured(FLOOR))
        floor = [statistics.median(x[i] for x in runs[(-1, "floor")]) for i in range(2)]
        print(f"10,000 objects, {rounds} rounds; import rdflib, numpy: {floor[0] * 1000:.0f} ms wall, {floor[1] * 1000:.0f} ms CPU")
        print(f"{'measure (medians)':22} {'tree':>10} {'wall':>9} {'CPU':>9} {'CPU/floor':>9} {'peak':>8}")
        for what in ("first COUNT", "first join", "warm COUNT", "warm join", "assert"):
            for k, tree in enumerate(trees):
                got = runs[(k, what)]
                wall, cpu = (statistics.median(x[i] for x in got) for i in range(2))
                peak = max(x[2] for x in got)
                name = "this tree" if k == 0 else "baseline"
                print(f"{what:22} {name:>10} {wall * 1000:7.0f}ms {cpu * 1000:7.0f}ms {cpu / floor[1]:8.2f}x {peak:6.0f}MB")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline", type=Path, help="another tree of pmk, run the same way")
    parser.add_argument("--big", action="store_true", help="10,000 objects too")
    parser.add_argument("--jump", action="store_true", help="moved objects land anywhere within 0.25 m")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--first", action="store_true", help="the first query after a 10,000-object assert (issue 36)")
    args = parser.parse_args()
    if args.first:
        first([ROOT] + ([args.baseline.resolve()] if args.baseline else []), min(args.rounds, 3))
        return
    sizes = [(1000, args.rounds)] + ([(10_000, max(3, args.rounds // 2))] if args.big else [])
    trees = [ROOT] + ([args.baseline.resolve()] if args.baseline else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, rounds in sizes:
            got = [loop(tree, Path(tmp), n, rounds, args.jump) for tree in trees]
            label = f"{n:,} objects, 10 {'jump' if args.jump else 'nudged'}"
            for key, name in (("after", "query right after the write"), ("warm", "query warm"), ("write", "the write")):
                rows.append((f"{label}: {name}", [g[key] for g in got]))
                rows.append((f"{label}: {name}, CPU", [g[f"{key} CPU"] for g in got]))
            rows.append((f"{label}: after / warm (goal <= 2)", [g["after"] / g["warm"] for g in got]))
    head = f"{'measure (medians)':58} {'this tree':>10}" + (f" {'baseline':>10} {'ratio':>7}" if args.baseline else "")
    print(head)
    for name, values in rows:
        shown = [f"{v:9.2f}x" if "/" in name else f"{v * 1000:8.0f}ms" for v in values]
        ratio = f" {values[0] / values[1]:7.2f}" if len(values) > 1 else ""
        print(f"{name:58} {' '.join(f'{s:>10}' for s in shown)}{ratio}")


if __name__ == "__main__":
    main()
