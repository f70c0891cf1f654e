"""`pmk serve`: answer a planner's questions over JSON lines, the knowledge base loaded once
(the analogue of the paper's ROS service).

One request per line, one response line per request, in order:

    {"id": 7, "query": "reach", "args": {"object": "wineglass01"}}
    {"id": 7, "result": {"object": "wineglass01", "arms": ["yumi_right_arm"], ...}}
    {"id": 8, "error": {"code": 2, "type": "NotFoundError", "message": "...", "hint": "..."}}

``result`` is exactly the JSON the CLI prints with --json; yes/no queries add ``answer`` and
warnings come as ``warnings``. A line that is not a request gets an error response; nothing a
client sends stops the server but end of input. Writes (assert, retract) go through the same
code as the CLI, and later answers see them; a write by another process is noticed too
(the backend's version token), so the cached look-ups are never stale.
"""

from __future__ import annotations

import codecs
import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from typing import IO, Any

from pmk_cli.commits import notice, take_notices
from pmk_cli.errors import PmkError, UsageError
from pmk_cli.results import Result
from pmk_cli.storage import backends
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.reader import KB, Reader, changed_sources

Args = dict[str, Any]
# One encoder for every answer line (json.dumps with options builds a new one per call).
_encode = json.JSONEncoder(ensure_ascii=False, separators=(",", ":")).encode


@dataclass(frozen=True)
class Query:
    run: Callable[[KB, Args], Result]
    required: tuple[str, ...] = ()
    optional: tuple[str, ...] = ()
    writes: bool = False


@cache  # found once: a request's own work is a few microseconds, an import_module look-up is not free
def _q(module: str, name: str) -> Callable[..., Result]:
    """The core function, imported when first asked for: a server that only answers reach
    never imports pyoxigraph or the planners."""
    import importlib

    return getattr(importlib.import_module(f"pmk_cli.{module}"), name)


def _assert(kb: Any, a: Args) -> Result:
    from pmk_cli.assertion.scenes import assert_data, assert_files

    if ("scene" in a) == ("files" in a):
        raise UsageError("assert takes either 'scene' (a scene document) or 'files' (paths)")
    refuse = bool(a.get("refuse_inconsistent", False))
    labs = _strings(a.get("lab", []), "lab")
    if "files" in a:
        done = assert_files(kb, _strings(a["files"], "files"), _strings(a.get("ontology", []), "ontology"), refuse_inconsistent=refuse,
                            labs=labs)
    else:
        done = assert_data(kb, [("<request>", json.dumps(a["scene"]).encode())], _strings(a.get("ontology", []), "ontology"),
                           refuse_inconsistent=refuse, labs=labs)
    return Result({"asserted": done.asserted, "kb": done.kb, "facts": done.facts, "inconsistencies": done.inconsistencies},
                  warnings=done.warnings)


def _retract(kb: Any, a: Args) -> Result:
    from pmk_cli.assertion.retract import retract

    done = retract(kb, _strings(a["ids"], "ids"))
    return Result({"retracted": done.retracted})


def _show(kb: Any, a: Args) -> Result:
    """The picture as SVG text: {"svg": ..., "elements": [ids], "plan": [...]} (plan: {"task",
    "object", "to"}). Over HTTP, GET /show?view=top&object=can01 answers with the SVG itself."""
    from pmk_cli.picture.show import picture_bytes

    plan, goal = a.get("plan"), (_goal(a) if "goal" in a else None)
    if plan is not None and goal is not None:
        raise UsageError("draw a task's plan ('plan') or a goal's ('goal'), not both")
    if plan is not None and (not isinstance(plan, dict) or not all(isinstance(plan.get(k), str) for k in ("task", "object", "to"))):
        raise UsageError("'plan' is {\"task\": ..., \"object\": ..., \"to\": ...}")
    data, picture = picture_bytes(kb, str(a.get("view", "top")), "svg", a.get("object"),
                                  (plan["task"], plan["object"], plan["to"]) if plan else None, a.get("robot"), goal)
    out: dict[str, object] = {"svg": data.decode("utf-8"), "elements": picture.drawn}
    if picture.plan is not None:
        out["plan"] = picture.plan.get("plan", [])
    return Result(out, answer=picture.answer, warnings=picture.warnings)


def _goal(a: Args) -> str | bytes:
    """A goal as a path (of a goal file or a target scene) or as the document itself."""
    goal = a["goal"]
    if isinstance(goal, str):
        return goal
    if isinstance(goal, dict):
        return json.dumps(goal).encode()
    raise UsageError("'goal' is a goal file's path or the goal document itself ({\"pmk-goal\": 1, \"goal\": [...]})")


CHANCE = ("prob", "min_prob", "samples", "seed")  # uncertainty.md: as the CLI's --prob, --min-prob, --samples, --seed


def _chance(a: Args):
    if not a.get("prob") and a.get("min_prob") is None:
        return None
    from pmk_cli.situation.query import Chance

    min_prob = a.get("min_prob", 0.05)
    if isinstance(min_prob, bool) or not isinstance(min_prob, (int, float)):
        raise UsageError("'min_prob' must be a number from 0 to 1")
    return Chance(float(min_prob), _count(a.get("samples", 1000), "samples", 1_000_000), _count(a.get("seed", 0), "seed", 2**63, low=0))


def _count(value: Any, name: str, high: int = 100, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise UsageError(f"'{name}' must be a whole number from {low} to {high:,}")
    return value


def _strings(value: Any, name: str) -> list[str]:
    if isinstance(value, str):
        return [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise UsageError(f"'{name}' must be a string or a list of strings")
    return value


QUERIES: dict[str, Query] = {
    "spatial": Query(lambda kb, a: _q("situation.query", "query_spatial")(kb, a.get("subject"), a.get("relation"), a.get("object"),
                                                                    a.get("eps"), a.get("frame"), a.get("max_distance"), bool(a.get("iri")),
                                                                    _chance(a)),
                     optional=("subject", "relation", "object", "eps", "frame", "max_distance", "iri", *CHANCE)),
    "features": Query(lambda kb, a: _q("world.features", "query_features")(kb, a["object"], bool(a.get("iri"))), ("object",), ("iri",)),
    "why": Query(lambda kb, a: _q("explain.answer", "why")(kb, _strings(a["fact"], "fact"), bool(a.get("not")), bool(a.get("all")),
                                                        _count(a.get("max", 10), "max")), ("fact",), ("not", "all", "max")),
    "sparql": Query(lambda kb, a: _q("storage.sparql", "query_sparql")(kb, a["query"], bool(a.get("iri"))), ("query",), ("iri",)),
    "show": Query(lambda kb, a: _show(kb, a), optional=("view", "object", "plan", "goal", "robot")),
    "list": Query(lambda kb, a: _q("world.catalog", "list_kind")(kb, a["kind"]), ("kind",)),
    "feasible": Query(lambda kb, a: _q("planning.feasibility", "feasible")(kb, a["object"], a.get("action"), a.get("robot"), a.get("arm"),
                                                                        _chance(a)),
                      ("object",), ("action", "robot", "arm", *CHANCE)),
    "reach": Query(lambda kb, a: _q("planning.reach", "reach_object")(kb, a["object"], a.get("robot"), _chance(a)), ("object",), ("robot", *CHANCE)),
    "reach_placement": Query(lambda kb, a: _q("planning.reach", "reach_placement")(kb, a["arm"]), ("arm",)),
    "placement": Query(lambda kb, a: _q("planning.placement", "query_placement")(kb, a["object"], a.get("robot"), _chance(a)),
                       ("object",), ("robot", *CHANCE)),
    "constraints": Query(lambda kb, a: _q("planning.constraints", "query_constraints")(kb, a["object"]), ("object",)),
    "perception": Query(lambda kb, a: _q("perception.sensors", "query_perception")(kb, a.get("robot"), a.get("object"),
                                                                            _strings(a.get("without", []), "without")),
                        optional=("robot", "object", "without")),
    "task": Query(lambda kb, a: _q("planning.tasks", "query_task")(kb, a["task"]), ("task",)),
    "plan": Query(lambda kb, a: _q("planning.plan", "plan")(kb, a["task"], a["object"], a["to"], a.get("robot"), a.get("planner", "pyperplan"),
                                                             a.get("timeout", 60.0)),
                  ("task", "object", "to"), ("robot", "planner", "timeout")),
    "plan_goal": Query(lambda kb, a: _q("planning.plan", "plan_goal")(kb, _goal(a), a.get("robot"), a.get("planner"),
                                                                   a.get("tolerance"), a.get("match"), a.get("angle_tolerance"),
                                                                   a.get("timeout", 60.0)),
                       ("goal",), ("robot", "planner", "tolerance", "match", "angle_tolerance", "timeout")),
    "pddl_problem_goal": Query(lambda kb, a: _q("planning.plan", "goal_problem")(kb, _goal(a), a.get("robot"), a.get("tolerance"), a.get("match")),
                               ("goal",), ("robot", "tolerance", "match")),
    "pddl_domain": Query(lambda kb, a: _q("planning.pddl", "pddl_domain")(kb)),
    "pddl_problem": Query(lambda kb, a: _q("planning.pddl", "pddl_problem")(kb, a["task"], a["object"], a["to"], a.get("robot")),
                          ("task", "object", "to"), ("robot",)),
    "temporal": Query(lambda kb, a: _q("situation.temporal", "query_temporal")(kb, a.get("at"), tuple(_strings(a["allen"], "allen")) if "allen" in a else None),
                      optional=("at", "allen")),
    "assert": Query(_assert, optional=("scene", "files", "ontology", "lab", "refuse_inconsistent"), writes=True),
    "retract": Query(_retract, ("ids",), writes=True),
}


class Server:
    """The knowledge base held open between requests; :meth:`handle` answers one line."""

    def __init__(self, path: str | None) -> None:
        self.path = kb_path(path)  # a ServerURL keeps its credentials; str() of it does not
        self.reader: Reader | None = None
        self.version: object = None
        # The kept Reader was compared with the KB's version since the lines being answered
        # arrived. The comparison is most of a kept answer's time (SQLite: a lock and a read of
        # the file's header, eight system calls), so lines read together share one (arrived()).
        self.current = False

    def arrived(self) -> None:
        """New request lines were read: the next answer compares the KB's version again. Every
        line read at once was sent before the read, so a write committed before any of them was
        sent is seen by all of them; a write during their answers is one after them."""
        self.current = False

    def _reader(self) -> Reader:
        if self.reader is not None:
            if self.current or self.reader.store.version() == self.version:
                self.current = True
                return self.reader
            self.close()  # another process wrote: drop every cached look-up
        store = backends.open_read(self.path)
        for name in changed_sources(store):
            notice(f"{name} changed since the knowledge base loaded it; the next write reads it again and re-reasons")
        self.reader = Reader(store, cache=True)
        self.version = store.version()
        self.current = True
        return self.reader

    def close(self) -> None:
        if self.reader is not None:
            self.reader.store.close()
            self.reader = None

    def handle(self, line: str, batched: bool = False) -> dict[str, Any]:
        """One request line's answer, from a Reader of the KB as it is now; ``batched``: as it
        was when the line's batch arrived (the caller calls :meth:`arrived` for each batch)."""
        if not batched:
            self.current = False
        rid = None
        try:
            try:
                request = json.loads(line)
            except json.JSONDecodeError as exc:
                raise UsageError(f"not JSON: {exc.msg} at column {exc.colno}",
                                 hint='send one object per line: {"id": 1, "query": "reach", "args": {"object": "can01"}}') from None
            if not isinstance(request, dict):
                raise UsageError("a request is a JSON object with 'query' and 'args'")
            rid = request.get("id")
            name, args = request.get("query"), request.get("args", {})
            if name == "ping":
                return {"id": rid, "result": "pong"}
            if name not in QUERIES:
                raise UsageError(f"unknown query {name!r}", hint=f"queries: ping, {', '.join(sorted(QUERIES))}")
            query = QUERIES[name]
            if not isinstance(args, dict):
                raise UsageError("'args' must be a JSON object")
            missing = [k for k in query.required if k not in args]
            unknown = sorted(set(args) - set(query.required) - set(query.optional))
            if missing or unknown:
                raise UsageError(f"{name}: " + "; ".join(([f"missing {', '.join(missing)}"] if missing else [])
                                                         + ([f"unknown {', '.join(unknown)}"] if unknown else [])),
                                 hint=f"{name} takes {', '.join(query.required + query.optional) or 'no args'}")
            if query.writes:
                self.close()  # the write opens its own connection; answers after it reload
                result = query.run(self.path, args)
            else:
                result = query.run(self._reader(), args)
        except PmkError as exc:
            return {"id": rid, "error": {"code": exc.exit_code, "type": type(exc).__name__, "message": exc.message, "hint": exc.hint}}
        except (TypeError, ValueError) as exc:  # a wrongly typed argument, say
            return {"id": rid, "error": {"code": 2, "type": "UsageError", "message": f"bad arguments: {exc}", "hint": None}}
        except Exception as exc:  # the environment's (a full disk), else a bug: report it, keep serving
            known = backends.explain(exc, self.path)
            if known is not None:
                return {"id": rid, "error": {"code": known.exit_code, "type": type(known).__name__, "message": known.message, "hint": known.hint}}
            return {"id": rid, "error": {"code": 3, "type": "InternalError", "message": f"{type(exc).__name__}: {exc}", "hint": None}}
        out: dict[str, Any] = {"id": rid, "result": result.data}
        if result.answer is not None:
            out["answer"] = result.answer
        warnings = [*take_notices(), *result.warnings]
        if warnings:
            out["warnings"] = warnings
        return out


# The HTTP status of an error answer, by its type: what it is for a client that reads only statuses.
STATUS = {"NotFoundError": 404, "Busy": 409, "EnvironmentProblem": 503, "InternalError": 500}


def http_status(answers: list[dict[str, Any]]) -> int:
    """200 when every request line was answered; else the gravest error's status (the body
    still holds every line's answer): 400 a bad request, 404 an unknown name, 409 another
    writer holds the knowledge base, 503 the machine (a read-only or full disk), 500 a bug."""
    errors = [a["error"] for a in answers if "error" in a]
    if not errors:
        return 200
    return max(500 if e.get("code") == 3 else STATUS.get(str(e.get("type")), 400) for e in errors)


def serve_lines(path: str | None, lines: Iterable[str], out: IO[str]) -> int:
    """Answer every non-blank line, each as soon as it is answered; returns how many were."""
    server = Server(path)
    count = 0
    try:
        for batch in _batches(lines):
            server.arrived()
            for line in batch:
                if not line.strip():
                    continue
                out.write(_encode(server.handle(line, batched=True)) + "\n")
                out.flush()
                count += 1
    finally:
        server.close()
    return count


def _batches(lines: Iterable[str]) -> Iterator[list[str]]:
    """The input's lines in the batches they arrived in: of a UTF-8 text stream (stdin), what
    one read of it gives (read1: what is there, else waits for some); of anything else, one
    line a batch."""
    buffer = getattr(lines, "buffer", None)
    encoding = getattr(lines, "encoding", None)
    if buffer is None or not hasattr(buffer, "read1") or not encoding or codecs.lookup(encoding).name != "utf-8":
        for line in lines:
            yield [line]
        return
    errors = getattr(lines, "errors", None) or "strict"  # as the text stream would decode
    start: list[bytes] = []  # the beginning of a line not yet ended
    while chunk := buffer.read1(1 << 16):
        if b"\n" not in chunk:
            start.append(chunk)
            continue
        first, *whole, rest = chunk.split(b"\n")
        batch = [b"".join((*start, first)), *whole]
        start = [rest]
        yield [line.decode("utf-8", errors) for line in batch]
    if any(start):  # the last line, without its newline
        yield [b"".join(start).decode("utf-8", errors)]


def serve_http(path: str | None, port: int, ready: Callable[[int], None] | None = None) -> None:
    """The same requests over HTTP on 127.0.0.1 only: POST one or more request lines, get the
    response lines back (application/x-ndjson). One request at a time, like the line server."""
    from http.server import BaseHTTPRequestHandler, HTTPServer

    server = Server(path)

    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:  # noqa: N802 - http.server's name
            length = int(self.headers.get("Content-Length") or 0)
            body = self.rfile.read(length).decode("utf-8", errors="replace")
            lines = [line for line in body.splitlines() if line.strip()] or [""]
            server.arrived()  # one request's lines arrived together
            answers = [server.handle(line, batched=True) for line in lines]
            data = "".join(_encode(a) + "\n" for a in answers).encode()
            self.send_response(http_status(answers))
            self.send_header("Content-Type", "application/x-ndjson")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def do_GET(self) -> None:  # noqa: N802 - a browser's: /show?view=top&object=can01, /show?task=serve&plan=wineglass01&to=PR5
            from urllib.parse import parse_qs, urlsplit

            url = urlsplit(self.path)
            if url.path.rstrip("/") != "/show":
                return self._send(404, "text/plain", b"pmk serves GET /show (a picture) and POST request lines\n")
            query = {k: v[-1] for k, v in parse_qs(url.query).items()}
            args: dict[str, Any] = {k: query[k] for k in ("view", "object", "robot") if k in query}
            if "task" in query:  # /show?task=serve&plan=wineglass01&to=PR5
                args["plan"] = {"task": query["task"], "object": query.get("plan", ""), "to": query.get("to", "")}
            answer = server.handle(json.dumps({"id": None, "query": "show", "args": args}))
            if "error" in answer:
                return self._send(http_status([answer]), "application/json", json.dumps(answer["error"]).encode())
            self._send(200, "image/svg+xml", answer["result"]["svg"].encode())

        def _send(self, status: int, kind: str, data: bytes) -> None:
            self.send_response(status)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def log_message(self, format: str, *args: Any) -> None:  # quiet: stdout/stderr stay clean
            pass

    try:
        httpd = HTTPServer(("127.0.0.1", port), Handler)
    except OSError as exc:
        raise UsageError(f"cannot listen on 127.0.0.1:{port}: {exc.strerror}", hint="choose another --http port (0 picks a free one)") from None
    if ready:
        ready(httpd.server_address[1])
    try:
        httpd.serve_forever()
    finally:
        httpd.server_close()
        server.close()
