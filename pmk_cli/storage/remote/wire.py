"""One HTTP/1.1 POST to a server on ``http://``, over a socket of its own: what pmk asks of a
SPARQL endpoint, without urllib. Importing urllib.request and http.client (which bring email
and ssl) was 30-40 ms of a server KB's read here, a third of the command (issue 36); this
module imports socket alone.

It reads the answer as http.client does: a 100 Continue skipped, the body by Content-Length,
chunked, or to the connection's end; the same limits on a line (64 kB) and on headers (100).
Every connect, send and receive waits only the time left of the request's
:class:`~pmk_cli.storage.remote.deadline.Deadline`. An answer that is not usable HTTP raises
:class:`Unusable`, saying what was wrong in the words pmk gave for http.client's exceptions.

:mod:`http` sends through here unless urllib's handlers are needed: https, a proxy, a
non-ASCII URL, an authentication challenge or a redirect (:func:`direct`).
"""

from __future__ import annotations

import os
import socket
import sys
import urllib.parse

from pmk_cli.storage.remote.deadline import Deadline, TimedSocket

MAXLINE = 65536  # http.client's _MAXLINE and _MAXHEADERS
MAXHEADERS = 100
AGENT = f"Python-urllib/{sys.version_info[0]}.{sys.version_info[1]}"  # what the server saw from urllib


class Unusable(Exception):
    """The server's answer is not usable HTTP; ``what`` says how."""

    def __init__(self, what: str) -> None:
        super().__init__(what)
        self.what = what


def direct(target: str) -> bool:
    """Whether a request to ``target`` may go through here: plain http, an ASCII URL, and no
    proxy that urllib would send it through (http_proxy; macOS and Windows also have system
    settings, which only urllib reads)."""
    if not target.startswith("http://") or not target.isascii() or sys.platform in ("darwin", "win32"):
        return False
    return not any(v for k, v in os.environ.items() if k.lower() == "http_proxy")


def post(target: str, data: bytes, headers: dict[str, str], deadline: Deadline) -> tuple[int, bytes]:
    """POST ``data`` to ``target``: the answer's status and body. The body of an error status
    that cannot be read whole is b"" (the status says enough). No usable answer: OSError
    (TimeoutError when the deadline passed) or :class:`Unusable`."""
    parts = urllib.parse.urlsplit(target)
    host, port = parts.hostname or "", parts.port or 80
    selector = urllib.parse.urlunsplit(("", "", parts.path or "/", parts.query, ""))
    netloc = parts.netloc.rpartition("@")[2]
    head = [f"POST {selector} HTTP/1.1", f"Host: {netloc}", "Accept-Encoding: identity", f"User-Agent: {AGENT}",
            *(f"{k}: {v}" for k, v in headers.items()), f"Content-Length: {len(data)}", "Connection: close"]
    # bytes, not text: getaddrinfo encodes a str host with the idna codec (an import of its own)
    sock = socket.create_connection((host.encode(), port), timeout=deadline.left())
    try:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        timed = TimedSocket(sock, deadline)
        timed.sendall("\r\n".join(head).encode("ascii") + b"\r\n\r\n" + data)  # one send: no Nagle and delayed-ACK stall
        answer = timed.makefile()
        try:
            status, fields = _head(answer)
            if 200 <= status < 300:
                return status, _body(answer, status, fields)
            try:
                return status, _body(answer, status, fields)
            except (OSError, Unusable):  # the error's own body cut short, or past the deadline
                return status, b""
        finally:
            answer.close()
    finally:
        sock.close()


def _line(answer, what: str) -> bytes:
    line = answer.readline(MAXLINE + 1)
    if len(line) > MAXLINE:
        raise Unusable(f"its answer is not valid HTTP (LineTooLong: got more than {MAXLINE} bytes when reading {what})")
    return line


def _head(answer) -> tuple[int, dict[str, str]]:
    """The status and the headers (names in lower case, the first of each), after any 100 Continue."""
    while True:
        line = _line(answer, "status line")
        if not line:
            raise Unusable("it closed the connection without answering")
        text = str(line, "iso-8859-1")
        words = text.split(None, 2)
        version, code = words[:2] if len(words) >= 2 else ("", "")
        if not version.startswith("HTTP/"):
            raise _not_http(text)
        try:
            status = int(code)
        except ValueError:
            raise _not_http(text) from None
        if not 100 <= status <= 999:
            raise _not_http(text)
        if version not in ("HTTP/1.0", "HTTP/0.9") and not version.startswith("HTTP/1."):
            raise Unusable(f"its answer is not valid HTTP (UnknownProtocol: {version[:80]})")
        fields = _fields(answer)
        if status != 100:
            return status, fields


def _not_http(line: str) -> Unusable:
    return Unusable(f"its answer is not HTTP (it began {line[:40]!r})")


def _fields(answer) -> dict[str, str]:
    fields: dict[str, str] = {}
    count = 0
    while True:
        line = _line(answer, "header line")
        count += 1
        if count > MAXHEADERS:
            raise Unusable(f"its answer is not valid HTTP (HTTPException: got more than {MAXHEADERS} headers)")
        if line in (b"\r\n", b"\n", b""):
            return fields
        name, sep, value = str(line, "iso-8859-1").partition(":")
        if sep:
            fields.setdefault(name.strip().lower(), value.strip())


def _body(answer, status: int, fields: dict[str, str]) -> bytes:
    if status in (204, 304) or status < 200:
        return b""
    if fields.get("transfer-encoding", "").lower() == "chunked":
        return _chunked(answer)
    try:
        length: int | None = int(fields["content-length"])
        if length < 0:  # type: ignore[operator]
            length = None
    except (KeyError, ValueError):
        length = None
    if length is None:
        return answer.read()  # to the connection's end (Connection: close)
    body = answer.read(length)
    if len(body) < length:
        raise Unusable(f"its answer was cut short ({len(body)} bytes, {length - len(body)} more expected)")
    return body


def _chunked(answer) -> bytes:
    chunks: list[bytes] = []
    while True:
        size = _line(answer, "chunk size").split(b";", 1)[0]
        try:
            left = int(size, 16)
        except ValueError:
            left = -1
        if left < 0:
            raise Unusable(f"its answer was cut short ({sum(map(len, chunks))} bytes)")
        if left == 0:
            break
        chunk = answer.read(left)
        if len(chunk) < left:
            raise Unusable(f"its answer was cut short ({sum(map(len, chunks))} bytes)")  # the chunks whole, as http.client counts
        chunks.append(chunk)
        if len(answer.read(2)) < 2:
            raise Unusable(f"its answer was cut short ({sum(map(len, chunks))} bytes)")
    while _line(answer, "trailer line") not in (b"\r\n", b"\n", b""):  # trailers, skipped
        pass
    return b"".join(chunks)
