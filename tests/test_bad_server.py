"""Issue 34: a SPARQL server that misbehaves. A tiny server, started here on a loopback port,
trickles its answer a byte at a time, cuts its body short, answers with what is not HTTP or
with JSON that is not SPARQL results, or never answers; and some URLs are no server's. Every
real `pmk` command against them ends with exit 2 within a bound set by PMK_KB_TIMEOUT (one
deadline for the whole request, which a trickling server cannot stretch): one `pmk: error:`
line naming the server without its credentials, a hint, never a traceback.

The commands run in parallel, 16 at a time (most wait for the server, not the CPU), so the
file takes seconds, not a timeout per command."""

from __future__ import annotations

import os
import socketserver
import subprocess
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from conftest import PMK, SCENES, Run
from pmk_cli.errors import KBError
from pmk_cli.storage.remote import http
from pmk_cli.storage.remote import lease as leases
from pmk_cli.storage.remote import store as remote
from pmk_cli.storage.remote.http import Endpoint

TIMEOUT = 3  # PMK_KB_TIMEOUT of every command here
BOUND = 3 * TIMEOUT + 3  # what a command may take: a few requests' deadlines, and its start
GAP = 0.5  # between two bytes of a trickling answer: well under the timeout, so that a timeout
# per socket operation (urllib's) never fires
LONGEST = 20  # a trickling answer goes silent after this many seconds: a test of unfixed code
# ends (at urllib's timeout per operation), and fails on the time it took
OUT = tempfile.gettempdir()  # not the source tree: there `python -m pmk_cli` would import it
HEAD = b"HTTP/1.1 200 OK\r\nContent-Type: application/sparql-results+json\r\n"
COMMANDS = {"list": ["list", "objects"], "assert": ["assert", str(SCENES / "serve-wineglass.yaml")],
            "check": ["kb", "check"], "sparql": ["query", "sparql", "SELECT * WHERE {?s ?p ?o}"]}


RESULTS = b'{"head": {"vars": ["s"]}, "results": {"bindings": [{"s": {"type": "uri", "value": "urn:a"}}]}}'


def _whole(body: bytes) -> bytes:
    return HEAD + b"Content-Length: %d\r\n\r\n" % len(body) + body


class Misbehaving(socketserver.BaseRequestHandler):
    """Reads a request, then answers as the path's first part says (/trickle/query...)."""

    def handle(self) -> None:
        sock = self.request
        head = b""
        while b"\r\n\r\n" not in head:
            got = sock.recv(65536)
            if not got:
                return
            head += got
        mode = head.split(b" ", 2)[1].split(b"/")[1].decode()
        length = next((int(line.split(b":")[1]) for line in head.split(b"\r\n") if line.lower().startswith(b"content-length:")), 0)
        body = head.split(b"\r\n\r\n", 1)[1]
        while len(body) < length:
            body += sock.recv(65536)
        self.head = head
        try:
            self.answer(sock, mode)
        except OSError:  # the client gave up: what these tests expect
            pass

    def answer(self, sock, mode: str) -> None:
        end = time.monotonic() + LONGEST
        if mode == "trickle":  # the status line and headers a byte at a time: each read gets one
            for byte in _whole(b" " * 100_000):
                sock.sendall(bytes([byte]))
                time.sleep(GAP)
                if time.monotonic() > end:
                    break
            sock.recv(1)  # then silent until the client leaves
        elif mode == "drip":  # the headers at once, then the body a byte at a time
            sock.sendall(HEAD + b"Content-Length: 100000\r\n\r\n")
            while time.monotonic() < end:
                sock.sendall(b" ")
                time.sleep(GAP)
            sock.recv(1)
        elif mode == "truncated":  # Content-Length says 1,000, the connection closes after 30
            sock.sendall(HEAD + b'Content-Length: 1000\r\n\r\n{"head": {"vars": ["s"]}, "res')
        elif mode == "garbage":  # another protocol's greeting, not HTTP
            sock.sendall(b"SSH-2.0-OpenSSH_9.6p1 Debian-3\r\n\x00\xff\xfe garbage\r\n\r\n")
        elif mode == "hangup":  # closes without a byte of answer
            pass
        elif mode == "list":  # JSON, but a list, not SPARQL results
            sock.sendall(_whole(b"[1, 2, 3]"))
        elif mode == "shape":  # SPARQL-looking JSON whose bindings are of the wrong shape
            sock.sendall(_whole(b'{"head": {"vars": ["s", "x", "gen"]}, "results": {"bindings": '
                                b'[{"s": "plain", "x": 7, "gen": {"type": "literal"}}]}}'))
        elif mode == "silent":  # takes the request and never answers (until the client leaves)
            sock.recv(1)
        # ---- answers that are HTTP, read as urllib read them (the requests' own client, wire.py)
        elif mode == "chunked":  # the results in chunks, with an extension and a trailer
            sock.sendall(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n" + b"".join(
                b"%x;x=1\r\n%s\r\n" % (len(c), c) for c in (RESULTS[:20], RESULTS[20:])) + b"0\r\nX-Trailer: 1\r\n\r\n")
        elif mode == "chunkcut":  # a chunk cut short
            sock.sendall(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n100\r\n" + RESULTS)
        elif mode == "continue":  # a 100 Continue first, then the answer, to the connection's end (no length)
            sock.sendall(b"HTTP/1.1 100 Continue\r\n\r\nHTTP/1.0 200 OK\r\n\r\n" + RESULTS)
        elif mode == "basic":  # asks for credentials; the right ones get the results
            if b"Authorization: Basic cm9ib3Q6czNjcmV0" in self.head:  # robot:s3cret
                sock.sendall(_whole(RESULTS))
            else:
                sock.sendall(b'HTTP/1.1 401 Unauthorized\r\nWWW-Authenticate: Basic realm="pmk"\r\nContent-Length: 0\r\n\r\n')
        elif mode == "refused":  # an error, its body's first line the reason
            body = b"\r\n  overloaded, try later\n"
            sock.sendall(b"HTTP/1.1 503 Busy\r\nContent-Length: %d\r\n\r\n%s" % (len(body), body))
        elif mode == "refusedcut":  # an error whose body is cut short
            sock.sendall(b"HTTP/1.1 500 Oops\r\nContent-Length: 1000\r\n\r\nhalf")
        elif mode == "http2":
            sock.sendall(b"HTTP/2.0 200 OK\r\n\r\n")
        elif mode == "longline":
            sock.sendall(b"HTTP/1.1 200 OK\r\nX-Long: " + b"a" * 70000 + b"\r\n\r\n")


MODES = ["trickle", "drip", "silent", "truncated", "garbage", "hangup", "list", "shape"]  # the waiting ones first
# URLs that are no server's: each must be named (without its password) and refused, not a bug
URLS = {"port-out-of-range": "http://robot:s3cret@127.0.0.1:99999/query", "port-zero": "http://127.0.0.1:0/query",
        "no-host": "http:///query", "port-text": "http://127.0.0.1:78a/query",
        "ipv6-unclosed": "http://[::1/query", "ipv6-junk": "http://[junk]:7878/query",
        "space": "http://127.0.0.1:7878/my query"}


@pytest.fixture(scope="module")
def bad():
    """The misbehaving server's base URL (with credentials, which no message may show)."""
    server = socketserver.ThreadingTCPServer(("127.0.0.1", 0), Misbehaving)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://robot:s3cret@127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


def plain(url: str) -> str:
    return url.replace("robot:s3cret@", "")


def _pmk(args: list[str], kb: str) -> dict:
    start = time.monotonic()
    env = {**os.environ, "PMK_KB_TIMEOUT": str(TIMEOUT)}
    try:
        done = subprocess.run([PMK, *args, "--kb", kb], capture_output=True, text=True, cwd=OUT, env=env,
                              timeout=LONGEST + 20, check=False)
    except subprocess.TimeoutExpired:
        return {"code": None, "stderr": "", "seconds": time.monotonic() - start}
    return {"code": done.returncode, "stderr": done.stderr, "seconds": time.monotonic() - start}


@pytest.fixture(scope="module")
def runs(bad):
    """Every command against every misbehaving answer and every bad URL, all at once."""
    cases = {(mode, name): (args, f"{bad}/{mode}/query") for mode in MODES for name, args in COMMANDS.items()}
    cases |= {(url, name): (COMMANDS[name], URLS[url]) for url in URLS for name in ("list", "assert")}
    pool = ThreadPoolExecutor(16)  # more, and their starts compete for the CPU past the bound
    futures = {case: pool.submit(_pmk, *job) for case, job in cases.items()}
    yield futures
    pool.shutdown(wait=False, cancel_futures=True)


def _one_error(run: dict, named: str) -> None:
    assert run["code"] is not None, f"still running after {run['seconds']:.0f} s"
    assert run["code"] == 2, run["stderr"]
    lines = run["stderr"].splitlines()
    errors = [line for line in lines if line.startswith("pmk: error:")]
    assert len(errors) == 1, run["stderr"]
    assert named in errors[0], run["stderr"]
    assert any(line.startswith("hint: ") for line in lines), run["stderr"]
    assert "Traceback" not in run["stderr"] and "internal error" not in run["stderr"]
    assert "s3cret" not in run["stderr"]
    assert run["seconds"] < BOUND, f"{run['seconds']:.1f} s: {run['stderr']}"


@pytest.mark.parametrize("command", sorted(COMMANDS))
@pytest.mark.parametrize("mode", MODES)
def test_a_misbehaving_server_is_exit_2_in_bounded_time(runs, bad, mode, command):
    run = runs[mode, command].result()
    _one_error(run, f"{plain(bad)}/{mode}/query")
    if mode in ("trickle", "drip", "silent"):
        assert "PMK_KB_TIMEOUT" in run["stderr"] and f"{TIMEOUT} s" in run["stderr"]


@pytest.mark.parametrize("command", ["list", "assert"])
@pytest.mark.parametrize("url", sorted(URLS))
def test_a_url_that_is_no_servers_is_exit_2(runs, url, command):
    run = runs[url, command].result()
    _one_error(run, plain(URLS[url]))


# ---- the write path: a deadline that expires during the commit, and the lease's renewals ----

@pytest.fixture(scope="module")
def oxigraph(tmp_path_factory):
    from servers import oxigraph as start

    try:
        srv = start(tmp_path_factory.mktemp("oxigraph"))
    except FileNotFoundError as exc:
        pytest.skip(str(exc))
    yield srv.url
    srv.stop()


def _is_commit(text: str) -> bool:
    return "DELETE {" in text and "generation" in text and "INSERT {" in text


@pytest.mark.parametrize("applied", [False, True])
def test_a_commit_cut_off_by_the_deadline_is_settled(oxigraph, bad, scene_file, monkeypatch, applied):
    """The commit request's deadline expires: the same settle path as a dropped connection.
    Not applied (the request never reached the server): exit 2, the KB as it was. Applied
    (its answer never came): exit 0, the write is there."""
    Endpoint.at(oxigraph).update(f"DROP SILENT GRAPH <{remote.PRIVATE}>")
    run = Run(oxigraph)
    assert run("assert", scene_file("serve-wineglass")).exit_code == 0
    monkeypatch.setattr(http, "TIMEOUT_S", 1)
    sent = Endpoint.update

    def cut_off(self, text):
        if not _is_commit(text):
            return sent(self, text)
        if applied:
            sent(self, text)
        return sent(Endpoint(self.url, f"{plain(bad)}/trickle/update"), text)  # its answer never ends

    monkeypatch.setattr(Endpoint, "update", cut_off)
    start = time.monotonic()
    result = run("assert", scene_file("serve-coffee"))
    took = time.monotonic() - start
    monkeypatch.setattr(Endpoint, "update", sent)
    ids = {o["id"] for o in Run(oxigraph).json("list", "objects")}
    if applied:
        assert result.exit_code == 0, result.output
        assert "cup01" in ids
    else:
        assert result.exit_code == 2, result.output
        assert "did not answer within 1 s" in result.output and "the write was not applied" in result.output
        assert "cup01" not in ids
    assert took < 10


def test_a_renewal_against_a_trickling_server_ends_at_the_deadline(bad, monkeypatch):
    """The renewal thread holds the lease's guard while it sends: a renewal the server
    trickles must end at the deadline, or the commit (which waits for the guard) never runs."""
    monkeypatch.setattr(http, "TIMEOUT_S", 1)
    monkeypatch.setattr(leases, "LEASE_S", 0.4)  # a renewal every 0.1 s
    held = leases.Lease(Endpoint.at(f"{bad}/trickle/query"), remote.PRIVATE, remote.KB_NODE, remote.LEASE,
                        remote.STAGED, remote.GENERATION)
    held.claim = held._claim_text()
    held._start_renewing()
    time.sleep(0.3)  # a renewal is on its way
    start = time.monotonic()
    released = threading.Thread(target=held.release, daemon=True)  # waits for the guard, then sends once more
    released.start()
    released.join(10)
    assert not released.is_alive(), "the renewal holds the guard past the deadline"
    assert time.monotonic() - start < 3 * 1 + 1


NOT_RESULTS = {"a list": b"[1, 2, 3]", "a string": b'"ok"', "no results": b'{"head": {"vars": []}}',
               "bindings not a list": b'{"head": {"vars": []}, "results": {"bindings": {}}}',
               "a binding not an object": b'{"head": {"vars": ["s"]}, "results": {"bindings": ["s"]}}',
               "a term not an object": b'{"head": {"vars": ["s"]}, "results": {"bindings": [{"s": "plain"}]}}',
               "a value not text": b'{"head": {"vars": ["s"]}, "results": {"bindings": [{"s": {"type": "literal", "value": 7}}]}}',
               "no value": b'{"head": {"vars": ["s"]}, "results": {"bindings": [{"s": {"type": "uri"}}]}}',
               "vars not names": b'{"head": {"vars": [1]}, "results": {"bindings": []}}',
               "a boolean not a boolean": b'{"head": {}, "boolean": "yes"}',
               "nested past the stack": b"[" * 100_000 + b"]" * 100_000, "not JSON": b"<html>busy</html>"}


@pytest.mark.parametrize("name", sorted(NOT_RESULTS))
def test_json_that_is_not_sparql_results_is_an_error_not_a_crash(monkeypatch, name):
    monkeypatch.setattr(Endpoint, "_post", lambda *args, **kwargs: NOT_RESULTS[name])
    with pytest.raises(KBError, match="at http://127.0.0.1:7878/query answered something that is not SPARQL JSON results"):
        Endpoint.at("http://127.0.0.1:7878/query").rows("SELECT * WHERE { ?s ?p ?o }")


def test_sparql_results_of_every_kind_are_read(monkeypatch):
    answers = {b'{"head": {}, "boolean": true}': [],
               b'{"head": {"vars": ["s", "o"]}, "results": {"bindings": [{"s": {"type": "uri", "value": "urn:a"}, '
               b'"o": {"type": "triple", "value": {"subject": {"type": "uri", "value": "urn:b"}}}}, {}]}}':
                   [{"s": "urn:a", "o": {"subject": {"type": "uri", "value": "urn:b"}}}, {}]}
    for body, rows in answers.items():
        monkeypatch.setattr(Endpoint, "_post", lambda *args, body=body, **kwargs: body)
        assert Endpoint.at("http://127.0.0.1:7878/query").rows("SELECT * WHERE { ?s ?p ?o }") == rows


# ---- what the requests' own client (wire.py) reads as http.client did ----------------------

ANSWERS = {"chunked": [{"s": "urn:a"}], "continue": [{"s": "urn:a"}], "basic": [{"s": "urn:a"}]}
REFUSALS = {"chunkcut": "gave no usable answer: its answer was cut short (0 bytes)",
            "refused": "answered HTTP 503: overloaded, try later", "refusedcut": "answered HTTP 500",
            "http2": "gave no usable answer: its answer is not valid HTTP (UnknownProtocol: HTTP/2.0)",
            "longline": "gave no usable answer: its answer is not valid HTTP (LineTooLong: got more than 65536 bytes when "
                        "reading header line)"}


@pytest.mark.parametrize("mode", sorted(ANSWERS))
def test_answers_in_every_shape_http_allows_are_read(bad, mode, monkeypatch):
    """Chunks, a 100 Continue, a body to the connection's end, a challenge for the URL's
    credentials (answered through urllib, as before)."""
    monkeypatch.setattr(http, "TIMEOUT_S", 5)
    assert Endpoint.at(f"{bad}/{mode}/query").rows("SELECT * WHERE { ?s ?p ?o }") == ANSWERS[mode]


@pytest.mark.parametrize("mode", sorted(REFUSALS))
def test_answers_that_are_errors_or_not_http_are_said(bad, mode, monkeypatch):
    monkeypatch.setattr(http, "TIMEOUT_S", 5)
    with pytest.raises(KBError) as caught:
        Endpoint.at(f"{bad}/{mode}/query").rows("SELECT * WHERE { ?s ?p ?o }")
    assert caught.value.message == f"the SPARQL server at {plain(bad)}/{mode}/query {REFUSALS[mode]}"


def test_a_challenge_without_credentials_is_http_401(bad, monkeypatch):
    monkeypatch.setattr(http, "TIMEOUT_S", 5)
    monkeypatch.setenv("HOME", OUT)  # no ~/.netrc
    with pytest.raises(KBError, match="answered HTTP 401") as caught:
        Endpoint.at(f"{plain(bad)}/basic/query").rows("SELECT * WHERE { ?s ?p ?o }")
    assert "PMK_KB_USER" in str(caught.value.hint)
