"""The shared KB under the faults of a real lab, on both servers: five robots (processes, each
with its own cache directory, as on five machines) write at once; writers are killed with
SIGKILL at random moments and start again; the server itself is killed mid-write and comes
back; a plain SPARQL client reads all the while. Nothing a writer was told is committed is
lost, no client ever reads a staged or half-done write, and at the end a machine that never
saw the KB reads it whole and `pmk kb check` passes. (A long run: `pytest -m long`.)"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time

import pytest
from servers import Machine

from pmk_cli.errors import KBError
from pmk_cli.storage.remote import store as remote
from pmk_cli.storage.remote.http import Endpoint

pytestmark = pytest.mark.long

ROBOTS, WRITES, KILLS = 5, 16, 12
ON = "https://w3id.org/pmk#on"
FAST = {"PMK_KB_LEASE": "2", "PMK_LOCK_TIMEOUT": "60", "PMK_KB_TIMEOUT": "20"}
# One robot: writes its cups from index argv[2] on, one per write, moving each onto the other
# table on the next write, and prints "committed <id> <table>" once a write returned.
WRITER = """
import json, sys
from pmk_cli.assertion.scenes import assert_data
from pmk_cli.errors import PmkError
url, who, start, n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
tables = {"mainTable": [0.3, -0.25, 0.05], "servingTable": [0.4, 0.45, 0.1]}
for i in range(start, n):
    table = ("mainTable", "servingTable")[i % 2]
    objects = [{"id": f"{who}c{i}", "class": "Cup", "pose": {"position": tables[table]}}]
    if i:  # and the last one moves
        objects.append({"id": f"{who}c{i - 1}", "class": "Cup", "pose": {"position": tables[table]}})
    try:
        assert_data(url, [(f"{who}{i}.json", json.dumps({"pmk": 1, "lab": "ioc-lab", "objects": objects}).encode())])
    except PmkError as exc:
        print("failed", i, str(exc).splitlines()[0], flush=True)
        continue
    print("committed", i, table, flush=True)
"""


class Robot:
    def __init__(self, name: str, url: str, root) -> None:
        self.name, self.url, self.next = name, url, 0
        self.env = {**os.environ, **FAST, "XDG_CACHE_HOME": str(root / name)}
        self.committed: dict[int, str] = {}
        self.proc: subprocess.Popen | None = None
        self.killed = False  # the last process was killed (else it must have ended with 0)
        self.lock = threading.Lock()

    def start(self) -> None:
        self.killed = False
        self.proc = subprocess.Popen([sys.executable, "-c", WRITER, self.url, self.name, str(self.next), str(WRITES)],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=self.env,
                                     cwd=tempfile.gettempdir())
        threading.Thread(target=self._read, args=(self.proc,), daemon=True).start()

    def _read(self, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            word, i, rest = line.split(" ", 2)
            with self.lock:
                if word == "committed":
                    self.committed[int(i)] = rest.strip()
                self.next = max(self.next, int(i) + 1)

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        if self.running():
            os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            self.killed = True
            with self.lock:  # the write under way when it died: its outcome is unknown, go on after it
                self.next += 1


def _snapshots(url: str, stop: threading.Event, seen: list, bad: list) -> None:
    """A plain client: one query per snapshot, every cup's pmk:on in every public graph, and
    anything under a staging predicate outside the staging graphs."""
    endpoint = Endpoint.at(url)
    query = (f'SELECT ?g ?s ?o ?p WHERE {{ GRAPH ?g {{ ?s ?p ?o }} FILTER(?p = <{ON}> && CONTAINS(STR(?s), "c") '
             f'|| STRSTARTS(STR(?p), "{remote.STAGED_P}") && !STRSTARTS(STR(?g), "{remote.STAGING}") '
             f'|| ?p = {remote.GENERATION}) }}')
    while not stop.is_set():
        try:
            rows = endpoint.rows(query)
        except KBError:  # the server is down for a moment
            time.sleep(0.2)
            continue
        seen.append(len(rows))
        ons: dict[tuple[str, str], set[str]] = {}
        generation = sorted(r["o"] for r in rows if r["p"] == remote.GENERATION[1:-1])  # said with a finding: which state it was
        for r in rows:
            if r["p"] == remote.GENERATION[1:-1]:
                continue
            if r["p"] != ON:
                bad.append(("a staged fact outside staging", r))
            elif "/graph/" in r["g"] and "pmk-private" not in r["g"]:
                ons.setdefault((r["g"], r["s"]), set()).add(r["o"])
        bad.extend(("on two tables at once", k, v, generation) for k, v in ons.items() if len(v) > 1)
        time.sleep(0.05)


def test_five_robots_killed_writers_and_a_crashed_server_lose_nothing(server, tmp_path, scene_file):
    server.clear()
    url = server.url
    first = Machine(tmp_path / "first", url, **FAST)("assert", scene_file("serve-wineglass"))
    assert first.returncode == 0, first.stderr
    robots = [Robot(f"r{k}", url, tmp_path) for k in range(ROBOTS)]
    stop, seen, bad = threading.Event(), [], []
    reader = threading.Thread(target=_snapshots, args=(url, stop, seen, bad), daemon=True)
    reader.start()
    rng = random.Random(34)
    for robot in robots:
        robot.start()
    kills = 0
    events = ["kill"] * KILLS
    events.insert(KILLS // 2, "crash")  # the server dies halfway, writers and all
    for event in events:
        for robot in robots:
            if not robot.running() and robot.next < WRITES:  # a killed robot starts again (a machine reboots)
                robot.start()
        time.sleep(rng.uniform(0.3, 1.2))
        alive = [r for r in robots if r.running()]
        if event == "crash":
            server.crash_and_restart(down=1.0)
        elif alive:
            rng.choice(alive).kill()
            kills += 1
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and any(r.running() or r.next < WRITES for r in robots):
        for robot in robots:
            if not robot.running() and robot.next < WRITES:
                robot.start()
        time.sleep(0.2)
    stop.set()
    reader.join(10)
    for robot in robots:
        assert robot.proc.wait(60) == 0 or robot.killed, robot.proc.stderr.read()
    assert kills >= KILLS // 2
    assert bad == []
    assert len(seen) > 20  # the plain client kept looking (50-150 snapshots; fewer on a loaded machine)
    # a machine that never saw the KB: every acknowledged write is there; a cup whose move was
    # acknowledged is where the move put it, and every cup is on exactly one table
    fresh = Machine(tmp_path / "fresh", url, **FAST)
    objects = {o["id"] for o in json.loads(fresh("list", "objects", "--json").stdout)}
    on: dict[str, set[str]] = {}
    for f in json.loads(fresh("query", "spatial", "--relation", "on", "--json").stdout):
        on.setdefault(f["subject"], set()).add(f["object"])
    assert [(r.name, i) for r in robots for i in r.committed if f"{r.name}c{i}" not in objects] == []
    for robot in robots:
        for i, table in robot.committed.items():
            assert len(on[f"{robot.name}c{i}"]) == 1
            if i > 0:
                assert on[f"{robot.name}c{i - 1}"] == {table}, (robot.name, i)
    checked = fresh("kb", "check")
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert Machine(None, url, **FAST).answers() == fresh.answers() == Machine(tmp_path / "r0", url, **FAST).answers()
