"""Real SPARQL 1.1 servers for the tests, each started on a free loopback port and stopped
after: Oxigraph server (PyPI `oxigraph`, in the test extra) and Virtuoso open source (Debian
`virtuoso-opensource`, which .ci/run installs; its tests skip where it is missing), with the
test ini below or with the ini Debian ships (:func:`virtuoso` ``debian=True``)."""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

from pmk_cli.storage.dataset import DEFAULT
from pmk_cli.storage.protocol import GRAPH_IRI
from pmk_cli.storage.remote import store as remote
from pmk_cli.storage.remote.store import PRIVATE, STAGING

VIRTUOSO_INI = """[Database]
DatabaseFile = {d}/db.db
ErrorLogFile = {d}/db.log
LockFile = {d}/db.lck
TransactionFile = {d}/db.trx
xa_persistent_file = {d}/db.pxa
Striping = 0
TempStorage = TempDatabase
[TempDatabase]
DatabaseFile = {d}/temp.db
TransactionFile = {d}/temp.trx
[Parameters]
ServerPort = 127.0.0.1:{isql}
DisableUnixSocket = 1
DirsAllowed = .
VADInstallDir =
NumberOfBuffers = 20000
MaxDirtyBuffers = 12000
[HTTPServer]
ServerPort = 127.0.0.1:{http}
ServerThreads = 8
[SPARQL]
ResultSetMaxRows = 1000000
MaxQueryExecutionTime = 120
"""


# One writer process: `python -c WRITER KB NAME N` asserts N cups, one per write, each its own
# id, and prints how many of its writes were redone after a conflict.
WRITER = """
import json, sys
from pmk_cli.assertion.scenes import assert_data
from pmk_cli.storage import backends
url, who, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
for i in range(n):
    scene = {"pmk": 1, "objects": [{"id": f"{who}{i}", "class": "Cup",
             "pose": {"position": [0.2 + 0.025 * i, -0.3 if who == "a" else 0.3, 0.04]}}]}
    assert_data(url, [(f"{who}{i}.json", json.dumps(scene).encode())])
print(backends.conflicts)
"""


# What every machine's answers are compared by (Machine.answers).
READS = [["list", "objects"], ["query", "spatial"], ["query", "features", "wineglass01"], ["reach", "wineglass01"],
         ["feasible", "can01"], ["kb", "check"]]


class Machine:
    """pmk as run on one computer: its own cache directory (None: no local copy at all)."""

    def __init__(self, root: Path | None, url: str, **env: str) -> None:
        self.url = url
        self.env = {**os.environ, **env}
        if root is None:
            self.env["PMK_KB_REPLICA"] = "off"
        else:
            root.mkdir(parents=True, exist_ok=True)
            self.env["XDG_CACHE_HOME"] = str(root)

    def __call__(self, *args: str) -> subprocess.CompletedProcess:
        pmk = str(Path(sys.executable).with_name("pmk"))  # the installed command, run outside the source tree
        return subprocess.run([pmk, *args, "--kb", self.url], capture_output=True, text=True, env=self.env, timeout=300,
                              cwd=tempfile.gettempdir())

    def answers(self) -> dict[str, object]:
        out = {}
        for args in READS:
            done = self(*args, "--json")
            assert done.returncode in (0, 1), (args, done.stderr)
            out[" ".join(args)] = (done.returncode, without_kb(json.loads(done.stdout)))
        return out


def without_kb(data):
    """An answer without what differs between two places of the same KB (its location, the time)."""
    if isinstance(data, dict):
        return {k: without_kb(v) for k, v in data.items() if k not in ("kb", "seconds")}
    if isinstance(data, list):
        return [without_kb(v) for v in data]
    return data


def leftovers(url: str) -> list[str]:
    """What writers left of pmk's own on the server: lease claims, staging markers, staging graphs."""
    from pmk_cli.storage.remote.http import Endpoint

    endpoint = Endpoint.at(url)
    graphs = [r["g"] for r in endpoint.rows(f'SELECT DISTINCT ?g WHERE {{ GRAPH ?g {{ ?s ?p ?o }} '
                                            f'FILTER(STRSTARTS(STR(?g), "{STAGING}")) }}')]
    marks = [r["m"] for r in endpoint.rows(f"SELECT ?m WHERE {{ GRAPH <{PRIVATE}> {{ {remote.KB_NODE} ?p ?m "
                                           f"VALUES ?p {{ {remote.STAGED} {remote.LEASE} }} }} }}")]
    return graphs + marks


def pmk_facts(url: str) -> int:
    """How many triples the server holds in pmk's graphs (https://w3id.org/pmk/...)."""
    from pmk_cli.storage.remote.http import Endpoint

    rows = Endpoint.at(url).rows('SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } '
                                 'FILTER(STRSTARTS(STR(?g), "https://w3id.org/pmk/")) }')
    return int(rows[0]["n"])


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(url: str, proc: subprocess.Popen, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"the server exited with {proc.returncode}")
        try:
            query = urllib.parse.urlencode({"query": "ASK {}"})
            with urllib.request.urlopen(f"{url}?{query}", timeout=2):
                return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"{url} did not answer in {seconds} s")


class Server:
    def __init__(self, name: str, url: str, proc: subprocess.Popen, sql: list[str] | None = None,
                 command: list[str] | None = None, cwd: Path | None = None) -> None:
        self.name, self.url, self.proc = name, url, proc
        self.isql = sql  # Virtuoso: the isql command line that logs in as dba (statements follow it)
        self.command, self.cwd = command, cwd  # how it was started (crash_and_restart)

    def crash_and_restart(self, down: float = 1.0) -> None:
        """The server dies as a machine loses power (SIGKILL), and comes back on the same
        port and database after ``down`` seconds."""
        assert self.command is not None
        self.proc.kill()
        self.proc.wait()
        time.sleep(down)
        self.proc = subprocess.Popen(self.command, cwd=self.cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _wait(self.url, self.proc, 120)

    def sql(self, *statements: str) -> None:
        """Run SQL statements as Virtuoso's dba (its isql port, on loopback)."""
        assert self.isql is not None, f"{self.name} has no SQL shell"
        for statement in statements:
            subprocess.run([*self.isql, f"exec={statement}"], check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=60)

    def update(self, text: str) -> None:
        from pmk_cli.storage.remote.http import Endpoint

        Endpoint.at(self.url).update(text)

    def clear(self) -> None:
        """Drop pmk's graphs (not DROP ALL: Virtuoso keeps its own system graphs)."""
        from pmk_cli.storage.remote.http import Endpoint

        endpoint = Endpoint.at(self.url)
        staging = [r["g"] for r in endpoint.rows(
            f'SELECT DISTINCT ?g WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(STRSTARTS(STR(?g), "{STAGING}")) }}')]
        graphs = [PRIVATE, *DEFAULT, *GRAPH_IRI.values(), *staging]
        endpoint.update(" ;\n".join(f"DROP SILENT GRAPH <{g}>" for g in graphs))

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def oxigraph(root: Path) -> Server:
    exe = shutil.which("oxigraph")
    if exe is None:
        raise FileNotFoundError("oxigraph (pip install oxigraph)")
    port = free_port()
    command = [exe, "serve", "--location", str(root / "oxigraph"), "--bind", f"127.0.0.1:{port}"]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}/query"
    _wait(url, proc, 20)
    return Server("oxigraph", url, proc, command=command)


DEBIAN_INI = Path("/etc/virtuoso-opensource-7/virtuoso.ini")
DEBIAN_DB = "/var/lib/virtuoso-opensource-7/db"
# the set-up docs/shared-kb.md gives for anonymous writes through /sparql (loopback only)
GRANT_UPDATE = 'GRANT SPARQL_UPDATE TO "SPARQL";'


def debian_ini(home: Path, isql: int, http: int) -> str:
    """Debian's /etc/virtuoso-opensource-7/virtuoso.ini as the package ships it, with only its
    database folder and ports changed (HOME, loopback): what a user who installed the package
    runs, its [SPARQL] and [Parameters] limits among it."""
    text = DEBIAN_INI.read_text().replace(DEBIAN_DB, str(home))
    for section, port in (("Parameters", isql), ("HTTPServer", http)):
        text, n = re.subn(rf"(?ms)^(\[{section}\].*?^ServerPort\s*=\s*)\S+", rf"\g<1>127.0.0.1:{port}", text, count=1)
        assert n == 1, f"no ServerPort in [{section}] of {DEBIAN_INI}"
    return text


def virtuoso(root: Path, debian: bool = False, setup: tuple[str, ...] = (GRANT_UPDATE,)) -> Server:
    """Virtuoso on a fresh database in ROOT: the test ini (or Debian's, ``debian``), then the
    SQL statements of ``setup`` run as dba (by default anonymous SPARQL may update: a test
    server on loopback; docs/shared-kb.md, "Setting up a server")."""
    exe = shutil.which("virtuoso-t")
    isql_exe = shutil.which("isql-vt") or shutil.which("isql")
    if exe is None or isql_exe is None:
        raise FileNotFoundError("virtuoso-t (apt-get install virtuoso-opensource)")
    if debian and not DEBIAN_INI.exists():
        raise FileNotFoundError(f"{DEBIAN_INI} (apt-get install virtuoso-opensource)")
    home = root / "virtuoso"
    home.mkdir()
    isql, http = free_port(), free_port()
    ini = debian_ini(home, isql, http) if debian else VIRTUOSO_INI.format(d=home, isql=isql, http=http)
    (home / "virtuoso.ini").write_text(ini)
    command = [exe, "+foreground", "+configfile", str(home / "virtuoso.ini")]
    proc = subprocess.Popen(command, cwd=home, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{http}/sparql"
    try:
        _wait(url, proc, 60)
        server = Server("virtuoso", url, proc, [isql_exe, f"127.0.0.1:{isql}", "dba", "dba"], command, home)
        server.sql(*setup)
    except BaseException:
        proc.kill()
        raise
    return server
