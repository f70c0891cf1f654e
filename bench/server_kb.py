"""The knowledge base on real SPARQL servers against the embedded file, side by side (not a test).

    python bench/server_kb.py                          # Oxigraph server; Virtuoso too where virtuoso-t is installed
    python bench/server_kb.py --baseline /tmp/base     # the reads of an earlier checkout too, same run
    python bench/server_kb.py --baseline /tmp/base --reads --rounds 15   # the reads only
    (git worktree add /tmp/base <commit> makes the baseline)

Rows: a query's whole process (file vs Oxigraph server, warm replica), per tree, the trees and
the two KBs alternated round by round so that all four see the same machine (each tree has its
own file KB, Oxigraph server and cache, and runs in its own folder with PYTHONPATH=the tree, as
bench/stream.py); then, for this tree, 1,000 objects asserted into a fresh KB (file, Oxigraph,
Virtuoso) and two writer processes x 20 asserts each on one server KB: updates lost (must be 0)
and writes redone after a conflict.
"""

import argparse
import json
import os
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
from servers import WRITER, oxigraph, virtuoso  # noqa: E402

PMK = [sys.executable, "-m", "pmk_cli"]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab
SCENE = str(ROOT / "scenes" / "serve-wineglass.yaml")
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?a <https://w3id.org/pmk#on> ?b }"


READS = (("query spatial --json", ["query", "spatial", "--json"]),
         ("reach wineglass01 --json", ["reach", "wineglass01", "--json"]),
         ("query sparql COUNT", ["query", "sparql", COUNT]))


def timed(args, n=1, env=None, cwd=None):
    out = []
    for _ in range(n):
        start = time.perf_counter()
        subprocess.run(PMK + args, check=True, stdout=subprocess.DEVNULL, env=env or ENV, cwd=cwd)
        out.append(time.perf_counter() - start)
    return statistics.median(out)


def tree_env(tree: Path, cache: Path) -> dict[str, str]:
    """A tree's pmk processes: PYTHONPATH=the tree, run in its folder, its own cache."""
    env = ENV | {"PYTHONPATH": str(tree), "XDG_CACHE_HOME": str(cache), "PMK_KB_TIMEOUT": "600"}
    got = subprocess.run([sys.executable, "-c", "import pmk_cli; print(pmk_cli.__file__)"], env=env, cwd=tree,
                         capture_output=True, text=True, check=True).stdout
    assert Path(got.strip()).resolve().is_relative_to(tree.resolve()), (tree, got)  # the tree measured is the tree named
    return env


def reads(trees: list[tuple[str, Path]], tmp: Path, rounds: int) -> list[tuple[str, str, float, float]]:
    """(tree, row, server s, file s): medians of whole processes, every tree's file and server
    KB alternated round by round."""
    places = []
    for label, tree in trees:
        env = tree_env(tree, tmp / f"cache-{label}")
        home = tmp / f"server-{label}"
        home.mkdir()
        srv = oxigraph(home)
        kb = str(tmp / f"{label}.kb")
        for target in (kb, srv.url):
            timed(["assert", str(tree / "scenes" / "serve-wineglass.yaml"), "--kb", target], env=env, cwd=tree)
        places.append((label, tree, env, srv, kb))
    out = []
    try:
        for name, args in READS:
            got: dict[tuple[str, str], list[float]] = {}
            for r in range(rounds + 1):  # round 0 warms bytecode and the replica: not counted
                for label, tree, env, srv, kb in places:
                    for kind, target in (("file", kb), ("server", srv.url)):
                        took = timed(args + ["--kb", target], env=env, cwd=tree)
                        if r:
                            got.setdefault((label, kind), []).append(took)
            for label, *_ in places:
                out.append((label, f"{name} (serve-wineglass)", statistics.median(got[label, "server"]),
                            statistics.median(got[label, "file"])))
                print(f"{label}: {name}: server {out[-1][2] * 1000:.0f} ms, file {out[-1][3] * 1000:.0f} ms", file=sys.stderr, flush=True)
    finally:
        for *_, srv, _kb in places:
            srv.stop()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="an earlier checkout, whose reads are run side by side")
    parser.add_argument("--rounds", type=int, default=7, help="rounds of the reads (default 7)")
    parser.add_argument("--reads", action="store_true", help="the reads only")
    opts = parser.parse_args()
    trees = [("this", ROOT)] + ([("baseline", opts.baseline.resolve())] if opts.baseline else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        got = reads(trees, tmp, opts.rounds)
        print(f"{'read (whole process, warm replica)':44} {'tree':>9} {'server':>9} {'file KB':>9} {'ratio':>7}")
        for label, name, a, b in got:
            print(f"{name:44} {label:>9} {a * 1000:7.0f}ms {b * 1000:7.0f}ms {a / b:7.2f}")
        if opts.reads:
            return
        servers = [oxigraph(tmp)]
        try:
            servers.append(virtuoso(tmp))
        except FileNotFoundError as exc:
            print(f"(virtuoso skipped: {exc})", file=sys.stderr)
        try:
            big = tmp / "big.json"
            big.write_text(scene(1000))
            base = tmp / "t.kb"
            subprocess.run(PMK + ["kb", "init", "--kb", str(base)], check=True, stdout=subprocess.DEVNULL, env=ENV)
            files = []
            for i in range(3):
                k = tmp / f"b{i}.kb"
                k.write_bytes(base.read_bytes())
                files.append(timed(["assert", str(big), "--kb", str(k)]))
            file_assert = statistics.median(files)
            for srv in servers:
                srv.clear()
                subprocess.run(PMK + ["kb", "init", "--kb", srv.url], check=True, stdout=subprocess.DEVNULL, env=ENV)
                rows.append((f"assert 1,000 objects into {srv.name}", timed(["assert", str(big), "--kb", srv.url]),
                             "into a file KB", file_assert))
            for srv in servers:
                srv.clear()
                subprocess.run(PMK + ["assert", SCENE, "--kb", srv.url], check=True, stdout=subprocess.DEVNULL, env=ENV)
                start = time.perf_counter()
                procs = [subprocess.Popen([sys.executable, "-c", WRITER, srv.url, who, "20"], stdout=subprocess.PIPE, text=True, env=ENV, cwd=tmp)
                         for who in "ab"]
                conflicts = sum(int(p.communicate()[0].split()[-1]) for p in procs)
                took = time.perf_counter() - start
                got = json.loads(subprocess.run(PMK + ["query", "sparql", "--json", "--kb", srv.url,
                                                       "SELECT ?x WHERE { GRAPH <https://w3id.org/pmk/graph/asserted> { ?x a ?c } }"],
                                                capture_output=True, text=True, env=ENV, check=True).stdout)
                names = {r["x"].rsplit("#", 1)[1] for r in got}
                lost = sum(f"{w}{i}" not in names for w in "ab" for i in range(20))
                print(f"two writers x 20 asserts on {srv.name}: lost {lost} of 40, {conflicts} writes redone after a conflict, {took:.1f} s")
        finally:
            for srv in servers:
                srv.stop()
    print(f"{'measure':44} {'server':>9} {'baseline':>9} {'ratio':>7}  baseline")
    for name, a, base_name, b in rows:
        print(f"{name:44} {a * 1000:7.0f}ms {b * 1000:7.0f}ms {a / b:7.2f}  {base_name}")


if __name__ == "__main__":
    main()
