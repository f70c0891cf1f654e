"""Planning benchmarks (not tests): plan time of both case studies per planner, and the server's
throughput for reach / feasible against one CLI process per question, run side by side.

    python bench/planning.py            # needs the fd extra for the Fast Downward rows
    python bench/planning.py --quick    # fewer server queries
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
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab
CASES = [("serve-wineglass", "serve", "wineglass01", "PR5"), ("serve-coffee", "serveCan", "cup01", "PR5")]


def run(args, **kw):
    return subprocess.run(PMK + args, check=True, capture_output=True, text=True, env=ENV, **kw)


def plan_rows(tmp: Path):
    rows = []
    for scene, task, obj, to in CASES:
        kb = tmp / f"{scene}.kb"
        run(["assert", str(ROOT / "scenes" / f"{scene}.yaml"), "--kb", str(kb)])
        for planner in ("pyperplan", "fd"):
            try:
                times = [json.loads(run(["plan", task, obj, "--to", to, "--planner", planner, "--json", "--kb", str(kb)]).stdout)["seconds"]
                         for _ in range(3)]
            except subprocess.CalledProcessError as exc:
                rows.append((f"plan {scene} ({planner})", float("nan"), exc.stderr.strip().splitlines()[0]))
                continue
            steps = len(json.loads(run(["plan", task, obj, "--to", to, "--planner", planner, "--json", "--kb", str(kb)]).stdout)["plan"])
            rows.append((f"plan {scene} ({planner})", statistics.median(times), f"{steps} steps, planner call only, median of 3"))
    return rows


def server_rate(kb: Path, requests: list[str]) -> float:
    body = "\n".join(requests) + "\n"
    start = time.perf_counter()
    out = subprocess.run(PMK + ["serve", "--kb", str(kb)], input=body, capture_output=True, text=True, env=ENV, check=True)
    elapsed = time.perf_counter() - start
    replies = out.stdout.splitlines()
    assert len(replies) == len(requests) and all('"result"' in r for r in replies), replies[:3]
    return len(requests) / elapsed


def cli_rate(kb: Path, args: list[list[str]]) -> float:
    start = time.perf_counter()
    for a in args:
        subprocess.run(PMK + a + ["--json", "--kb", str(kb)], capture_output=True, env=ENV)
    return len(args) / (time.perf_counter() - start)


def main():
    quick = "--quick" in sys.argv
    n = 2000 if quick else 20000
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        rows = plan_rows(tmp)
        kb = tmp / "serve-wineglass.kb"
        objects = ["wineglass01", "can01", "box01"]
        rates = []
        for query, make in (("reach", lambda o: {"object": o}), ("feasible", lambda o: {"object": o, "action": "pick"})):
            requests = [json.dumps({"id": i, "query": query, "args": make(objects[i % 3])}) for i in range(n)]
            server = server_rate(kb, requests)
            cli = cli_rate(kb, [[query, objects[i % 3]] + (["--action", "pick"] if query == "feasible" else []) for i in range(10)])
            rates.append((query, server, cli))
    print(f"{'plan':40} {'seconds':>9}  note")
    for name, secs, note in rows:
        print(f"{name:40} {secs:9.4f}  {note}")
    print()
    print(f"{'queries/s':40} {'server':>9} {'CLI':>9} {'ratio':>7}  goal")
    for query, server, cli in rates:
        print(f"{query + f' ({n} requests, one process)':40} {server:9.0f} {cli:9.1f} {server / cli:6.0f}x  >= 2,000/s")


if __name__ == "__main__":
    main()
