"""`pmk serve`: JSON-lines round trips through a real server process, and over HTTP."""

import json
import os
import subprocess
import sys
import threading
import urllib.request

import pytest

from pmk_cli.service.server import Server, serve_http


def _serve(kb, lines: list[str]) -> list[dict]:
    env = {**os.environ, "PMK_KB": str(kb)}
    # cwd away from the source tree, so the installed package (with its ontology data) runs
    out = subprocess.run([sys.executable, "-m", "pmk_cli", "serve"], input="\n".join(lines) + "\n",
                         capture_output=True, text=True, env=env, timeout=120, cwd=kb.parent)
    assert out.returncode == 0, out.stderr
    return [json.loads(line) for line in out.stdout.splitlines()]


def test_round_trips_errors_and_an_assert_seen_by_later_answers(kb, scene_file):
    scene = {"pmk": 1, "objects": [{"id": "cup01", "class": "Cup", "pose": {"position": [0.40, 0.35, 0.10]}}]}  # clear of PR5, PR6
    replies = _serve(kb, [
        json.dumps({"id": 1, "query": "assert", "args": {"files": [scene_file("serve-wineglass")]}}),
        json.dumps({"id": 2, "query": "reach", "args": {"object": "wineglass01"}}),
        "{not json",
        json.dumps({"id": 4, "query": "teleport", "args": {}}),
        json.dumps({"id": 5, "query": "reach", "args": {"object": "cup01"}}),  # known, not yet perceived
        json.dumps({"id": 6, "query": "assert", "args": {"scene": scene}}),
        json.dumps({"id": 7, "query": "reach", "args": {"object": "cup01"}}),
        json.dumps({"id": 8, "query": "feasible", "args": {"object": "can01", "action": "pick"}}),
        json.dumps({"id": 9, "query": "reach", "args": {"objekt": "can01"}}),
        json.dumps([1, 2]),
        json.dumps({"id": 11, "query": "plan", "args": {"task": "serve", "object": "wineglass01", "to": "PR5"}}),
        json.dumps({"id": 12, "query": "assert", "args": {"scene": {"pmk": 2, "objects": []}}}),
        json.dumps({"id": 13, "query": "ping"}),
    ])
    by_id = {r["id"]: r for r in replies if r["id"] is not None}
    assert len(replies) == 13  # one response per request line, errors included
    assert by_id[1]["result"]["asserted"] == ["can01", "wineglass01"]
    assert by_id[2]["result"]["arms"] == ["yumi_right_arm"]
    assert replies[2] == {"id": None, "error": {"code": 2, "type": "UsageError", "message": "not JSON: Expecting property name enclosed in double quotes at column 2",
                                                "hint": 'send one object per line: {"id": 1, "query": "reach", "args": {"object": "can01"}}'}}
    assert by_id[4]["error"]["message"] == "unknown query 'teleport'"
    assert by_id[5]["error"]["code"] == 2 and "no pose" in by_id[5]["error"]["message"]
    assert by_id[7]["result"]["arms"] == ["yumi_left_arm"]  # the assert before it is seen
    assert by_id[8]["answer"] is False and by_id[8]["result"]["actions"][0]["reasons"][1] == "mass 0.55 kg over the 0.5 kg payload"
    assert "unknown objekt" in by_id[9]["error"]["message"]
    assert replies[9]["error"]["message"] == "a request is a JSON object with 'query' and 'args'"
    assert by_id[11]["answer"] is True and len(by_id[11]["result"]["plan"]) == 5
    assert by_id[12]["error"]["type"] == "InputError"  # and the server is still there:
    assert by_id[13]["result"] == "pong"


def test_a_write_by_another_process_is_seen(kb, scene_file, run):
    server = Server(str(kb))
    assert "error" in server.handle('{"id": 1, "query": "reach", "args": {"object": "wineglass01"}}')
    run("assert", scene_file("serve-wineglass"))  # the CLI, another connection
    assert server.handle('{"id": 2, "query": "reach", "args": {"object": "wineglass01"}}')["result"]["arms"] == ["yumi_right_arm"]
    server.close()


def test_kept_answers_follow_a_moved_object(kb, run, scene_file, tmp_path):
    """The server keeps what answers re-read (poses, types, the arms' checks) while the KB is
    unchanged: a move by another process, then one through the server, is seen by the next
    request all the same."""
    run("assert", scene_file("serve-wineglass"))
    server = Server(str(kb))

    def ask(query: str, **args) -> dict:
        return server.handle(json.dumps({"id": 1, "query": query, "args": args}))

    def glass_at(x: float, y: float, z: float) -> dict:
        return {"pmk": 1, "objects": [{"id": "wineglass01", "class": "Wineglass", "pose": {"position": [x, y, z]}}]}

    for _ in range(2):  # the second answers from what the first kept
        assert ask("reach", object="wineglass01")["result"] == {"object": "wineglass01", "arms": ["yumi_right_arm"], "position": [0.4, -0.35, 0.11]}
        assert ask("feasible", object="wineglass01", action="pick", arm="yumi_left_arm")["answer"] is False
    moved = tmp_path / "moved.json"  # to the left arm's side of the table, clear of PR5 and PR6
    moved.write_text(json.dumps(glass_at(0.40, 0.35, 0.10)))
    subprocess.run([sys.executable, "-m", "pmk_cli", "assert", str(moved), "--kb", str(kb)], check=True, capture_output=True,
                   timeout=120, cwd=tmp_path)
    assert ask("reach", object="wineglass01")["result"] == {"object": "wineglass01", "arms": ["yumi_left_arm"], "position": [0.4, 0.35, 0.1]}
    assert ask("feasible", object="wineglass01", action="pick", arm="yumi_left_arm")["answer"] is True
    assert "result" in ask("assert", scene=glass_at(0.40, -0.35, 0.11))  # back, through the server
    assert ask("reach", object="wineglass01")["result"]["arms"] == ["yumi_right_arm"]
    assert ask("feasible", object="wineglass01", action="pick", arm="yumi_left_arm")["answer"] is False
    server.close()


def test_a_serving_process_sees_a_write_between_two_lines(kb, run, scene_file, tmp_path):
    """Through stdin, where the lines read together share one version check: a line sent after
    another process's write is answered after it."""
    run("assert", scene_file("serve-wineglass"))
    proc = subprocess.Popen([sys.executable, "-m", "pmk_cli", "serve", "--kb", str(kb)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    assert proc.stdin and proc.stdout
    line = json.dumps({"id": 1, "query": "reach", "args": {"object": "wineglass01"}}) + "\n"
    try:
        proc.stdin.write(line * 3)  # three at once: one batch
        proc.stdin.flush()
        assert [json.loads(proc.stdout.readline())["result"]["arms"] for _ in range(3)] == [["yumi_right_arm"]] * 3
        moved = tmp_path / "moved.json"
        moved.write_text(json.dumps({"pmk": 1, "objects": [{"id": "wineglass01", "class": "Wineglass", "pose": {"position": [0.40, 0.35, 0.10]}}]}))
        subprocess.run([sys.executable, "-m", "pmk_cli", "assert", str(moved), "--kb", str(kb)], check=True, capture_output=True,
                       timeout=120, cwd=tmp_path)
        proc.stdin.write(line)
        proc.stdin.flush()
        assert json.loads(proc.stdout.readline())["result"]["arms"] == ["yumi_left_arm"]
    finally:
        proc.stdin.close()
        assert proc.wait(timeout=60) == 0


def test_http_on_localhost(kb, run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    ports: list[int] = []
    ready = threading.Event()
    thread = threading.Thread(target=serve_http, args=(str(kb), 0, lambda p: (ports.append(p), ready.set())), daemon=True)
    thread.start()
    assert ready.wait(10)
    body = b'{"id": 1, "query": "reach", "args": {"object": "can01"}}\n{"id": 2, "query": "ping"}\n'
    with urllib.request.urlopen(urllib.request.Request(f"http://127.0.0.1:{ports[0]}/", data=body, method="POST"), timeout=10) as reply:
        lines = [json.loads(line) for line in reply.read().decode().splitlines()]
    assert lines[0]["result"]["arms"] == ["yumi_left_arm", "yumi_right_arm"] and lines[1]["result"] == "pong"


@pytest.mark.parametrize("line, message", [
    ('{"id": 1, "query": "spatial", "args": {"eps": "wide"}}', "bad arguments"),
    ('{"id": 1, "query": "perception", "args": {"without": 3}}', "'without' must be"),
    ('{"id": 1, "query": "reach", "args": []}', "'args' must be a JSON object"),
])
def test_badly_typed_arguments_are_errors_not_crashes(kb, run, scene_file, line, message):
    run("assert", scene_file("serve-wineglass"))
    reply = Server(str(kb)).handle(line)
    assert reply["error"]["code"] == 2 and message in reply["error"]["message"]
