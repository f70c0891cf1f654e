"""One writer at a time across processes on one machine: an fcntl lock beside the file.

SQLite's own lock would serialise writers too, but cannot say who holds it; this one records
the holder, so a writer that gives up can name it.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pmk_cli.errors import Busy, KBError

LOCK_TIMEOUT_S = float(os.environ.get("PMK_LOCK_TIMEOUT", "30"))

_HELD: dict[str, int] = {}  # locks this process holds (a transaction inside a locked create)


@contextmanager
def write_lock(kb: Path) -> Iterator[None]:
    """One writer at a time, across processes: an fcntl lock on ``<kb>.lock``, waited for at
    most LOCK_TIMEOUT_S; the holder writes who it is there, so a timeout can say who holds it.
    (SQLite's own lock would serialise writers too, but cannot say who holds it.)"""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: SQLite's lock alone
        yield
        return
    import time

    lock = kb.with_name(kb.name + ".lock")
    key = str(lock.resolve())
    if _HELD.get(key):
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise KBError(f"cannot write {kb}: its lock file {lock} cannot be created ({exc.strerror})",
                      hint="writing needs write permission on the knowledge base's directory") from None
    try:
        deadline = time.monotonic() + LOCK_TIMEOUT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    holder = os.pread(fd, 1000, 0).decode("utf-8", errors="replace").strip() or "another process"
                    raise Busy(f"{kb} is being written by {holder}; gave up after {LOCK_TIMEOUT_S:g} s",
                                  hint="wait for it to finish (PMK_LOCK_TIMEOUT sets the wait), or stop that process") from None
                time.sleep(0.02)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} ({' '.join(sys.argv[:3])}) since {time.strftime('%H:%M:%S')}".encode(), 0)
        _HELD[key] = 1
        try:
            yield
        finally:
            _HELD.pop(key, None)
            os.ftruncate(fd, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
