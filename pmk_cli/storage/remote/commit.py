"""How a write reaches a server KB (:class:`Commit`, a part of :class:`store.RemoteStore`): the
one guarded update request that commits it, the staging of a write too big for one request, and
what a failed commit leaves — taken back, or said.

The commit request's first operation swaps the generation the write read for "pending" + its
own, if the writer's claim is still there; every later operation applies only while that holds;
the last two put the new generation in, then delete the pending one and the pieces the write
replaced. Readers see the KB before the request or after it (one transaction, on Oxigraph and
Virtuoso alike). A request that fails part-way is another matter on Virtuoso: its /sparql
endpoint commits the operations that ran before the one that failed. The generation read back
after a failure says how far the request got — the read one (nothing applied), still pending
(taken back, :meth:`Commit._undo`), the new one (applied; its last operation sent again).
"""

from __future__ import annotations

import time
from collections.abc import Iterator

from pmk_cli import commits
from pmk_cli.errors import KBError
from pmk_cli.storage.remote.http import Endpoint, ServerError
from pmk_cli.storage.remote.lease import Lease, Seen, literal

STORE = "https://w3id.org/pmk/store#"
PRIVATE = "https://w3id.org/pmk/graph/pmk-private"
STAGING = "https://w3id.org/pmk/graph/staging/"
STAGED_P = "https://w3id.org/pmk/staged/"  # a staged triple's predicate: this + the real one's IRI
KB_NODE, GENERATION, DATA, STAGED, LEASE, MANIFEST = (
    f"<{STORE}{x}>" for x in ("kb", "generation", "data", "staging", "lease", "manifest"))
SETTLE_S = 15.0  # how long a write whose commit was cut off keeps asking the server what happened
PENDING = "pending "  # the generation during a commit request: "pending <the new one>"
STATEMENT = 1000  # triples per request after Virtuoso refused one as too long (SP030/SP031)


class Commit:
    """The commit of a :class:`store.RemoteStore` write (its endpoint, lease, path, the
    generation it read)."""

    endpoint: Endpoint
    lease: Lease | None
    path: object
    read_generation: str | None
    seen: Seen
    batch: int  # triples per staging request, cut while the server refuses
    left: list[str]  # what of this write the server would not take back (for the error)
    refusal: KBError | None  # why
    refused: ServerError | None  # the commit request the server refused as too big

    def _generation_rows(self) -> list[dict[str, str]]:
        """The generation triples' solutions. Virtuoso, read while another client's commit
        runs, may answer one with ?gen unbound (seen once in CI: a KeyError of `kb check`
        beside three writers): such an answer is asked again, and its unbound rows dropped
        (replica.listing's readers skip them too)."""
        query = f"SELECT ?gen WHERE {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} ?gen }} }}"
        for _ in range(5):
            rows = self.endpoint.rows(query)
            if all("gen" in r for r in rows):
                return rows
            time.sleep(0.05)
        return [r for r in rows if "gen" in r]

    def _generation_on_server(self) -> str | None:
        rows = self._generation_rows()
        return rows[0]["gen"] if rows else None

    def _generations_on_server(self) -> set[str]:
        """Every generation triple's value (two only while, or after, a commit request failed
        between its last two operations)."""
        return {r["gen"] for r in self._generation_rows()}

    @staticmethod
    def _generation_is(value: str) -> str:
        return f"GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} {literal(value)} }}"

    def _guard(self, token: str) -> list[str]:
        """The request's first operation: the generation this write read becomes "pending"
        + its own, if the server still has it and this writer's claim is still there (a writer
        whose lease was taken as dead, or fenced after a cut-off commit, applies nothing)."""
        assert self.lease is not None
        ours = self._ours(token)
        claim = f"GRAPH <{PRIVATE}> {{ {self.lease.triple()} }}"
        if self.read_generation is None:
            return [f"INSERT {{ {ours} }} WHERE {{ {claim} FILTER NOT EXISTS {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {GENERATION} ?any }} }} }}"]
        read = self._generation_is(self.read_generation)
        return [f"DELETE {{ {read} }} INSERT {{ {ours} }} WHERE {{ {read} {claim} }}"]

    def _ours(self, token: str) -> str:
        """What every operation after the guard requires: this write's pending generation."""
        return self._generation_is(PENDING + token)

    def _finish(self, token: str, dead: list[str], manifest: str) -> tuple[str, str]:
        """The request's last two operations: the new generation inserted (once it is there,
        every operation before it ran: the write is applied), then the pending one and the
        pieces the write replaced deleted, and the new generation's manifest (every part's
        pieces: :func:`parts.manifest`) put in the old one's place. Until that last one ran,
        readers refuse the KB as half-written, so none reads a manifest of another generation."""
        pending = self._ours(token)
        done = f"INSERT {{ {self._generation_is(token)} }} WHERE {{ {pending} }}"
        old = f"GRAPH <{PRIVATE}> {{ {KB_NODE} {MANIFEST} ?m }}"
        delete, where = f"{pending} {old}", f"{pending} OPTIONAL {{ {old} }}"
        if dead:
            values = " ".join(f"<{x}>" for x in dead)
            delete += f" GRAPH <{PRIVATE}> {{ ?x {DATA} ?d }}"
            where += f" OPTIONAL {{ VALUES ?x {{ {values} }} GRAPH <{PRIVATE}> {{ ?x {DATA} ?d }} }}"
        return done, f"DELETE {{ {delete} }} INSERT {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {MANIFEST} {manifest} }} }} WHERE {{ {where} }}"

    def _commit_inline(self, token: str, adds: dict, dels: dict, dead: list[str], manifest: str) -> str:
        """The one request of a write small enough to carry its triples itself: nothing is staged."""
        ops = self._guard(token)
        ours = self._ours(token)
        ops += [f"DELETE {{ GRAPH <{g}> {{ {' '.join(lines)} }} }} WHERE {{ {ours} }}" for g, lines in sorted(dels.items()) if lines]
        ops += [f"INSERT {{ GRAPH <{g}> {{ {' '.join(lines)} }} }} WHERE {{ {ours} }}" for g, lines in sorted(adds.items()) if lines]
        return " ;\n".join([*ops, *self._finish(token, dead, manifest)])

    @staticmethod
    def _undo_inline(adds: dict, dels: dict) -> list[str]:
        """The requests that take back what an inline commit applied before it failed: what it
        added deleted, what it deleted put back (each request applies as a whole or not at all
        to what the KB holds: sending them again is harmless). A triple another client wrote
        that the commit added too is deleted with it."""
        out = [f"DELETE DATA {{ GRAPH <{g}> {{ {' '.join(batch)} }} }}" for g, lines in sorted(adds.items()) for batch in _batches(lines)]
        out += [f"INSERT DATA {{ GRAPH <{g}> {{ {' '.join(batch)} }} }}" for g, lines in sorted(dels.items()) for batch in _batches(lines)]
        # a small undo in one request: a plain client sees the write taken back at once
        return [" ;\n".join(out)] if out and sum(len(v) for v in (*adds.values(), *dels.values())) <= STATEMENT else out

    def _staged(self, token: str, adds: dict, dels: dict, dead: list[str], manifest: str) -> bool:
        """Upload into staging graphs, under STAGED_P predicates, then commit by one request."""
        stage = f"{STAGING}{token}/"
        targets = sorted(set(adds) | set(dels))
        slot = {g: i for i, g in enumerate(targets)}
        staged = {f"{stage}add/{slot[g]}": [_staged_line(x) for x in lines] for g, lines in adds.items() if lines}
        staged |= {f"{stage}del/{slot[g]}": [_staged_line(x) for x in lines] for g, lines in dels.items() if lines}
        marker = literal(" ".join([token, f"{time.time():.0f}", *staged]))
        try:
            self.endpoint.update(f"INSERT DATA {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} {marker} }} }}")
            self._upload(staged)
            ours = self._ours(token)
            # (one operation per graph and constant predicate instead of BIND is no faster: the
            # copy itself is the cost, 27 s for 377,000 triples on Virtuoso and Oxigraph alike)
            real = f'BIND(IRI(STRAFTER(STR(?q), "{STAGED_P}")) AS ?p)'
            copy = [(f"GRAPH <{g}> {{ ?s ?p ?o }}", f"{ours} GRAPH <{stage}{kind}/{i}> {{ ?s ?q ?o }} {real}", kind)
                    for kind, changes in (("del", dels), ("add", adds)) for i, g in enumerate(targets) if changes.get(g)]
            ops = [f"{'DELETE' if kind == 'del' else 'INSERT'} {{ {target} }} WHERE {{ {where} }}" for target, where, kind in copy]
            # undone: what was added deleted, then what was deleted put back, from the staging
            # graphs, in one request: a plain client never sees the old fact and the new at once
            # (a cup on two tables), as separate requests in the other order let it
            undo = [" ;\n".join(f"{'INSERT' if kind == 'del' else 'DELETE'} {{ {target} }} WHERE {{ {where} }}"
                                for target, where, kind in sorted(copy, key=lambda c: c[2] != "add"))]
            finish = self._finish(token, dead, manifest)
            # the guard names the claim as it is when the request is sent (_apply holds the
            # lease's guard from then on: a renewal in between had made it name a stale one)
            return bool(self._apply(lambda: " ;\n".join([*self._guard(token), *ops, *finish]), token, lambda: undo, finish[1]))
        finally:
            self._drop_staging(marker, list(staged), mine=True)

    def _apply(self, request, token: str, undo, cleanup: str, refused_ok: bool = False) -> bool | None:
        """Send the one request that commits; True when this write's generation is the
        server's after it, False when another writer's is (nothing applied), None when the
        server refused the request (``refused_ok``: too big; nothing applied).

        From the moment it is sent until the server's generation is read back, the outcome is
        unknown to this process (:mod:`commits`). A request cut off on the way (the
        connection dropped, the server killed) is settled: the writer's claim is deleted, so
        the request can no longer apply if it is still on its way, and the generation read back
        says which state the KB is in; an error is never reported for a write that was
        applied, nor success for one that was not. A failed request the server applied in
        part is undone by ``undo()``'s requests if its generation is still pending only
        (:meth:`_undo`), finished by ``cleanup`` (its last operation) if the new one is there."""
        assert self.lease is not None
        failure: KBError | None = None
        with self.lease.guard:  # the claim the request names stays as it is until it is answered
            text = request()
            commits.record(self.path, commits.Outcome.unknown)
            try:
                self.endpoint.update(text)
            except ServerError as exc:  # the server answered: it refused the request (or failed in it)
                failure, now = exc, self._generations_on_server()
            except KBError as exc:
                failure, now = exc, self._settle()
                if now is _UNKNOWN:
                    raise KBError(f"{exc.message}; the write was being committed, and whether the server applied it is unknown",
                                  hint=f"when the server answers again, `pmk list objects --kb {self.path}` shows whether it did; "
                                       "asserting the same input again is safe either way") from None
        if failure is None:
            won = self._generation_on_server() == token
            commits.record(self.path, commits.Outcome.committed if won else None)
            return won
        assert isinstance(now, set)
        if token in now:  # every operation ran but (perhaps) the last: the write is applied
            if PENDING + token in now:
                self._cleanup(failure, cleanup)
            commits.record(self.path, commits.Outcome.committed)
            return True
        if PENDING + token in now:
            self._undo(failure, token, undo())
        commits.record(self.path, None)
        if isinstance(failure, ServerError):
            if refused_ok and failure.too_big:
                self.refused = failure
                return None
            raise failure
        raise KBError(f"{failure.message}; the write was not applied: the knowledge base is as it was", hint=failure.hint) from None

    def _cleanup(self, failure: KBError, cleanup: str) -> None:
        """The commit request failed in its last operation: send it again."""
        try:
            self.endpoint.update(cleanup)
        except KBError as exc:
            raise self._stuck(failure, "the write was applied, but its last step, deleting the generation it replaced, "
                                       "failed too", exc, commits.Outcome.committed) from None

    def _stuck(self, failure: KBError, happened: str, exc: KBError, outcome: commits.Outcome) -> KBError:
        """The error of a failed commit that pmk could not finish or take back: the KB stays
        unreadable until it is repaired."""
        commits.record(self.path, outcome)
        return KBError(f"{failure.message}; {happened}: {exc.message}",
                       hint=f"{exc.hint}; until it is repaired the knowledge base on {self.path} cannot be read "
                            "(docs/shared-kb.md, \"Writes lose nothing\")")

    def _undo(self, failure: KBError, token: str, requests: list[str]) -> None:
        """The commit request failed after its guard: the server kept the operations that ran
        before the one that failed (Virtuoso's /sparql commits them). Take them back, the
        generation this write read last (until then no one reads or writes the KB: its
        generation is pending), and raise the commit's error saying so."""
        pending = self._ours(token)
        back = (f"DELETE {{ {pending} }} INSERT {{ {self._generation_is(self.read_generation)} }} WHERE {{ {pending} }}"
                if self.read_generation is not None else f"DELETE DATA {{ {pending} }}")
        try:
            for text in [*requests, back]:
                self.endpoint.update(text)
        except KBError as exc:
            raise self._stuck(failure, "the server had applied part of the write (it keeps what a request did before "
                                       "it failed), and undoing it failed too", exc, commits.Outcome.unknown) from None
        failure.message = (f"{failure.message}; the server had applied part of the write (it keeps what a request did "
                           "before it failed), and pmk took it back: the knowledge base is as it was")
        failure.args = (failure.message,)
        commits.record(self.path, None)
        raise failure

    def _settle(self) -> object:
        """After a commit request was cut off: fence it (delete this writer's claim, which the
        request's guard requires), then read the generation; _UNKNOWN if the server does not
        answer within SETTLE_S."""
        assert self.lease is not None
        claim = self.lease.triple()
        deadline, pause = time.monotonic() + SETTLE_S, 0.2
        while True:
            try:
                self.endpoint.update(f"DELETE DATA {{ GRAPH <{PRIVATE}> {{ {claim} }} }}")
                self.lease.claim = None  # fenced: this writer holds no lease any more
                return self._generations_on_server()
            except KBError:
                if time.monotonic() > deadline:
                    return _UNKNOWN
                time.sleep(pause)
                pause = min(pause * 2, 2.0)

    def _upload(self, staged: dict[str, list[str]]) -> None:
        """INSERT DATA into the staging graphs, in requests the server accepts: at most
        ``batch`` triples and ~2 MB each, the batch cut while the server refuses one as too big
        (Virtuoso with Debian's ini: an operation of ~1,400 triples, ~1,100 over several graphs,
        SP031, whatever their size in bytes: 1,000 at once)."""
        queue = [(graph, line) for graph, lines in staged.items() for line in lines]
        at = 0
        while at < len(queue):
            end, size = at, 0
            while end < len(queue) and end - at < self.batch and size < 2_000_000:
                size += len(queue[end][1])
                end += 1
            request, graph = [], None
            for g, line in queue[at:end]:
                if g != graph:
                    request.append(("" if graph is None else " }\n") + f"GRAPH <{g}> {{ ")
                    graph = g
                request.append(line + "\n")
            try:
                self.endpoint.update("INSERT DATA { " + "".join(request) + " } }")
            except ServerError as exc:
                sent = end - at
                if not exc.too_big or sent == 1:
                    raise
                self.batch = STATEMENT if exc.statement_limit and sent > STATEMENT else max(1, sent // 4)
                continue
            at = end

    def _drop_staging(self, marker: str, graphs: list[str], mine: bool = False) -> None:
        ops = [f"DROP SILENT GRAPH <{g}>" for g in graphs]
        ops.append(f"DELETE DATA {{ GRAPH <{PRIVATE}> {{ {KB_NODE} {STAGED} {marker} }} }}")
        try:
            self.endpoint.update(" ;\n".join(ops))
        except KBError as exc:  # dropped by the next writer (:meth:`_sweep`)
            if mine:
                self.left.append(f"its staging marker and {len(graphs)} staging graph{'s' if len(graphs) != 1 else ''}")
                self.refusal = self.refusal or exc

    def _sweep(self) -> None:
        """Drop what writers that died left staged: while this one holds the lease, every
        staging marker is of a writer that no longer runs (only the lease's holder stages)."""
        for text in self.seen.staging:
            graphs = text.split(" ")[2:]  # token, time, the staging graphs
            self._drop_staging(literal(text), graphs)
        self.seen.staging = []


_UNKNOWN = object()


def _batches(lines: list[str], most: int = STATEMENT, chars: int = 2_000_000) -> Iterator[list[str]]:
    """``lines`` in runs of at most ``most`` lines and about ``chars`` characters."""
    run: list[str] = []
    size = 0
    for line in lines:
        if run and (len(run) >= most or size + len(line) > chars):
            yield run
            run, size = [], 0
        run.append(line)
        size += len(line)
    if run:
        yield run


def _staged_line(line: str) -> str:
    """``s <p> o .`` as staged: ``s <STAGED_P p> o .`` (never read as the fact it stages)."""
    s, rest = line.split(" ", 1)
    p, o = rest.split(" ", 1)
    return f"{s} <{STAGED_P}{p[1:-1]}> {o}"
