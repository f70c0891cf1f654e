"""A world that changes: writes of a few moved objects into a big KB, and reads right after
them, on a file KB and on real SPARQL servers, side by side with a baseline tree (not a test).

    python bench/stream.py                                  # this tree only
    python bench/stream.py --baseline /tmp/base --writes 10 # and an earlier checkout, same run
    (git worktree add /tmp/base <commit> makes the baseline)

Rows per backend (file, Oxigraph server, Virtuoso where installed), N objects (default 1,000),
10 moved per write: one `pmk assert` process per write (median), the stream's writes per second
through `pmk assert --follow` (this tree), `query spatial --subject` right after a write and with
no write before it, `query sparql` right after a write and warm; and five writer processes x
--writes writes of different objects on each server: writes lost and commits per second.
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
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from run import scene  # noqa: E402
from servers import oxigraph, virtuoso  # noqa: E402

COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?a <https://w3id.org/pmk#on> ?b }"


def env_of(tree: Path | None, cache: Path) -> dict[str, str]:
    """The environment of a tree's pmk processes; they run in the tree's folder (BENCH_CWD), as
    `python -m pmk_cli` there imports that tree's package whatever is installed."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(PMK_LAB="ioc-lab", XDG_CACHE_HOME=str(cache), BENCH_CWD=str(tree or ROOT), PYTHONPATH=str(tree or ROOT),
               PMK_KB_TIMEOUT="600")  # an older tree's staged first assert takes minutes on a loaded machine
    got = subprocess.run([sys.executable, "-c", "import pmk_cli; print(pmk_cli.__file__)"], env=env, cwd=env["BENCH_CWD"],
                         capture_output=True, text=True, check=True).stdout
    assert got.startswith(str(tree or ROOT)), (tree, got)  # the tree measured is the tree named
    return env


def pmk(env: dict, *args: str, stdin: str | None = None) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pmk_cli", *args], env=env, check=True, input=stdin, text=True,
                   stdout=subprocess.DEVNULL, cwd=env["BENCH_CWD"])
    return time.perf_counter() - start


def moves(objects: list[dict], count: int, seed: int, who: str = "") -> list[str]:
    """``count`` scenes, each moving 10 objects by up to 2 cm (perception's jitter)."""
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        moved = [dict(o, pose={"position": [round(o["pose"]["position"][0] + rng.uniform(-0.02, 0.02), 3),
                                            *o["pose"]["position"][1:]]}) for o in rng.sample(objects, 10)]
        out.append(json.dumps({"pmk": 1, "objects": moved}))
    return out


def loop(env: dict, kb: str, objects: list[dict], writes: int, tmp: Path, follow: bool) -> dict[str, float]:
    got: dict[str, list[float]] = {"write": [], "spatial after": [], "spatial warm": [], "sparql after": [], "sparql warm": []}
    pmk(env, "query", "sparql", COUNT, "--kb", kb)  # the first index of a new KB is built whole: not a write's cost
    for i, doc in enumerate(moves(objects, writes, 7)):
        f = tmp / f"m{i}.json"
        f.write_text(doc)
        spatial = ("query", "spatial", "--subject", "o5", "--kb", kb)
        sparql = ("query", "sparql", COUNT, "--kb", kb)
        got["write"].append(pmk(env, "assert", str(f), "--kb", kb))
        first, then = (spatial, sparql) if i % 2 else (sparql, spatial)  # each query right after a write, every other write
        got["spatial after" if i % 2 else "sparql after"].append(pmk(env, *first))
        pmk(env, *then)  # now neither is the first read after the write
        got["spatial warm"].append(pmk(env, *spatial))
        got["sparql warm"].append(pmk(env, *sparql))
    out = {k: statistics.median(v) for k, v in got.items() if v}
    if follow:
        stream = "\n".join(moves(objects, writes * 2, 11)) + "\n"
        took = pmk(env, "assert", "--follow", "-", "--kb", kb, stdin=stream) - pmk(env, "assert", "--follow", "-", "--kb", kb, stdin="")
        out["follow writes/s"] = writes * 2 / took
    return out


def writers(env: dict, url: str, n: int, writes: int) -> tuple[int, float]:
    """Five processes, each moving its own objects ``writes`` times; (lost, commits per second)."""
    code = ("import json, sys\nfrom pmk_cli.assertion.scenes import assert_data\n"
            "url, who, n = sys.argv[1], sys.argv[2], int(sys.argv[3])\n"
            "for i in range(n):\n"
            "    scene = {'pmk': 1, 'objects': [{'id': f'{who}_{i}', 'class': 'Cup', 'pose': {'position': [0.2 + 0.02 * i, -0.6 + 0.25 * int(who[1:]), 0.04]}}]}\n"
            "    assert_data(url, [(f'{who}{i}.json', json.dumps(scene).encode())])\n")
    start = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-c", code, url, f"w{k}", str(writes)], env=env, cwd=env["BENCH_CWD"]) for k in range(n)]
    assert all(p.wait() == 0 for p in procs)
    took = time.perf_counter() - start
    rows = json.loads(subprocess.run([sys.executable, "-m", "pmk_cli", "list", "objects", "--json", "--kb", url], env=env,
                                     capture_output=True, text=True, check=True, cwd=env["BENCH_CWD"]).stdout)
    have = {r["id"] for r in rows}
    lost = sum(f"w{k}_{i}" not in have for k in range(n) for i in range(writes))
    return lost, n * writes / took


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="an earlier checkout, run side by side")
    parser.add_argument("--objects", type=int, default=1000)
    parser.add_argument("--writes", type=int, default=10)
    parser.add_argument("--no-servers", action="store_true")
    args = parser.parse_args()
    trees = [("this tree", None)] + ([("baseline", args.baseline)] if args.baseline else [])
    rows: list[tuple[str, str, dict[str, float]]] = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        big = tmp / "big.json"
        big.write_text(scene(args.objects))
        objects = json.loads(big.read_text())["objects"]
        servers = []
        if not args.no_servers:
            servers.append(oxigraph(tmp))
            try:
                servers.append(virtuoso(tmp))
            except FileNotFoundError as exc:
                print(f"(virtuoso skipped: {exc})", file=sys.stderr)
        try:
            for label, tree in trees:
                env = env_of(tree, tmp / f"cache-{label.replace(' ', '-')}")
                follow = tree is None or (tree / "pmk_cli" / "assertion" / "follow.py").exists()
                kbs = [("file", str(tmp / f"{label}.kb"))] + [(s.name, s.url) for s in servers]
                for (name, kb), srv in zip(kbs, [None, *servers]):
                    if srv is not None:
                        srv.clear()
                    first = pmk(env, "assert", str(big), "--kb", kb)
                    got = loop(env, kb, objects, args.writes, tmp, follow) | {"first assert": first}
                    if srv is not None:
                        srv.clear()
                        pmk(env, "assert", str(ROOT / "scenes" / "serve-wineglass.yaml"), "--kb", kb)
                        one = writers(env, kb, 1, args.writes)[1]
                        lost, rate = writers(env, kb, 5, args.writes)
                        got |= {"1 writer commits/s": one, "5 writers commits/s": rate, "5 writers lost": lost}
                    rows.append((label, name, got))
                    print(label, name, {k: round(v, 3) for k, v in got.items()}, file=sys.stderr, flush=True)
        finally:
            for srv in servers:
                srv.stop()
    keys = sorted({k for *_, got in rows for k in got})
    names = sorted({n for _, n, _ in rows}, key=["file", "oxigraph", "virtuoso"].index)
    print(f"{'measure (s, unless a rate)':28}" + "".join(f"{n + ' ' + lab.split()[0]:>18}" for n in names for lab, *_ in trees))
    for key in keys:
        cells = []
        for n in names:
            for lab, _ in trees:
                v = next((got.get(key) for lb, nm, got in rows if lb == lab and nm == n), None)
                cells.append(f"{v:18.3f}" if isinstance(v, float) else f"{'' if v is None else v:>18}")
        print(f"{key:28}" + "".join(cells))


if __name__ == "__main__":
    main()
