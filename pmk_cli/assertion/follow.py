"""`pmk assert --follow`: a stream of perception, one write per document (or per batch, at a
rate the user sets), every reader seeing the KB as of the last write.

A stream is YAML documents separated by ``---`` lines (what ``rostopic echo`` and ``ros2
topic echo`` print, or scenes), or JSON Lines (one scene or message per line). Each document
is its own all-or-nothing write: a bad document is reported (with its number) and changes
nothing, and the stream goes on; an unusable knowledge base (unreachable, read-only) ends it.
The stream is read by a thread, so that a slow write never blocks the producer: with
``rate``, the documents that arrived while the last write ran are written together (a later
pose of an object replaces an earlier one, as in one assert of several files).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from pmk_cli import commits
from pmk_cli.errors import InputError, NotFoundError, PmkError, UsageError

MAX_DOCUMENT = 64 * 1024 * 1024


@dataclass
class Written:
    """One write of the stream, as reported (a JSON line with --json)."""

    documents: list[int]  # the stream's document numbers (from 1) it wrote
    asserted: list[str] = field(default_factory=list)
    facts: int = 0
    warnings: list[str] = field(default_factory=list)
    error: str | None = None  # why nothing was written, for a refused document (it names the document when a problem is its)


@dataclass
class Followed:
    documents: int = 0
    writes: int = 0
    interrupted: bool = False
    in_flight: str | None = None  # what an interrupt during a write did to it
    refused: list[dict[str, object]] = field(default_factory=list)  # {"documents", "error"} of each refused write
    unfinished: bool = False  # stopped with a document begun and not ended (no '---' after it yet): not written
    kb: str = ""


def follow_stream(stream: str, path: str | None, report: Callable[[Written], None], rate: float | None = None,
                  ontology: Sequence[str] = (), labs: Sequence[str] = (), fmt: str = "auto", tail: bool = False,
                  **options: object) -> Followed:
    """`pmk assert --follow STREAM`: ``stream`` a file or '-' (standard input); ``tail``: a
    regular file is read on as it grows (`tail -F`), until Ctrl-C; ``options`` those of
    :func:`scenes.assert_data`."""
    import sys

    from pmk_cli.assertion.scenes import assert_data
    from pmk_cli.errors import explain_os_error
    from pmk_cli.storage.backends import kb_path

    split([], fmt)  # refuse a format it cannot follow before anything is read
    kept: list[dict[str, object]] = []

    def write(sources: list[tuple[str, bytes]]):
        found, messages = split(sources, fmt)
        return assert_data(path, found, ontology, messages=messages, labs=labs, **options)  # type: ignore[arg-type]

    def noted(written: Written) -> None:
        if written.error:
            kept.append({"documents": written.documents, "error": written.error})
        report(written)

    if tail and stream == "-":
        raise UsageError("--tail reads a file as it grows; standard input waits for its writer already",
                         hint="pmk assert --follow detections.log --tail")
    if stream == "-":
        done = follow(sys.stdin.buffer, write, noted, rate, "stdin")
    else:
        try:
            handle = open(stream, "rb")
        except OSError as exc:
            raise explain_os_error(exc, "read") from None
        done = follow(Growing(stream, handle) if tail else handle, write, noted, rate, Path(stream).name)  # type: ignore[arg-type]
        if not done.interrupted:  # an interrupt leaves the reading thread blocked in a read of it: closing would
            handle.close()        # wait for that read (a FIFO whose writer keeps it open: forever), so it is left
    done.refused, done.kb = kept, str(kb_path(path))
    return done


class Growing:
    """A regular file read as it grows, as `tail -F` reads it: at its end, readline waits for
    the rest of the line; a file truncated (a log restarted) is read again from its start,
    and one replaced (rotated: another file at the path) is reopened. It never ends: Ctrl-C
    does. A YAML document is written when the '---' line after it arrives; a JSON line at its
    newline."""

    POLL = 0.1  # s between looks at the file's end: a tenth of a second of latency, no busy loop

    def __init__(self, path: str, handle: BinaryIO) -> None:
        import os

        self.path, self.handle = path, handle
        self.inode = os.fstat(handle.fileno()).st_ino

    def readline(self) -> bytes:
        import os

        line = b""
        while True:
            part = self.handle.readline()
            line += part
            if line.endswith(b"\n"):
                return line
            if part:
                continue  # the line's end has not been written yet
            try:
                now = os.stat(self.path)
            except OSError:  # moved away and not yet replaced: wait for the new one
                now = None
            if now is not None and now.st_ino != self.inode:
                self.handle.close()
                self.handle = open(self.path, "rb")
                self.inode = os.fstat(self.handle.fileno()).st_ino
                continue
            if now is not None and now.st_size < self.handle.tell():
                self.handle.seek(0)  # truncated: the log starts again
                line = b""
                continue
            time.sleep(self.POLL)

    def close(self) -> None:
        self.handle.close()


def documents(stream: BinaryIO, pending: list[bytes] | None = None) -> Iterator[bytes]:
    """The stream's documents as they arrive: YAML documents between ``---`` lines, or one
    JSON object per line. Comment-only or empty documents are skipped. ``pending`` holds the
    lines of the document begun and not yet ended (what an interrupt leaves unwritten)."""
    buffer: list[bytes] = [] if pending is None else pending
    size = 0
    for line in iter(stream.readline, b""):
        text = line.strip()
        if text == b"---" or text.startswith(b"--- ") or text == b"...":
            if _content(buffer):
                yield b"".join(buffer)
            buffer.clear()
            size = 0
            continue
        if not _content(buffer) and text.startswith(b"{") and text.endswith(b"}"):
            yield line  # a JSON line: a document of its own
            buffer.clear()
            size = 0
            continue
        buffer.append(line)
        size += len(line)
        if size > MAX_DOCUMENT:
            raise UsageError(f"a document of the stream is over {MAX_DOCUMENT // (1024 * 1024)} MiB without a '---' line",
                             hint="separate documents with '---' lines (rostopic echo does), or send one JSON object per line")
    if _content(buffer):
        yield b"".join(buffer)


def _content(lines: list[bytes]) -> bool:
    return any(x.strip() and not x.lstrip().startswith(b"#") for x in lines)


def follow(stream: BinaryIO, write: Callable[[list[tuple[str, bytes]]], object], report: Callable[[Written], None],
           rate: float | None = None, label: str = "stream") -> Followed:
    """Write each document of ``stream`` (``write`` takes [(name, bytes)] and returns an
    AssertResult); ``rate`` writes per second at most, batching what arrives meanwhile."""
    if rate is not None and not 0 < rate < 1e6:
        raise UsageError(f"--rate takes writes per second (a number > 0), got {rate}")
    arrived: queue.Queue[tuple[int, bytes] | BaseException | None] = queue.Queue()
    pending: list[bytes] = []

    def read() -> None:
        try:
            for number, data in enumerate(documents(stream, pending), 1):
                arrived.put((number, data))
        except BaseException as exc:  # noqa: BLE001 - handed to the writing thread, which reports it
            arrived.put(exc)
        arrived.put(None)

    threading.Thread(target=read, name="pmk-follow", daemon=True).start()
    done, ended, last = Followed(), False, 0.0
    try:
        while not ended:
            batch: list[tuple[int, bytes]] = []
            item = arrived.get()
            while True:
                if item is None:
                    ended = True
                    break
                if isinstance(item, BaseException):
                    raise item
                batch.append(item)
                if rate is None:
                    break
                wait = last + 1 / rate - time.monotonic()
                try:
                    item = arrived.get(timeout=max(wait, 0)) if wait > 0 else arrived.get_nowait()
                except queue.Empty:
                    break
            if not batch:
                continue
            done.documents += len(batch)
            last = time.monotonic()
            _write(batch, write, report, done, label)
    except KeyboardInterrupt:
        done.interrupted = True
        done.unfinished = _content(list(pending))
    return done


def _write(batch: list[tuple[int, bytes]], write: Callable, report: Callable[[Written], None], done: Followed,
           label: str = "stream") -> None:
    numbers = [n for n, _ in batch]
    commits.reset()
    try:
        result = write([(f"{label} document {n}", data) for n, data in batch])
    except KeyboardInterrupt:
        done.in_flight = "written" if commits.outcomes() else "not written"
        if commits.outcomes():
            done.writes += 1
        raise
    except (InputError, UsageError, NotFoundError) as exc:  # this document's fault: nothing written, the stream goes on
        report(Written(numbers, error=_one_line(exc)))
        return
    done.writes += 1
    report(Written(numbers, list(result.asserted), result.facts, list(result.warnings)))  # type: ignore[attr-defined]


def _one_line(exc: PmkError) -> str:
    text = "; ".join(str(p) for p in exc.problems) if isinstance(exc, InputError) else exc.message
    return " ".join(text.split())[:2000]


def split(sources: list[tuple[str, bytes]], fmt: str) -> tuple[list[tuple[str, bytes]], list[tuple[str, list]]]:
    """The documents of a batch as scenes and as perceived messages (echo documents), by
    content as `pmk assert` tells files apart, or as ``fmt`` says."""
    from pmk_cli.perception import inputs
    from pmk_cli.perception.ros import echo

    if fmt not in inputs.FORMAT_NAMES or fmt == "bag":
        raise UsageError(f"--follow reads scenes and echo documents, not --format {fmt}",
                         hint="a bag is a file: assert it without --follow")
    found: tuple[list[tuple[str, bytes]], list[tuple[str, list]]] = ([], [])
    for name, data in sources:
        if fmt == "scene" or (fmt == "auto" and inputs._is_scene(data)):
            found[0].append((name, data))
        else:
            found[1].append((name, echo.read(name, data, None if fmt == "auto" else fmt)))
    return found
