"""A request through urllib, for what :mod:`wire` leaves to it: https, a proxy, a non-ASCII URL,
an authentication challenge (Basic and Digest) and a redirect. Its connections keep the
request's :class:`~pmk_cli.storage.remote.deadline.Deadline`: each send and receive through
:class:`~pmk_cli.storage.remote.deadline.TimedSocket`, the connect within the time left, and a
TLS handshake bounded as a whole by that (CPython gives the handshake one deadline).
"""

from __future__ import annotations

import http.client
import urllib.error
import urllib.request

from pmk_cli.storage.remote.deadline import Deadline, TimedSocket
from pmk_cli.storage.remote.wire import Unusable


def send(target: str, data: bytes, headers: dict[str, str], deadline: Deadline,
         credentials: tuple[str | None, str | None]) -> tuple[int, bytes]:
    """As :func:`wire.post`: the status and body (b"" for an error's body that cannot be read),
    OSError or :class:`Unusable` when there is no usable answer."""
    request = urllib.request.Request(target, data=data, headers=headers)
    try:
        with _opener(target, deadline, credentials).open(request, timeout=deadline.left()) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as exc:
        try:
            return exc.code, exc.read()
        except (OSError, http.client.HTTPException):  # the error's own body cut short, or past the deadline
            return exc.code, b""
    except http.client.HTTPException as exc:  # before OSError: RemoteDisconnected is both
        raise Unusable(_what(exc)) from None
    except urllib.error.URLError as exc:  # an OSError of the connection, wrapped
        reason = exc.reason
        if isinstance(reason, http.client.HTTPException):
            raise Unusable(_what(reason)) from None
        raise reason if isinstance(reason, OSError) else exc from None


def _what(reason: http.client.HTTPException) -> str:
    if isinstance(reason, http.client.RemoteDisconnected):
        return "it closed the connection without answering"
    if isinstance(reason, http.client.IncompleteRead):
        more = f", {reason.expected} more expected" if reason.expected is not None else ""
        return f"its answer was cut short ({len(reason.partial)} bytes{more})"
    if isinstance(reason, http.client.BadStatusLine):
        return f"its answer is not HTTP (it began {str(reason)[:40]!r})"
    return f"its answer is not valid HTTP ({type(reason).__name__}: {str(reason)[:80]})"


def _opener(target: str, deadline: Deadline, credentials: tuple[str | None, str | None]):
    timed = [_HTTPHandler(deadline), *([_HTTPSHandler(deadline)] if _HTTPS is not None else [])]
    user, password = credentials
    if user is None:
        return urllib.request.build_opener(*timed)
    manager = urllib.request.HTTPPasswordMgrWithDefaultRealm()
    manager.add_password(None, target, user, password or "")
    return urllib.request.build_opener(*timed, urllib.request.HTTPBasicAuthHandler(manager),
                                       urllib.request.HTTPDigestAuthHandler(manager))


class _Timed:
    """A connection that keeps its request's deadline (mixed into http.client's two)."""

    def __init__(self, *args, deadline: Deadline, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.deadline = deadline

    def connect(self) -> None:
        self.timeout = self.deadline.left()
        super().connect()  # type: ignore[misc]
        self.sock = TimedSocket(self.sock, self.deadline)


class _HTTPConnection(_Timed, http.client.HTTPConnection):
    pass


class _HTTPHandler(urllib.request.HTTPHandler):
    def __init__(self, deadline: Deadline) -> None:
        super().__init__()
        self.deadline = deadline

    def http_open(self, req):
        return self.do_open(_HTTPConnection, req, deadline=self.deadline)


_HTTPS = getattr(urllib.request, "HTTPSHandler", None)  # absent where Python was built without ssl
if _HTTPS is not None:
    class _HTTPSConnection(_Timed, http.client.HTTPSConnection):
        pass

    class _HTTPSHandler(_HTTPS):
        def __init__(self, deadline: Deadline) -> None:
            super().__init__()
            self.deadline = deadline

        def https_open(self, req):
            return self.do_open(_HTTPSConnection, req, context=self._context, deadline=self.deadline)
