"""The knowledge base on real SPARQL servers against the embedded file, side by side (not a test).

    python bench/server_kb.py            # Oxigraph server; Virtuoso too where virtuoso-t is installed

Rows: a query's whole process (file vs Oxigraph server); 1,000 objects asserted into a fresh KB
(file, Oxigraph, Virtuoso); two writer processes x 20 asserts each on one server KB: updates
lost (must be 0) and writes redone after a conflict.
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
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))
from run import scene  # noqa: E402
from servers import WRITER, oxigraph, virtuoso  # noqa: E402

PMK = [sys.executable, "-m", "pmk_cli"]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab
SCENE = str(ROOT / "scenes" / "serve-wineglass.yaml")
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?a <https://w3id.org/pmk#on> ?b }"


def timed(args, n=1):
    out = []
    for _ in range(n):
        start = time.perf_counter()
        subprocess.run(PMK + args, check=True, stdout=subprocess.DEVNULL, env=ENV)
        out.append(time.perf_counter() - start)
    return statistics.median(out)


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        servers = [oxigraph(tmp)]
        try:
            servers.append(virtuoso(tmp))
        except FileNotFoundError as exc:
            print(f"(virtuoso skipped: {exc})", file=sys.stderr)
        try:
            kb = str(tmp / "f.kb")
            timed(["assert", SCENE, "--kb", kb])
            ox = servers[0]
            timed(["assert", SCENE, "--kb", ox.url])
            for name, args in (("query spatial --json", ["query", "spatial", "--json"]),
                               ("reach wineglass01 --json", ["reach", "wineglass01", "--json"]),
                               ("query sparql COUNT", ["query", "sparql", COUNT])):
                timed(args + ["--kb", kb]), timed(args + ["--kb", ox.url])  # warm both
                f, s = [], []
                for _ in range(7):  # alternated, so that both see the same machine
                    f.append(timed(args + ["--kb", kb]))
                    s.append(timed(args + ["--kb", ox.url]))
                rows.append((f"{name} (serve-wineglass)", statistics.median(s), "file KB", statistics.median(f)))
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
