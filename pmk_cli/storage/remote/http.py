"""A SPARQL 1.1 Protocol client (query and update over HTTP), standard library only.

What a knowledge base on a server (:mod:`remote`) needs of its endpoint: SELECT/ASK with
``default-graph-uri`` / ``named-graph-uri`` (the dataset pmk's queries see), and updates.
Errors are :class:`KBError` naming the endpoint without its credentials and the HTTP status,
so the CLI exits 2 with one line; credentials come from ``PMK_KB_USER``/``PMK_KB_PASSWORD``,
the URL's user-info, or ``~/.netrc`` (Basic and Digest, whichever the server asks for).
"""

from __future__ import annotations

import json
import os
import urllib.parse
from dataclasses import dataclass

from pmk_cli.errors import KBError

TIMEOUT_S = float(os.environ.get("PMK_KB_TIMEOUT", "60"))
JSON_RESULTS = "application/sparql-results+json"


class ServerURL(str):
    """A server location as it may be shown: the URL without user-info (``str`` of it is
    safe in answers and errors); the credentials it carried are kept apart."""

    user: str | None
    password: str | None

    def __new__(cls, url: str) -> ServerURL:
        parts = urllib.parse.urlsplit(url)
        host = parts.hostname or ""
        if ":" in host:
            host = f"[{host}]"
        netloc = host + (f":{parts.port}" if parts.port else "")
        self = super().__new__(cls, urllib.parse.urlunsplit((parts.scheme, netloc, parts.path, parts.query, "")))
        self.user = urllib.parse.unquote(parts.username) if parts.username else None
        self.password = urllib.parse.unquote(parts.password) if parts.password else None
        return self


class ServerError(KBError):
    """The server answered an HTTP error; ``status`` is its code, ``detail`` its first line."""

    def __init__(self, message: str, hint: str, status: int, detail: str) -> None:
        super().__init__(message, hint)
        self.status, self.detail = status, detail


def is_server(location: object) -> bool:
    return isinstance(location, str) and location.lower().startswith(("http://", "https://"))


@dataclass
class Endpoint:
    """One SPARQL server: its query and update URLs and how to log in."""

    url: ServerURL
    update_url: str

    @classmethod
    def at(cls, location: str) -> Endpoint:
        url = location if isinstance(location, ServerURL) else ServerURL(location)
        update = os.environ.get("PMK_UPDATE_URL") or (url[: -len("/query")] + "/update" if url.endswith("/query") else str(url))
        return cls(url, update)

    # ---- requests --------------------------------------------------------------------------
    def select(self, query: str, default_graphs: tuple[str, ...] = (), named_graphs: tuple[str, ...] = ()) -> dict:
        """The SPARQL JSON results of a SELECT or ASK (POSTed: queries may be long)."""
        form = [("query", query)] + [("default-graph-uri", g) for g in default_graphs] \
            + [("named-graph-uri", g) for g in named_graphs]
        body = self._post(str(self.url), form, JSON_RESULTS)
        try:
            return json.loads(body)
        except ValueError:
            raise KBError(f"the SPARQL server at {self.url} answered something that is not SPARQL JSON results",
                          hint="check that --kb is the server's SPARQL query endpoint") from None

    def rows(self, query: str) -> list[dict[str, str]]:
        """A SELECT's solutions, each variable bound to its value (IRI, literal's text)."""
        answer = self.select(query)
        return [{k: v["value"] for k, v in b.items()} for b in answer.get("results", {}).get("bindings", [])]

    def construct(self, query: str) -> bytes:
        """A CONSTRUCT's graph as N-Triples (both Oxigraph and Virtuoso write every term in
        full there; their tab-separated SELECT results do not)."""
        return self._post(str(self.url), [("query", query)], "application/n-triples")

    def update(self, text: str) -> None:
        # the update as the request's body (SPARQL Protocol 2.2.2): URL-encoding a staging
        # batch of megabytes costs more than the server takes to apply it
        self._post(self.update_url, text.encode(), "*/*", "application/sparql-update")

    # ---- transport ---------------------------------------------------------------------
    def _post(self, target: str, form: list[tuple[str, str]] | bytes, accept: str,
              content_type: str = "application/x-www-form-urlencoded") -> bytes:
        import socket
        import urllib.error
        import urllib.request

        data = form if isinstance(form, bytes) else urllib.parse.urlencode(form).encode()
        request = urllib.request.Request(target, data=data, headers={"Accept": accept, "Content-Type": content_type})
        shown = ServerURL(target)
        try:
            with self._opener(target).open(request, timeout=TIMEOUT_S) as answer:
                return answer.read()
        except urllib.error.HTTPError as exc:
            detail = _first_line(exc.read())
            hint = {401: "give credentials: PMK_KB_USER / PMK_KB_PASSWORD or ~/.netrc",
                    403: "the server refused: give an account allowed to query and update"}.get(exc.code,
                    "check the URL (the SPARQL endpoint, e.g. http://host:7878/query) and the server's log")
            raise ServerError(f"the SPARQL server at {shown} answered HTTP {exc.code}" + (f": {detail}" if detail else ""),
                              hint, exc.code, detail) from None
        except (urllib.error.URLError, socket.timeout, ConnectionError, OSError) as exc:
            reason = getattr(exc, "reason", exc)
            raise KBError(f"cannot reach the SPARQL server at {shown}: {reason}",
                          hint="start the server, or point --kb / PMK_KB at one that runs "
                               f"(timeout {TIMEOUT_S:g} s: PMK_KB_TIMEOUT)") from None

    def _opener(self, target: str):
        import urllib.request

        user, password = self._credentials()
        if user is None:
            return urllib.request.build_opener()
        manager = urllib.request.HTTPPasswordMgrWithDefaultRealm()
        manager.add_password(None, target, user, password or "")
        return urllib.request.build_opener(urllib.request.HTTPBasicAuthHandler(manager),
                                           urllib.request.HTTPDigestAuthHandler(manager))

    def _credentials(self) -> tuple[str | None, str | None]:
        if os.environ.get("PMK_KB_USER"):
            return os.environ["PMK_KB_USER"], os.environ.get("PMK_KB_PASSWORD", "")
        if self.url.user:
            return self.url.user, self.url.password
        try:
            import netrc

            found = netrc.netrc().authenticators(urllib.parse.urlsplit(str(self.url)).hostname or "")
        except (OSError, netrc.NetrcParseError):
            found = None
        return (found[0], found[2]) if found else (None, None)


def _first_line(body: bytes) -> str:
    for line in body.decode("utf-8", "replace").splitlines():
        if line.strip():
            return line.strip()[:200]
    return ""
