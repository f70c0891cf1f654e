"""`pmk serve`'s rate on the case-study KB, the code under test beside a baseline tree (not a test):

    python bench/serve_rate.py                            # this tree only
    python bench/serve_rate.py --baseline /work/baseline  # and a baseline checkout, side by side
    python bench/serve_rate.py -n 5000 --rounds 5         # more requests, more rounds

One KB (serve-wineglass, the ioc-lab), asserted by this tree, is served by `pmk serve --kb X`
(JSON lines over stdin/stdout) of each tree, run as `python -m pmk_cli` with PYTHONPATH=tree.
The requests are a fixed, seeded mix of reach and feasible over the KB's objects, robots, arms
and feasibility actions (`pmk list`; the actions `pmk feasible --action` takes, or all):

- pipelined: every request written by a thread while the answers are read (the server's rate);
- one at a time: a request, its answer, the next (a planner's round trips).

Rows are medians over the rounds, the trees alternated so that both see the same machine; the
ratio is this tree's rate over the baseline's (higher is better). The answers of both trees
must be identical, line for line (speed must not change an answer): the run fails otherwise.
The last row is the CLI's figure beside it: one whole `pmk reach wineglass01 --json` process
per request (its median time, as a rate).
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
import threading
import time
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "serve-wineglass.yaml"
ACTIONS = (None, "pick", "push", "place")  # None: every action (the CLI without --action)


def env_for(tree: Path) -> dict[str, str]:
    """The environment of a process of ``tree`` (run in it too: `python -m` puts the working
    directory first on sys.path, before PYTHONPATH)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}  # cached bytecode, as installed
    env["PYTHONPATH"] = str(tree)
    env.setdefault("PMK_LAB", "ioc-lab")  # the scene names its lab too
    return env


def pmk(tree: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pmk_cli", *args], env=env_for(tree), cwd=tree, check=True, capture_output=True, text=True)


def requests(kb: str, tree: Path, n: int, seed: int = 15) -> list[str]:
    """n request lines, the same for every tree: reach (an object, sometimes --robot) and
    feasible (an object, sometimes one action, one arm, the robot), half each."""
    names = {kind: [x["id"] for x in json.loads(pmk(tree, "list", kind, "--kb", kb, "--json").stdout)]
             for kind in ("objects", "arms", "robots")}
    rng = random.Random(seed)
    lines = []
    for i in range(n):
        args: dict[str, object] = {"object": rng.choice(names["objects"])}
        if rng.random() < 0.5:
            query = "reach"
            if rng.random() < 0.3:
                args["robot"] = rng.choice(names["robots"])
        else:
            query = "feasible"
            action = rng.choice(ACTIONS)
            if action:
                args["action"] = action
            if rng.random() < 0.3:
                args["arm"] = rng.choice(names["arms"])
            if rng.random() < 0.2:
                args["robot"] = rng.choice(names["robots"])
        lines.append(json.dumps({"id": i, "query": query, "args": args}) + "\n")
    return lines


def check_tree(tree: Path) -> None:
    """The processes of ``tree`` import its pmk_cli (not an installed one, not another tree's)."""
    got = subprocess.run([sys.executable, "-c", "import pmk_cli; print(pmk_cli.__file__)"], env=env_for(tree), cwd=tree,
                         check=True, capture_output=True, text=True).stdout.strip()
    if not Path(got).resolve().is_relative_to(tree):
        raise SystemExit(f"{tree}: its processes import {got}")


def start(tree: Path, kb: str) -> subprocess.Popen[str]:
    proc = subprocess.Popen([sys.executable, "-m", "pmk_cli", "serve", "--kb", kb], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            env=env_for(tree), cwd=tree, text=True, bufsize=1)
    assert proc.stdin and proc.stdout
    proc.stdin.write('{"id": "warm", "query": "reach", "args": {"object": "wineglass01"}}\n')  # loaded, imports done
    proc.stdin.flush()
    proc.stdout.readline()
    return proc


def stop(proc: subprocess.Popen[str]) -> None:
    assert proc.stdin
    proc.stdin.close()
    if proc.wait(timeout=60) != 0:
        raise SystemExit(f"pmk serve exited with {proc.returncode}")


def pipelined(tree: Path, kb: str, lines: list[str]) -> tuple[float, list[str]]:
    """Seconds for every answer, the requests written by a thread (so that neither pipe fills
    while the other side waits), and the answers."""
    proc = start(tree, kb)
    stdin, stdout = proc.stdin, proc.stdout
    assert stdin and stdout

    def feed(out: IO[str]) -> None:
        out.writelines(lines)
        out.flush()

    began = time.perf_counter()
    writer = threading.Thread(target=feed, args=(stdin,))
    writer.start()
    answers = [stdout.readline() for _ in lines]
    took = time.perf_counter() - began
    writer.join()
    stop(proc)
    return took, answers


def one_at_a_time(tree: Path, kb: str, lines: list[str]) -> tuple[float, list[str]]:
    proc = start(tree, kb)
    stdin, stdout = proc.stdin, proc.stdout
    assert stdin and stdout
    answers = []
    began = time.perf_counter()
    for line in lines:
        stdin.write(line)
        stdin.flush()
        answers.append(stdout.readline())
    took = time.perf_counter() - began
    stop(proc)
    return took, answers


def cli_process(tree: Path, kb: str, n: int) -> float:
    """Median wall time of one whole `pmk reach wineglass01 --json` process."""
    times = []
    for _ in range(n):
        began = time.perf_counter()
        pmk(tree, "reach", "wineglass01", "--kb", kb, "--json")
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", type=Path, help="a checkout of pmk to compare with (run with PYTHONPATH=DIR)")
    parser.add_argument("-n", type=int, default=2000, help="requests per run [2000]")
    parser.add_argument("--rounds", type=int, default=3, help="runs per tree and mode, the median reported [3]")
    opts = parser.parse_args()
    trees = {"new": ROOT} | ({"baseline": opts.baseline.resolve()} if opts.baseline else {})
    for tree in trees.values():
        check_tree(tree)
    with tempfile.TemporaryDirectory() as tmp:
        kb = str(Path(tmp) / "serve.kb")
        pmk(ROOT, "assert", str(SCENE), "--kb", kb)
        lines = requests(kb, ROOT, opts.n)
        rates: list[tuple[str, dict[str, float]]] = []
        for mode, run in (("pipelined", pipelined), ("one at a time", one_at_a_time)):
            times: dict[str, list[float]] = {name: [] for name in trees}
            answers: dict[str, list[str]] = {}
            for _ in range(opts.rounds):
                for name, tree in trees.items():  # alternated: both see the same machine
                    took, got = run(tree, kb, lines)
                    times[name].append(took)
                    if answers.setdefault(name, got) != got:
                        raise SystemExit(f"{name}: the answers changed between two runs ({mode})")
            if "baseline" in answers:
                differ = [i for i, (a, b) in enumerate(zip(answers["new"], answers["baseline"])) if a != b]
                if differ:
                    i = differ[0]
                    raise SystemExit(f"{len(differ)} answers differ from the baseline's; the first:\n  request  {lines[i]}"
                                     f"  new      {answers['new'][i]}  baseline {answers['baseline'][i]}")
            rates.append((f"serve, {mode}", {k: opts.n / statistics.median(v) for k, v in times.items()}))
        cli = {name: cli_process(tree, kb, 5) for name, tree in trees.items()}
        rates.append(("CLI, a `pmk reach` process per request", {k: 1 / v for k, v in cli.items()}))
    reach = sum('"query": "reach"' in line for line in lines)
    errors = sum('"error"' in a for a in answers["new"])
    print(f"{opts.n} requests ({reach} reach, {opts.n - reach} feasible; {errors} answered with an error), median of "
          f"{opts.rounds} rounds" + ("; every answer identical to the baseline's" if opts.baseline else ""))
    print(f"{'requests/second':40} {'new':>9}" + (f" {'baseline':>9} {'ratio':>6}" if opts.baseline else ""))
    for name, rate in rates:
        print(f"{name:40} {rate['new']:9,.0f}" + (f" {rate['baseline']:9,.0f} {rate['new'] / rate['baseline']:6.2f}" if opts.baseline else ""))
    print(f"(the CLI's process: {cli['new'] * 1000:.0f} ms" + (f", baseline {cli['baseline'] * 1000:.0f} ms)" if opts.baseline else ")"))


if __name__ == "__main__":
    main()
