"""A server set up as docs/shared-kb.md says ("Setting up a server"), and what a write does on
one that is not: Virtuoso started with the ini Debian ships (tests/servers.py), then Oxigraph
server and Virtuoso as the other server tests start them. A write the
server refuses exits 2 naming the permission and how to give it, and leaves nothing of pmk on
the server — no lease claim, no staging marker or graph, no data — on an empty dataset and on
an existing KB; what the server would not let pmk take back is said, and swept by the next
writer that may delete. Virtuoso keeps what a failed request did before it failed: pmk takes
it back."""

from __future__ import annotations

import os
import time

import pytest
from servers import GRANT_UPDATE, leftovers, pmk_facts, virtuoso

from conftest import Run
from pmk_cli.storage.remote import lease
from pmk_cli.storage.remote import store as remote
from pmk_cli.storage.remote.http import Endpoint

pytestmark = pytest.mark.long_on("virtuoso")  # its Oxigraph runs are in the quick suite

# What a user who follows Virtuoso's SR186 errors ("No permission to execute procedure ...")
# grants, one EXECUTE at a time, instead of the SPARQL_UPDATE role: inserts work, deletes do not
# ("No SPARQL_UPDATE permission to use RDF loader", the audit's HTTP 500)
EXECUTE_ONLY = tuple(f'GRANT EXECUTE ON DB.DBA.{name} TO "SPARQL";' for name in (
    "SPARQL_INSERT_DICT_CONTENT", "SPARQL_INSERT_QUAD_DICT_CONTENT", "L_O_LOOK", "SPARQL_INSERT_CTOR_ACC",
    "SPARQL_INS_OR_DEL_OR_MODIFY_CTOR_FIN", "SPARQL_DELETE_DICT_CONTENT", "SPARUL_DROP"))
CLAIM = f"{lease.literal('0123456789ab 1000000000.000 robot9:4242')}"  # a writer that died long ago


@pytest.fixture(scope="module")
def debian(tmp_path_factory):
    """Virtuoso from Debian's package with its ini as shipped, on a fresh database, anonymous
    /sparql given the EXECUTE grants and not the role."""
    try:
        srv = virtuoso(tmp_path_factory.mktemp("debian"), debian=True, setup=EXECUTE_ONLY)
    except FileNotFoundError as exc:
        if os.environ.get("PMK_REQUIRE_SERVERS"):
            raise
        pytest.skip(f"virtuoso is not installed: {exc}")
    yield srv
    srv.stop()


def _refuses_and_keeps_nothing(result, url: str) -> None:
    assert result.exit_code == 2, result.output
    assert "refused to update: no permission" in result.output, result.output
    assert 'GRANT SPARQL_UPDATE TO "SPARQL";' in result.output and "docs/shared-kb.md" in result.output
    assert leftovers(url) == []


@pytest.mark.long
@pytest.mark.parametrize("first", ["assert", "staged", "kb init"])
def test_virtuoso_without_the_role_refuses_a_first_write_and_keeps_nothing(debian, scene_file, monkeypatch, first):
    if first == "staged":
        monkeypatch.setattr(remote, "INLINE", 1)  # PMK_KB_INLINE=1: every triple through staging
    args = ["kb", "init"] if first == "kb init" else ["assert", scene_file("serve-wineglass")]
    result = Run(debian.url)(*args)
    assert "No SPARQL_UPDATE permission to use RDF loader" in result.output
    _refuses_and_keeps_nothing(result, debian.url)
    assert pmk_facts(debian.url) == 0


@pytest.mark.long
def test_an_account_with_the_role_writes_through_sparql_auth(debian, scene_file, monkeypatch):
    debian.sql("DB.DBA.USER_CREATE ('robot', 'secret');", 'GRANT SPARQL_UPDATE TO "robot";')
    monkeypatch.setenv("PMK_UPDATE_URL", debian.url + "-auth")  # .../sparql-auth: Digest
    monkeypatch.setenv("PMK_KB_USER", "robot")
    monkeypatch.setenv("PMK_KB_PASSWORD", "wrong")
    refused = Run(debian.url)("assert", scene_file("serve-wineglass"))
    assert refused.exit_code == 2 and "HTTP 401" in refused.output and "PMK_KB_PASSWORD" in refused.output
    assert pmk_facts(debian.url) == 0
    monkeypatch.setenv("PMK_KB_PASSWORD", "secret")
    run = Run(debian.url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    monkeypatch.setattr(remote, "INLINE", 1)
    assert run("assert", scene_file("serve-coffee")).exit_code == 0  # staged
    monkeypatch.setattr(remote, "INLINE", 500000)
    assert run("kb", "check").exit_code == 0
    held = pmk_facts(debian.url)
    # an existing KB: anonymous /sparql still may not delete, and a write there keeps nothing
    for name in ("PMK_UPDATE_URL", "PMK_KB_USER", "PMK_KB_PASSWORD"):
        monkeypatch.delenv(name)
    _refuses_and_keeps_nothing(Run(debian.url)("retract", "cup01"), debian.url)
    assert pmk_facts(debian.url) == held
    assert {o["id"] for o in Run(debian.url).json("list", "objects")} >= {"cup01", "wineglass01"}
    monkeypatch.setenv("PMK_UPDATE_URL", debian.url + "-auth")
    monkeypatch.setenv("PMK_KB_USER", "robot")
    monkeypatch.setenv("PMK_KB_PASSWORD", "secret")
    debian.clear()


@pytest.mark.long
def test_the_grant_lets_sparql_write_and_what_a_writer_left_is_swept(debian, scene_file, monkeypatch):
    """What an older pmk left when deletes were refused (a claim, a staging marker and its
    graph): once the role is granted, the next write removes it at once."""
    debian.sql(GRANT_UPDATE)
    try:
        token = "feedfacefeedface"
        graph = f"https://w3id.org/pmk/graph/staging/{token}/add/0"
        marker = lease.literal(f"{token} 1000000000 {graph}")
        debian.update(f"INSERT DATA {{ GRAPH <https://w3id.org/pmk/graph/pmk-private> {{ "
                      f"<https://w3id.org/pmk/store#kb> <https://w3id.org/pmk/store#lease> {CLAIM} . "
                      f"<https://w3id.org/pmk/store#kb> <https://w3id.org/pmk/store#staging> {marker} }} "
                      f"GRAPH <{graph}> {{ <urn:x> <https://w3id.org/pmk/staged/urn:p> <urn:y> }} }}")
        assert len(leftovers(debian.url)) == 3
        monkeypatch.setattr(lease, "LEASE_S", 60.0)  # a claim that held would make the write wait a minute
        start = time.monotonic()
        run = Run(debian.url)
        assert run("assert", scene_file("serve-wineglass")).exit_code == 0
        assert time.monotonic() - start < 40  # the dead claim did not hold it (the write alone: 3-11 s)
        assert leftovers(debian.url) == []
        assert run("kb", "check").exit_code == 0
        debian.clear()
    finally:
        debian.sql('REVOKE SPARQL_UPDATE FROM "SPARQL";')


# ---- any server: a write refused or failed part-way ------------------------------------------

def _answering(monkeypatch, refuse, body: bytes = b"Virtuoso 42000 Error SR186:SECURITY: No permission to execute "
               b"procedure DB.DBA.SPARQL_INSERT_DICT_CONTENT with user ID 107, group ID 107") -> None:
    """The server answers HTTP 500 with ``body`` to every update ``refuse(text)`` picks (what
    Virtuoso says to an account without the permission)."""
    real = Endpoint._send

    def send(self, target, data, headers, deadline):
        if headers.get("Content-Type") == "application/sparql-update" and refuse(data.decode()):
            return 500, body
        return real(self, target, data, headers, deadline)

    monkeypatch.setattr(Endpoint, "_send", send)


def _commit(text: str) -> bool:
    """A commit request: its first operation, the guard, swaps the generation for a pending one
    (or, on a new KB, puts one in where there is none); an undo's operations only read it."""
    first = text.split(" ;\n", 1)[0]
    generation = f"GRAPH <{remote.PRIVATE}> {{ {remote.KB_NODE} {remote.GENERATION}"
    return " ;\n" in text and (first.startswith(f"DELETE {{ {generation}") or
                                 first.startswith("INSERT {") and "FILTER NOT EXISTS" in first)


@pytest.mark.parametrize("staged", [False, True])
def test_a_first_write_refused_at_its_commit_keeps_nothing(url, scene_file, monkeypatch, staged):
    if staged:
        monkeypatch.setattr(remote, "INLINE", 1)
    _answering(monkeypatch, _commit)
    result = Run(url)("assert", scene_file("serve-wineglass"))
    _refuses_and_keeps_nothing(result, url)
    assert "could not remove" not in result.output
    assert pmk_facts(url) == 0


def test_what_the_server_would_not_let_pmk_take_back_is_said_and_swept(url, scene_file, monkeypatch):
    """The commit and every delete after it refused: the error says what is left (a staging
    marker and graphs, the lease claim); the next writer removes it."""
    monkeypatch.setattr(lease, "LEASE_S", 1.0)
    monkeypatch.setattr(remote, "INLINE", 1)
    seen = []
    _answering(monkeypatch, lambda text: bool(seen) or (_commit(text) and not seen.append(text)))
    result = Run(url)("assert", scene_file("serve-wineglass"))
    assert result.exit_code == 2, result.output
    assert "pmk could not remove what it had put on the server (its staging marker and " in result.output
    assert "staging graphs, its lease claim)" in result.output
    assert "the next pmk write that may delete on the server removes it" in result.output
    assert len(leftovers(url)) > 2
    monkeypatch.undo()
    monkeypatch.setattr(lease, "LEASE_S", 1.0)
    time.sleep(1.1)
    run = Run(url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    assert leftovers(url) == []
    assert run("kb", "check").exit_code == 0


def test_updates_sent_where_there_is_no_update_endpoint(url, scene_file, monkeypatch):
    monkeypatch.setenv("PMK_UPDATE_URL", url.rsplit("/", 1)[0] + "/no-such-endpoint")
    result = Run(url)("assert", scene_file("serve-wineglass"))
    assert result.exit_code == 2 and "HTTP 404" in result.output and "PMK_UPDATE_URL" in result.output
    assert pmk_facts(url) == 0


def _state(url: str) -> tuple:
    endpoint = Endpoint.at(url)
    counts = endpoint.rows('SELECT ?g (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } '
                           'FILTER(STRSTARTS(STR(?g), "https://w3id.org/pmk/")) } GROUP BY ?g')
    generation = endpoint.rows("SELECT ?gen WHERE { GRAPH <https://w3id.org/pmk/graph/pmk-private> { "
                               "<https://w3id.org/pmk/store#kb> <https://w3id.org/pmk/store#generation> ?gen } }")
    return sorted((r["g"], r["n"]) for r in counts), [r["gen"] for r in generation]


@pytest.mark.parametrize("kb", ["empty", "existing"])
@pytest.mark.parametrize("staged", [False, True])
def test_a_commit_that_fails_part_way_is_taken_back(url, scene_file, monkeypatch, kb, staged):
    """An operation of the commit request fails before the new generation is in (a runtime
    error, as a revoked grant or a full disk gives): Oxigraph applies none of the request,
    Virtuoso keeps what ran before it, and pmk takes that back. Either way the server is as it
    was."""
    run = Run(url)
    if kb == "existing":
        assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    before = _state(url)
    if staged:
        monkeypatch.setattr(remote, "INLINE", 1)
    _failing_before(monkeypatch, 2)
    result = run("assert", scene_file("serve-coffee"))
    monkeypatch.undo()
    assert result.exit_code == 2, result.output
    assert "no-such-graph" in result.output
    assert _state(url) == before
    assert leftovers(url) == []
    if kb == "existing":
        assert run("kb", "check").exit_code == 0
        assert "cup01" not in {o["id"] for o in run.json("list", "objects")}


def test_a_commit_that_fails_in_its_last_operation_is_finished(server, url, scene_file, monkeypatch):
    """The new generation is in, its last operation (deleting the pending one and the replaced
    pieces) failed: the write is applied, and pmk finishes it."""
    run = Run(url)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    _failing_before(monkeypatch, 1)
    result = run("assert", scene_file("serve-coffee"))
    monkeypatch.undo()
    if server.name == "oxigraph":  # nothing of the request applied
        assert result.exit_code == 2 and "no-such-graph" in result.output, result.output
        assert "cup01" not in {o["id"] for o in run.json("list", "objects")}
    else:  # Virtuoso: all of it but the last operation, which pmk sent again
        assert result.exit_code == 0, result.output
        assert "cup01" in {o["id"] for o in run.json("list", "objects")}
    assert len(_state(url)[1]) == 1  # one generation
    assert leftovers(url) == []
    assert run("kb", "check").exit_code == 0


def _failing_before(monkeypatch, last: int) -> None:
    """The commit request gets an operation that fails at run time before its ``last`` ones."""
    sent = Endpoint.update

    def failing(self, text):
        if _commit(text):
            ops = text.split(" ;\n")
            text = " ;\n".join([*ops[:-last], "DROP GRAPH <urn:pmk-test:no-such-graph>", *ops[-last:]])
        return sent(self, text)

    monkeypatch.setattr(Endpoint, "update", failing)
