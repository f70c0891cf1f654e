"""One writer at a time on a server KB: a lease, held from before the write reads the KB until
it has committed, renewed while the writer lives, so that a writer that died blocks the
others for seconds (PMK_KB_LEASE, default 10), not minutes.

A conditional ``DELETE/INSERT … WHERE`` alone does not serialise writers: servers such as
Oxigraph run concurrent updates on snapshots, and both see, delete and replace the same
triple. Inserts are never lost, though, and a read after a commit sees it: each writer inserts
its claim, then reads every claim; one that sees another live claim withdraws and tries again
after a random pause, so at most one holds the lease. A claim is dead when its own time is
older than the lease, or when it has not changed (renewals rewrite its time) for the lease's
length as this machine's clock counts: clocks of different machines need not agree.

A writer must be able to take back what it writes (its claim, a big write's staging): the
first claim a process makes on a server is sent after a DELETE of itself, in one request, so
that a server that takes inserts but refuses deletes (Virtuoso with EXECUTE grants and no
SPARQL_UPDATE role: "No SPARQL_UPDATE permission to use RDF loader") refuses before anything
of pmk is on it.
"""

from __future__ import annotations

import os
import random
import socket
import threading
import time
from dataclasses import dataclass, field

from pmk_cli.errors import Busy, KBError, PmkError
from pmk_cli.storage.lock import LOCK_TIMEOUT_S
from pmk_cli.storage.remote.http import Endpoint, ServerError

LEASE_S = float(os.environ.get("PMK_KB_LEASE", "10"))
_deletes_seen: set[str] = set()  # update URLs that took this process's DELETE (the first claim's check)


def left_behind(exc: BaseException, things: list[str], refusal: KBError | None) -> None:
    """Add to a write's error what it could not take back from the server, and why; said
    truthfully, with who removes it."""
    if not things or not isinstance(exc, PmkError):
        return
    if refusal is not None and refusal.message != exc.message:
        why = refusal.message
    else:
        why = "the server refused that too" if refusal is None or isinstance(refusal, ServerError) else "the server was out of reach"
    exc.message = f"{exc.message}; pmk could not remove what it had put on the server ({', '.join(things)}): {why}"
    exc.args = (exc.message,)
    exc.hint = ((exc.hint + "; ") if exc.hint else "") + (
        "what was left is never read as knowledge, and the next pmk write that may delete on the server removes it "
        f"(a lease claim once it is {LEASE_S:g} s old, PMK_KB_LEASE)")


def literal(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass
class Seen:
    """What the read that granted the lease saw besides the claims (one request, not three)."""

    generation: str | None = None
    staging: list[str] = field(default_factory=list)  # the staging markers of writers that died


class Lease:
    def __init__(self, endpoint: Endpoint, private: str, kb: str, lease: str, staged: str, generation: str) -> None:
        self.endpoint, self.private, self.kb, self.predicate = endpoint, private, kb, lease
        self.staged, self.generation_p = staged, generation
        self.who = f"{socket.gethostname()}:{os.getpid()}"
        self.ident = f"{random.getrandbits(48):012x}"
        self.claim: str | None = None
        self.first_seen: dict[str, float] = {}
        self.guard = threading.Lock()  # a renewal never runs while the commit request is sent
        self.stop = threading.Event()
        self.thread: threading.Thread | None = None

    # ---- the claim triple --------------------------------------------------------------
    def _claim_text(self) -> str:
        return f"{self.ident} {time.time():.3f} {self.who}"

    def triple(self, claim: str | None = None) -> str:
        return f"{self.kb} {self.predicate} {literal(claim or self.claim or '')}"

    def _graph(self, triples: str) -> str:
        return f"GRAPH <{self.private}> {{ {triples} }}"

    def _dead(self, claim: str) -> bool:
        parts = claim.split(" ")
        try:
            stamp = float(parts[1])
        except (IndexError, ValueError):
            return True
        seen = self.first_seen.setdefault(claim, time.monotonic())
        return time.time() - stamp > LEASE_S or time.monotonic() - seen > LEASE_S

    def _read(self) -> tuple[list[str], Seen]:
        rows = self.endpoint.rows(f"SELECT ?c ?m ?gen WHERE {{ GRAPH <{self.private}> {{ {{ {self.kb} {self.predicate} ?c }} UNION "
                                  f"{{ {self.kb} {self.staged} ?m }} UNION {{ {self.kb} {self.generation_p} ?gen }} }} }}")
        claims = [r["c"] for r in rows if "c" in r]
        seen = Seen(next((r["gen"] for r in rows if "gen" in r), None), [r["m"] for r in rows if "m" in r])
        return claims, seen

    # ---- taking and giving back -------------------------------------------------------
    def acquire(self) -> Seen:
        """Wait (at most PMK_LOCK_TIMEOUT) until this process holds the lease; what the
        granting read saw. Claims of dead writers are deleted on the way."""
        deadline, pause = time.monotonic() + LOCK_TIMEOUT_S, 0.01
        while True:
            claims, _ = self._read()  # wait without writing while another writer is live
            live = [c for c in claims if not self._dead(c)]
            dead = [c for c in claims if c not in live]
            if dead:
                self.endpoint.update(f"DELETE DATA {{ {self._graph(' . '.join(self.triple(c) for c in dead))} }}")
            if not live:
                self.claim = self._claim_text()
                mine = self._graph(self.triple())
                check = "" if self.endpoint.update_url in _deletes_seen else f"DELETE DATA {{ {mine} }} ;\n"
                try:
                    self.endpoint.update(f"{check}INSERT DATA {{ {mine} }}")
                except ServerError:
                    self.claim = None  # refused: nothing of it applied
                    raise
                _deletes_seen.add(self.endpoint.update_url)
                try:
                    claims, seen = self._read()
                    if not [c for c in claims if c != self.claim and not self._dead(c)]:
                        self._start_renewing()
                        return seen
                    self.endpoint.update(f"DELETE DATA {{ {mine} }}")
                except BaseException as exc:
                    failed = self.release()
                    left_behind(exc, ["its lease claim"] if failed else [], failed)
                    raise
                self.claim = None
            if time.monotonic() > deadline:
                holder = live[0].split(" ", 2)[2] if live else "another writer"
                raise Busy(f"{self.endpoint.url} is being written by {holder} (waited {LOCK_TIMEOUT_S:g} s)",
                           hint="wait for it to finish and try again (PMK_LOCK_TIMEOUT sets the wait; a writer that died "
                                f"is passed after PMK_KB_LEASE, {LEASE_S:g} s)")
            time.sleep(random.uniform(pause / 2, pause))
            # at most 50 ms between looks: a write of a few objects holds the lease ~100 ms, and
            # waiters that looked every 250 ms left it idle between writers (5 writers made
            # fewer commits per second than one); a look is one small SELECT
            pause = min(pause * 1.5, 0.05)

    def _start_renewing(self) -> None:
        self.stop.clear()
        self.thread = threading.Thread(target=self._renew, name="pmk-lease", daemon=True)
        self.thread.start()

    def _renew(self) -> None:
        while not self.stop.wait(LEASE_S / 4):
            with self.guard:
                if self.claim is None or self.stop.is_set():
                    return
                fresh = self._claim_text()
                try:
                    self.endpoint.update(f"DELETE DATA {{ {self._graph(self.triple())} }} ; "
                                         f"INSERT DATA {{ {self._graph(self.triple(fresh))} }}")
                    self.claim = fresh
                except KBError:
                    pass  # the server is away: the commit's guard (the claim) decides

    def release(self) -> KBError | None:
        """Give the lease back; the error if the claim could not be deleted (an unreachable
        server lets it expire; the next writer deletes it)."""
        self.stop.set()
        with self.guard:
            claim, self.claim = self.claim, None
        if self.thread is not None:
            self.thread.join(timeout=1)
            self.thread = None
        if claim is not None:
            try:
                self.endpoint.update(f"DELETE DATA {{ {self._graph(self.triple(claim))} }}")
            except KBError as exc:
                return exc
        return None
