"""What this process has done to knowledge bases, so that a message about them is true.

An interrupt (Ctrl-C) can come at any moment, also after a write was committed: the message
then says what the knowledge base holds, not "unchanged". A commit and its record here are one
step that SIGINT cannot split (:func:`committing` defers it until both are done), and a write
whose outcome cannot be known (a request to a server that was cut off) is recorded as such.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from enum import Enum


class Outcome(str, Enum):
    committed = "committed"
    unknown = "unknown"  # sent to a server, and the answer never came


_done: dict[str, Outcome] = {}  # location (as shown to users) -> what happened to it


def record(location: object, outcome: Outcome | None) -> None:
    """Say what happened to ``location``; None: nothing after all (a write that conflicted)."""
    if outcome is None:
        _done.pop(str(location), None)
    else:
        _done[str(location)] = outcome


def outcomes() -> dict[str, Outcome]:
    return dict(_done)


def reset() -> None:
    """Forget (a server process between two requests)."""
    _done.clear()


@contextmanager
def committing(location: object) -> Iterator[None]:
    """The block commits a write to ``location``: an interrupt arriving inside it is held back
    until the commit is recorded, then raised, so the interrupt's message knows."""
    held: list[int] = []
    defer = threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if defer:
        signal.signal(signal.SIGINT, lambda signum, frame: held.append(signum))
    try:
        yield
        record(location, Outcome.committed)
    finally:
        if defer:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    if held:
        raise KeyboardInterrupt


_notices: list[str] = []  # what a read found out about the knowledge base's files, told once


def notice(message: str) -> None:
    if message not in _notices:
        _notices.append(message)


def take_notices() -> list[str]:
    """The notices so far, and forget them (each is told once)."""
    out = list(_notices)
    _notices.clear()
    return out


def interrupted() -> str:
    """The one line an interrupted command prints about the knowledge bases it touched."""
    if not _done:
        return "interrupted; the knowledge base is unchanged"
    parts = []
    for where, outcome in sorted(_done.items()):
        if outcome is Outcome.committed:
            parts.append(f"after the write was committed: {where} holds this command's changes")
        else:
            parts.append(f"while the write to {where} was being applied: it may or may not hold this command's changes "
                         f"(`pmk list objects --kb {where}` shows which)")
    return "interrupted " + "; ".join(parts)
