"""A SPARQL 1.1 Protocol client (query and update over HTTP), standard library only.

What a knowledge base on a server (:mod:`remote`) needs of its endpoint: SELECT/ASK with
``default-graph-uri`` / ``named-graph-uri`` (the dataset pmk's queries see), and updates.
Errors are :class:`KBError` naming the endpoint without its credentials and the HTTP status,
so the CLI exits 2 with one line; credentials come from ``PMK_KB_USER``/``PMK_KB_PASSWORD``,
the URL's user-info, or ``~/.netrc`` (Basic and Digest, whichever the server asks for).

A request has one deadline, PMK_KB_TIMEOUT from its start, for all of it: connecting, sending,
and every byte of the answer (:mod:`deadline`). It goes out through :mod:`wire`, a socket of its
own, or through urllib where its handlers are needed (:mod:`viaurllib`: https, a proxy, a
challenge for credentials, a redirect). A server that misbehaves (trickles, cuts
its answer short, speaks another protocol, sends JSON that is not SPARQL results) is a
KBError too, never an exception the CLI takes for a bug.
"""

from __future__ import annotations

import json
import os
import re
import urllib.parse
from dataclasses import dataclass

from pmk_cli.errors import KBError

TIMEOUT_S = float(os.environ.get("PMK_KB_TIMEOUT", "60"))
JSON_RESULTS = "application/sparql-results+json"
SETUP = 'docs/shared-kb.md, "Setting up a server"'
# how to give pmk the right to update, for a refusal that names a missing permission
VIRTUOSO_HINT = ('pmk must be allowed to update Virtuoso: as dba (`isql-vt 1111 dba PASSWORD`), '
                 '`GRANT SPARQL_UPDATE TO "SPARQL";` lets /sparql update (a trusted network only), or give an '
                 'account the SPARQL_UPDATE role and send the updates to /sparql-auth: PMK_UPDATE_URL=http://HOST:8890/sparql-auth '
                 f'PMK_KB_USER=... PMK_KB_PASSWORD=... ({SETUP})')
PERMISSION_HINT = ("pmk must be allowed to update the server: an account that may (PMK_KB_USER / PMK_KB_PASSWORD), "
                   f"an update endpoint that is not read-only (Oxigraph: `oxigraph serve`, not serve-read-only; {SETUP})")
# what servers say when the account may not do something: Virtuoso's "SR186:SECURITY: No permission
# to execute procedure DB.DBA.SPARQL_INSERT_DICT_CONTENT", "No SPARQL_UPDATE permission to use RDF
# loader", "SQ110:SECURITY: Permission denied for delete from DB.DBA.RDF_QUAD"; Fuseki's and
# GraphDB's 403 "Forbidden"
_PERMISSION = re.compile(r"SECURITY|permission|not allowed|forbidden|read-only|readonly|unauthori[sz]ed|access denied", re.IGNORECASE)


class ServerURL(str):
    """A server location as it may be shown: the URL without user-info (``str`` of it is
    safe in answers and errors); the credentials it carried are kept apart."""

    user: str | None
    password: str | None

    def __new__(cls, url: str) -> ServerURL:  # noqa: PYI034 - never subclassed
        try:
            parts = urllib.parse.urlsplit(url)
            port = parts.port  # parsed when asked for: out of range, or not a number, raises
        except ValueError as exc:
            why = str(exc)
            raise _not_a_url(url, "the port must be a number from 1 to 65535" if "Port" in why else why[:1].lower() + why[1:]) from None
        if parts.scheme.lower() not in ("http", "https"):
            raise _not_a_url(url, "it does not start with http:// or https://")
        if not parts.hostname:
            raise _not_a_url(url, "it names no host")
        if port == 0:
            raise _not_a_url(url, "the port must be a number from 1 to 65535")
        if re.search(r"[\x00-\x20\x7f]", url):  # http.client refuses them in a request
            raise _not_a_url(url, "it has a space or a control character")
        host = parts.hostname
        if ":" in host:
            host = f"[{host}]"
        netloc = host + (f":{parts.port}" if parts.port else "")
        self = super().__new__(cls, urllib.parse.urlunsplit((parts.scheme, netloc, parts.path, parts.query, "")))
        self.user = urllib.parse.unquote(parts.username) if parts.username else None
        self.password = urllib.parse.unquote(parts.password) if parts.password else None
        return self


def _not_a_url(url: str, why: str) -> KBError:
    shown = re.sub(r"^([a-zA-Z][a-zA-Z0-9+.-]*://)[^/?#]*@", r"\1", url)  # never the password
    if re.search(r"[\x00-\x1f\x7f]", shown):
        shown = repr(shown)  # one line, whatever the URL holds
    return KBError(f"{shown} is not a SPARQL server's URL: {why}",
                   hint="give the server's SPARQL endpoint to --kb / PMK_KB (and PMK_UPDATE_URL), "
                        "as http://host:port/path, e.g. http://127.0.0.1:7878/query")


class ServerError(KBError):
    """The server answered an HTTP error; ``status`` is its code, ``detail`` its first line."""

    def __init__(self, message: str, hint: str, status: int, detail: str) -> None:
        super().__init__(message, hint)
        self.status, self.detail = status, detail

    @property
    def permission(self) -> bool:
        """The account may not do this (Virtuoso says so with HTTP 500)."""
        return self.status in (401, 403) or bool(_PERMISSION.search(self.detail))

    @property
    def too_big(self) -> bool:
        """Refused, possibly for its size: 413, Virtuoso's statement limits (400 SP030 "memory
        exhausted", SP031 "generated SQL text has exceeded 10000 lines") and the bare 500 its
        web server answers to a request of tens of MB; never a missing permission."""
        return self.status in (400, 413, 500) and not self.permission

    @property
    def statement_limit(self) -> bool:
        """Virtuoso's limits on one operation (SP030, SP031): ~1,400 triples with the ini Debian
        ships, whatever their size in bytes (docs/shared-kb.md, "Setting up a server")."""
        return bool(re.search(r"\bSP03[01]\b", self.detail))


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
        return cls(url, str(ServerURL(update)))  # checked now, not at the first write

    # ---- requests --------------------------------------------------------------------------
    def select(self, query: str, default_graphs: tuple[str, ...] = (), named_graphs: tuple[str, ...] = ()) -> dict:
        """The SPARQL JSON results of a SELECT or ASK (POSTed: queries may be long)."""
        form = [("query", query)] + [("default-graph-uri", g) for g in default_graphs] \
            + [("named-graph-uri", g) for g in named_graphs]
        body = self._post(str(self.url), form, JSON_RESULTS)
        try:
            answer = json.loads(body)
        except (ValueError, RecursionError):  # not JSON (an HTML page), or nested past Python's stack
            answer = None
        if not _is_results(answer):
            raise KBError(f"the SPARQL server at {self.url} answered something that is not SPARQL JSON results",
                          hint="check that --kb is the server's SPARQL query endpoint")
        return answer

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
        from pmk_cli.storage.remote.deadline import Deadline
        from pmk_cli.storage.remote.wire import Unusable

        data = form if isinstance(form, bytes) else urllib.parse.urlencode(form).encode()
        shown = ServerURL(target)
        try:
            status, body = self._send(target, data, {"Accept": accept, "Content-Type": content_type}, Deadline(TIMEOUT_S))
        except Unusable as exc:
            raise _failed(shown, exc) from None
        except OSError as exc:  # urllib wraps an OSError in URLError (.reason)
            raise _failed(shown, getattr(exc, "reason", exc)) from None
        if 200 <= status < 300:
            return body
        detail = _first_line(body)
        updating = content_type == "application/sparql-update"
        hint = {401: "give credentials: PMK_KB_USER / PMK_KB_PASSWORD or ~/.netrc" + (f" ({SETUP})" if updating else ""),
                403: "the server refused: give an account allowed to query and update"}.get(status,
                "check the URL (the SPARQL endpoint, e.g. http://host:7878/query) and the server's log")
        message = f"the SPARQL server at {shown} answered HTTP {status}" + (f": {detail}" if detail else "")
        if updating and status == 404:
            hint = (f"updates go to {shown} (PMK_UPDATE_URL, else --kb with /query replaced by /update): point "
                    "PMK_UPDATE_URL at the server's SPARQL update endpoint (Oxigraph http://HOST:7878/update, "
                    f"Fuseki http://HOST:3030/DATASET/update, Virtuoso http://HOST:8890/sparql; {SETUP})")
        error = ServerError(message, hint, status, detail)
        if updating and error.permission and status != 401:
            error = ServerError(f"the SPARQL server at {shown} refused to update: no permission (HTTP {status}"
                                + (f": {detail})" if detail else ")"),
                                VIRTUOSO_HINT if "virtuoso" in detail.lower() else PERMISSION_HINT, status, detail)
        raise error

    def _send(self, target: str, data: bytes, headers: dict[str, str], deadline) -> tuple[int, bytes]:
        """One request within ``deadline``: the answer's status and body (an error's body b""
        when it cannot be read); OSError or wire.Unusable when there is no usable answer.
        Through :mod:`wire`, unless urllib's handlers are needed (https, a proxy; a challenge
        for credentials and a redirect are sent again through them, as urllib answered them)."""
        from pmk_cli.storage.remote import wire

        if wire.direct(target):
            status, body = wire.post(target, data, headers, deadline)
            if status != 401 and not 300 <= status < 400:
                return status, body
        from pmk_cli.storage.remote import viaurllib

        return viaurllib.send(target, data, headers, deadline, self._credentials())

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


def _is_results(answer: object) -> bool:
    """SPARQL 1.1 JSON results: a boolean (ASK), or bindings, each variable's term an object
    with its value as text (an RDF-star triple term's value is an object)."""
    if not isinstance(answer, dict):
        return False
    if "boolean" in answer:
        return isinstance(answer["boolean"], bool)
    head, results = answer.get("head", {}), answer.get("results")
    names = head.get("vars", []) if isinstance(head, dict) else None
    if not isinstance(names, list) or not all(type(n) is str for n in names) or not isinstance(results, dict):
        return False
    bindings = results.get("bindings")
    if not isinstance(bindings, list):
        return False
    for b in bindings:  # plain loops: 27 ms for 100,000 bindings, a tenth of json.loads's time (all() took twice that)
        if type(b) is not dict:
            return False
        for term in b.values():
            if type(term) is not dict or (type(term.get("value")) is not str and term.get("type") != "triple"):
                return False
    return True


def _failed(shown: ServerURL, reason: object) -> KBError:
    """A request that got no usable answer, as what happened and what to do."""
    from pmk_cli.storage.remote.wire import Unusable

    if isinstance(reason, TimeoutError):  # every wait is the deadline's (:mod:`deadline`): its time is up
        return KBError(f"the SPARQL server at {shown} did not answer within {TIMEOUT_S:g} s",
                       hint="check that the server runs and is not overloaded; to allow more time, raise PMK_KB_TIMEOUT "
                            f"(now {TIMEOUT_S:g} s for the whole request, connecting to the answer's last byte)")
    if isinstance(reason, Unusable):
        return KBError(f"the SPARQL server at {shown} gave no usable answer: {reason.what}",
                       hint="check that --kb is a SPARQL endpoint (e.g. http://host:7878/query), not another service, "
                            "and look at the server's log")
    return KBError(f"cannot reach the SPARQL server at {shown}: {reason}",
                   hint=f"start the server, or point --kb / PMK_KB at one that runs (timeout {TIMEOUT_S:g} s: PMK_KB_TIMEOUT)")


def _first_line(body: bytes) -> str:
    for line in body.decode("utf-8", "replace").splitlines():
        if line.strip():
            return line.strip()[:200]
    return ""
