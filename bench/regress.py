"""The headline figures of this tree beside a checkout of BASE, as ratios, so that a regression
is seen the day it is made (a benchmark, not a test):

    python bench/regress.py BASE                  # BASE: a commit-ish, or a checkout's folder
    python bench/regress.py /work/base07 --quick  # no 10,000-object row, 500 serve requests
    python bench/regress.py main --only assert1k,serve --rounds 9 --json

A commit-ish is checked out by `git worktree add --detach` in a temporary folder (removed at the
end); a folder is used as it is. Each figure is whole `python -m pmk_cli` processes of a tree
(PYTHONPATH=the tree, run in its folder, its own XDG_CACHE_HOME, PMK_LAB=ioc-lab, bytecode
written), the trees alternated round by round (this, BASE, this, BASE...) so that both see the
same machine; round 0 of each row warms bytecode and is not counted; medians (peak memory: the
largest). Each tree makes its own KBs from the same inputs (this tree's generators; its own
scenes/serve-wineglass.yaml and examples/tidy-lab.yaml). What BASE cannot do (a command it
lacks, a failure) is n/a.

Rows (--only takes their names):
  case      `query spatial --json`, `reach wineglass01 --json` on the case-study KB, 3 a round
  why       `why` (a type, a spatial relation with its figures, --not) beside `query features`, the
            same KB, 3 a round (why.md: within 2x of query features)
  prob      50 cups asserted with and without uncertain poses; `query spatial` and `query spatial
            --prob` on the uncertain ones' KB (uncertainty.md: within 1.5x and 3x)
  assert1k  bench/run.py's scene(1000) asserted into a new copy of a `kb init` KB (as run.py)
  big       bench/scale.py's warehouse(10000) asserted into a new copy of a `kb init` KB; the
            same file re-asserted, unchanged, into a copy of the KB that assert left; the first
            `query sparql` COUNT after the assert (time, peak RSS) and the same again (warm); the
            import floor `python -c "import rdflib, numpy"` (--big-rounds; round 0: 200 objects)
  serve     `pmk serve`, pipelined requests/s, case-study KB (bench/serve_rate.py's requests)
  stream    10 moved objects (bench/sparql_after_write.py's moves) into a 1,000-object file KB:
            a `pmk assert` process; `pmk assert --follow -` writes/s (10, less an empty stream)
  plan      `plan serve wineglass01 --to PR5` beside 1,000 cups on other tables (bench/goals.py)
  goal      `plan --goal`, bench/goals.py's tidy 10 (10 mugs, examples/tidy-lab.yaml)
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
import goals
import serve_rate
from run import scene
from scale import warehouse
from sparql_after_write import moved

PMK = [sys.executable, "-m", "pmk_cli"]
FLOOR = [sys.executable, "-c", "import rdflib, numpy"]
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?a <https://w3id.org/pmk#on> ?b }"
SCENE = Path("scenes") / "serve-wineglass.yaml"
SHARED: dict[str, object] = {}  # what both trees use: the serve requests, their answers


class Failed(Exception):
    """A process of a tree exited non-zero: its figures are n/a."""


@dataclass
class Tree:
    label: str
    path: Path
    tmp: Path
    env: dict[str, str] = field(init=False)
    state: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.tmp.mkdir()
        self.env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"} | {
            "PYTHONPATH": str(self.path), "XDG_CACHE_HOME": str(self.tmp / "cache"), "PMK_LAB": "ioc-lab",
            "PMK_KB_TIMEOUT": "600"}  # an older tree's staged first assert takes minutes on a loaded machine
        got = subprocess.run([sys.executable, "-c", "import pmk_cli; print(pmk_cli.__file__)"], env=self.env, cwd=self.path,
                             capture_output=True, text=True, check=True).stdout.strip()
        if not Path(got).resolve().is_relative_to(self.path.resolve()):
            raise SystemExit(f"{self.path}: its processes import {got}")

    def once(self, key: str, make: Callable[[], object]) -> object:
        if key not in self.state:
            self.state[key] = make()
        return self.state[key]

    def kb(self, name: str, *files: Path) -> Path:
        path = self.tmp / name
        for f in files:
            run(self, "assert", str(f), "--kb", str(path))
        return path

    def template(self) -> Path:
        """A fresh `kb init` KB, to be copied."""
        path = self.tmp / "t.kb"
        if not path.exists():
            run(self, "kb", "init", "--kb", str(path))
        return path


def run(t: Tree, *args: str, stdin: str | None = None, cmd: list[str] | None = None,
        env: dict[str, str] | None = None) -> tuple[float, float, str]:
    """One whole process of ``t``: wall seconds, peak RSS (MB), stdout."""
    out, err, inp = t.tmp / "out", t.tmp / "err", t.tmp / "in"
    inp.write_text(stdin or "")
    with open(out, "w") as o, open(err, "w") as e, open(inp) as i:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd or [*PMK, *args], stdin=i, stdout=o, stderr=e, env=env or t.env, cwd=t.path)
        _, status, usage = os.wait4(proc.pid, 0)
        took = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        raise Failed(f"pmk {' '.join(args[:2])}: exit {proc.returncode}: {why(err.read_text(), out.read_text())}")
    return took, usage.ru_maxrss / 1024, out.read_text()


def why(err: str, out: str) -> str:
    """A failed process's reason: its last line on stderr, else its answer."""
    lines = [line for line in err.splitlines() if line.strip()] or [out]
    return " ".join(lines[-1].split())[:300]


def data(t: Tree, name: str, make: Callable[[], str]) -> Path:
    """An input file both trees read (written once)."""
    path = t.tmp.parent / name
    if not path.exists():
        path.write_text(make())
    return path


def remove(kb: Path) -> None:
    for p in kb.parent.glob(kb.name + "*"):  # the KB and what lives beside it (its SPARQL index...)
        shutil.rmtree(p) if p.is_dir() else p.unlink()


def case(t: Tree, k: int) -> dict[str, list[float]]:
    kb = str(t.once("case", lambda: t.kb("case.kb", t.path / SCENE)))
    return {"spatial": [run(t, "query", "spatial", "--json", "--kb", kb)[0] for _ in range(3)],
            "reach": [run(t, "reach", "wineglass01", "--json", "--kb", kb)[0] for _ in range(3)]}


def explain(t: Tree, k: int) -> dict[str, list[float]]:
    """`pmk why` beside `pmk query features` on the case-study KB (why.md: within 2x), 3 a round."""
    kb = str(t.once("case", lambda: t.kb("case.kb", t.path / SCENE)))
    asks = {"features": ["query", "features", "wineglass01"], "why": ["why", "wineglass01", "a", "MovableObject"],
            "why spatial": ["why", "wineglass01", "inside", "box01"], "why not": ["why", "--not", "can01", "on", "box01"]}
    return {key: [run(t, *args, "--json", "--kb", kb)[0] for _ in range(3)] for key, args in asks.items()}


def _cups(n: int, sigma: bool) -> str:
    objects = [{"id": f"u{i}", "class": "Cup", "pose": {"position": [0.25 + 0.07 * (i % 7), -0.6 + 0.09 * (i // 7), 0.05]}}
               for i in range(n)]
    if sigma:
        for o in objects:
            o["pose"] |= {"sigma": [0.01, 0.01, 0.0], "sigma_yaw": 0.1}
    return json.dumps({"pmk": 1, "objects": objects})


def prob(t: Tree, k: int) -> dict[str, float]:
    """50 cups with uncertain poses (uncertainty.md: `query spatial --prob` within 3x of `query
    spatial`, the assert within 1.5x of the same without uncertainty)."""
    got = {}
    for sigma in (False, True):
        doc, kb = data(t, f"cups50{'s' if sigma else ''}.json", lambda: _cups(50, sigma)), t.tmp / "p.kb"
        remove(kb)
        shutil.copy(t.template(), kb)
        got["assert50 sigma" if sigma else "assert50"] = run(t, "assert", str(doc), "--kb", str(kb))[0]
        if sigma:
            got["spatial50"] = run(t, "query", "spatial", "--json", "--kb", str(kb))[0]
            got["spatial50 prob"] = run(t, "query", "spatial", "--prob", "--json", "--kb", str(kb))[0]
    return got


def assert1k(t: Tree, k: int) -> dict[str, float]:
    big, kb = data(t, "scene1000.json", lambda: scene(1000)), t.tmp / "a.kb"
    remove(kb)
    shutil.copy(t.template(), kb)
    return {"assert1k": run(t, "assert", str(big), "--kb", str(kb))[0]}


def big(t: Tree, k: int) -> dict[str, float]:
    n = 10_000 if k else 200  # the warm-up round: the same code paths, a small floor
    doc, kb = str(data(t, f"w{n}.json", lambda: json.dumps(warehouse(n)))), t.tmp / "big.kb"
    remove(kb)
    shutil.copy(t.template(), kb)
    got = {"floor": run(t, cmd=FLOOR)[0], "big first": run(t, "assert", doc, "--kb", str(kb))[0]}
    twin = t.tmp / "twin.kb"  # a copy of the KB as the first assert left it: the re-assert's, right after it too
    remove(twin)
    for p in kb.parent.glob(kb.name + "*"):
        (shutil.copytree if p.is_dir() else shutil.copy)(p, twin.parent / (twin.name + p.name[len(kb.name):]))
    got["big again"] = run(t, "assert", doc, "--kb", str(twin))[0]
    remove(twin)
    got["big q1"], got["big q1 MB"], _ = run(t, "query", "sparql", COUNT, "--kb", str(kb))
    got["big q2"] = run(t, "query", "sparql", COUNT, "--kb", str(kb))[0]
    remove(kb)
    return got


def serve(t: Tree, k: int) -> dict[str, float]:
    kb = str(t.once("case", lambda: t.kb("case.kb", t.path / SCENE)))
    serve_rate.env_for = lambda tree: t.env  # its processes run in our environment (the tree's own cache)
    lines = SHARED.setdefault("lines", serve_rate.requests(kb, t.path, int(SHARED["n"])))  # the first tree's, for both
    try:
        took, answers = serve_rate.pipelined(t.path, kb, lines)
    except SystemExit as exc:
        raise Failed(str(exc)) from None
    first = SHARED.setdefault("answers", answers)
    if answers != first and "told" not in t.state:  # once: answers may change, the rates are compared all the same
        t.state["told"] = True
        print(f"  {t.label}: {sum(a != b for a, b in zip(answers, first))} of {len(lines)} serve answers differ from this tree's",
              file=sys.stderr)
    return {"serve": len(lines) / took}


def stream(t: Tree, k: int) -> dict[str, float]:
    def setup() -> tuple[Path, list[dict]]:
        kb = t.kb("stream.kb", data(t, "scene1000.json", lambda: scene(1000)))
        run(t, "query", "sparql", COUNT, "--kb", str(kb))  # a new KB's first index is built whole: not a write's
        return kb, json.loads(scene(1000))["objects"]
    kb, objects = t.once("stream", setup)
    rng = random.Random(k)  # both trees: the same moves, round by round
    step = t.tmp / "move.json"
    step.write_text(json.dumps(moved(objects, rng, False)))
    got = {"write": run(t, "assert", str(step), "--kb", str(kb))[0]}
    docs = "".join(json.dumps(moved(objects, rng, False)) + "\n" for _ in range(10))
    stream = run(t, "assert", "--follow", "-", "--kb", str(kb), stdin=docs)[0]
    empty = run(t, "assert", "--follow", "-", "--kb", str(kb), stdin="")[0]
    return got | {"follow": 10 / max(stream - empty, 1e-3)}


def plan(t: Tree, k: int) -> dict[str, float]:
    cups = [{"id": f"o{i}", "class": "Cup", "pose": {"position": [3.0 + 0.15 * (i % 40), -2.0 + 0.15 * (i // 40), 0.05]}}
            for i in range(1000)]  # bench/goals.py's bystanders
    extra = data(t, "bystanders.json", lambda: json.dumps({"pmk": 1, "objects": cups}))
    kb = str(t.once("plan", lambda: t.kb("plan.kb", t.path / SCENE, extra)))
    return {"plan": run(t, "plan", "serve", "wineglass01", "--to", "PR5", "--kb", kb)[0]}


def goal(t: Tree, k: int) -> dict[str, float]:
    env = {key: v for key, v in t.env.items() if key != "PMK_LAB"}  # the scene names its lab

    def setup() -> tuple[Path, Path]:
        mugs = [{"id": f"m{i}", "class": "Mug", "pose": {"position": [goals.XS[i % 5], goals.FRONT[i // 5], 0.05]}} for i in range(10)]
        scene_file, kb = t.tmp / "tidy.json", t.tmp / "tidy.kb"
        scene_file.write_text(json.dumps({"pmk": 1, "lab": str(t.path / "examples" / "tidy-lab.yaml"), "objects": mugs}))
        run(t, "assert", str(scene_file), "--kb", str(kb), env=env)
        return kb, goals.goal_file(t.tmp, "tidy10", [{"object": f"m{i}", "position": [goals.XS[i % 5], goals.BACK[i // 5], 0.05]}
                                                     for i in range(10)])
    kb, target = t.once("goal", setup)
    took, _, out = run(t, "plan", "--goal", str(target), "--json", "--kb", str(kb), env=env)
    return {"goal": took, "goal search": json.loads(out)["seconds"]}


ROWS: dict[str, Callable[[Tree, int], dict]] = {"case": case, "why": explain, "prob": prob, "assert1k": assert1k, "big": big, "serve": serve,
                                                "stream": stream, "plan": plan, "goal": goal}
FIGS = {  # key: (label, unit, goal: an upper bound in the unit, met by this tree or not)
    "spatial": ("case-study read: query spatial --json", "s", None),
    "reach": ("case-study read: reach wineglass01 --json", "s", None),
    "features": ("case-study read: query features wineglass01", "s", None),
    "why": ("why wineglass01 a MovableObject", "s", None),
    "why/features": ("  why / query features", "x", 2),
    "why spatial": ("why wineglass01 inside box01 (figures, 26 leaves)", "s", None),
    "why spatial/features": ("  why spatial / query features", "x", 2),
    "why not": ("why --not can01 on box01", "s", None),
    "assert50": ("assert 50 cups, fresh KB", "s", None),
    "assert50 sigma": ("  the same with uncertain poses (sigma)", "s", None),
    "assert50 sigma/plain": ("  uncertain / certain", "x", 1.5),
    "spatial50": ("query spatial, the 50 uncertain cups' KB", "s", None),
    "spatial50 prob": ("query spatial --prob, the same KB (1,000 draws)", "s", None),
    "spatial50 prob/plain": ("  --prob / without", "x", 3),
    "assert1k": ("assert 1,000 objects, fresh KB", "s", 0.40),
    "big first": ("assert 10,000 objects, fresh KB (first)", "s", None),
    "big again": ("  re-assert of the same file, unchanged", "s", None),
    "big again/first": ("  re-assert / first", "x", 0.3),
    "floor": ("import floor: python -c 'import rdflib, numpy'", "s", None),
    "big q1": ("10,000 objects: first query sparql COUNT", "s", None),
    "big q1/floor": ("  first query / import floor", "x", 3),
    "big q1 MB": ("  first query's peak RSS", "MB", 200),
    "big q2": ("  the same query again (warm)", "s", None),
    "serve": ("serve, pipelined, case study", "/s", None),
    "write": ("stream: 10 moved into 1,000 objects, a process", "s", None),
    "follow": ("stream: assert --follow, the same writes", "/s", None),
    "plan": ("plan serve wineglass01 --to PR5, +1,000 others", "s", None),
    "goal": ("plan --goal tidy 10 mugs (wall)", "s", None),
    "goal search": ("  its search (the JSON's seconds)", "s", None),
}
DERIVED = {"big again/first": ("big again", "big first"), "big q1/floor": ("big q1", "floor"),
           "why/features": ("why", "features"), "why spatial/features": ("why spatial", "features"),
           "assert50 sigma/plain": ("assert50 sigma", "assert50"), "spatial50 prob/plain": ("spatial50 prob", "spatial50")}


def show(v: float | None, unit: str) -> str:
    if v is None:
        return "n/a"
    if unit == "s":
        return f"{v * 1000:,.0f} ms" if v < 10 else f"{v:,.1f} s"
    return {"/s": f"{v:,.0f}/s", "MB": f"{v:,.0f} MB", "x": f"{v:.2f}x"}[unit]


def measure(trees: list[Tree], names: list[str], rounds: int, big_rounds: int) -> dict[str, dict[str, float]]:
    """Medians per tree label (peak memory: the largest), the trees alternated round by round."""
    runs: dict[str, dict[str, list[float]]] = {t.label: {} for t in trees}
    failed: set[tuple[str, str]] = set()
    for name in names:
        n = big_rounds if name == "big" else rounds
        for k in range(n + 1):
            for t in trees:
                if (t.label, name) in failed:
                    continue
                try:
                    got = ROWS[name](t, k)
                except Failed as exc:
                    print(f"[{name}] {t.label}: n/a: {exc}", file=sys.stderr, flush=True)
                    failed.add((t.label, name))
                    continue
                print(f"[{name} {'warm-up' if k == 0 else f'{k}/{n}'}] {t.label}: "
                      + ", ".join(f"{key} {show(statistics.median(v) if isinstance(v, list) else v, FIGS[key][1])}"
                                  for key, v in got.items()), file=sys.stderr, flush=True)
                for key, v in got.items():
                    if k:  # round 0 warmed bytecode
                        runs[t.label].setdefault(key, []).extend(v if isinstance(v, list) else [v])
    out = {label: {key: (max if FIGS[key][1] == "MB" else statistics.median)(v) for key, v in got.items()}
           for label, got in runs.items()}
    for got in out.values():
        got |= {key: got[a] / got[b] for key, (a, b) in DERIVED.items() if a in got and b in got}
    return out


def table(trees: list[Tree], medians: dict[str, dict[str, float]]) -> list[dict]:
    this, base = (medians[t.label] for t in trees)
    rows = []
    for key, (label, unit, bound) in FIGS.items():
        a, b = this.get(key), base.get(key)
        if a is None and b is None:
            continue
        ratio = None if a is None or b is None else (b / a if unit == "/s" else a / b)
        met = None if bound is None or a is None else a <= bound
        rows.append({"figure": key, "name": label, "unit": unit, "this": a, "base": b, "ratio": ratio,
                     "goal": None if bound is None else f"<= {bound:g}{' ' if unit in ('s', 'MB') else ''}{unit}", "met": met})
    return rows


def commit(path: Path) -> str:
    out = subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"], check=False, capture_output=True, text=True)
    return out.stdout.strip() or "?"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", metavar="BASE", help="a commit-ish (checked out in a temporary worktree) or a checkout's folder")
    parser.add_argument("--rounds", type=int, default=5, help="counted rounds per row, after a warm-up round [5]")
    parser.add_argument("--big-rounds", type=int, default=3, help="counted rounds of the 10,000-object row [3]")
    parser.add_argument("--quick", action="store_true", help="no 10,000-object row; 500 serve requests, not 2,000")
    parser.add_argument("--only", help=f"some rows, comma-separated: {','.join(ROWS)}")
    parser.add_argument("--json", action="store_true", help="the rows as JSON too, after the table")
    opts = parser.parse_args()
    names = opts.only.split(",") if opts.only else [n for n in ROWS if not (opts.quick and n == "big")]
    if unknown := set(names) - set(ROWS):
        parser.error(f"unknown rows: {', '.join(sorted(unknown))} (rows: {', '.join(ROWS)})")
    SHARED["n"] = 500 if opts.quick else 2000
    with tempfile.TemporaryDirectory(prefix="pmk-regress-") as tmp_name:
        tmp = Path(tmp_name)
        worktree = not Path(opts.base).is_dir()
        base_path = tmp / "base-checkout" if worktree else Path(opts.base).resolve()
        if worktree:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_path), opts.base], check=True,
                           stdout=subprocess.DEVNULL)
        try:
            trees = [Tree("this", ROOT, tmp / "this"), Tree("BASE", base_path, tmp / "base")]
            commits = [commit(t.path) for t in trees]
            medians = measure(trees, names, opts.rounds, opts.big_rounds)
        finally:
            if worktree:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_path)], check=False)
    rows = table(trees, medians)
    print(f"this tree {ROOT} ({commits[0]}) against BASE {opts.base} ({commits[1]}); "
          f"medians of {opts.rounds} rounds{f' ({opts.big_rounds} for 10,000 objects)' * ('big' in names)} after a warm-up, "
          "the trees alternated")
    print("ratio: times this/BASE, rates (/s) BASE/this: above 1 is worse, below 1 better; goals are this tree's")
    print(f"{'figure':48} {'this':>10} {'BASE':>10} {'ratio':>7}  goal")
    for r in rows:
        ratio = "n/a" if r["ratio"] is None else f"{r['ratio']:.2f}"
        goal_text = "" if r["goal"] is None else f"{r['goal']}: {'met' if r['met'] else 'not met' if r['met'] is False else 'n/a'}"
        print(f"{r['name']:48} {show(r['this'], r['unit']):>10} {show(r['base'], r['unit']):>10} {ratio:>7}  {goal_text}")
    if opts.json:
        print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
