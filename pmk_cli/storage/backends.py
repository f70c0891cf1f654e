"""Which backend a knowledge-base location means, and opening it: the one place that knows.

A location is what ``--kb`` / ``PMK_KB`` say, else ``./pmk.kb``: a path is the embedded SQLite
file (:mod:`sqlite`, the default); an ``http://`` or ``https://`` URL is a SPARQL 1.1 server's
query endpoint (:mod:`remote`), shared by every robot that points at it.
"""

from __future__ import annotations

import os
import random
import time
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TypeVar, Union

from pmk_cli.errors import Busy, KBError, PmkError, explain_os_error
from pmk_cli.storage.protocol import Backend, WriteConflict
from pmk_cli.storage.remote.http import ServerURL, is_server

DEFAULT_KB = "pmk.kb"
CONFLICT_ATTEMPTS = 20
conflicts = 0  # writes redone in this process because another writer committed first (bench/server_kb.py)
Location = Union[Path, ServerURL]
T = TypeVar("T")


def kb_path(path: str | os.PathLike[str] | None) -> Location:
    """--kb, else $PMK_KB, else ./pmk.kb: a Path, or a ServerURL (which prints without credentials)."""
    chosen = path if path not in (None, "") else os.environ.get("PMK_KB") or DEFAULT_KB
    if isinstance(chosen, ServerURL):
        return chosen
    if is_server(chosen):
        return ServerURL(str(chosen))
    return Path(chosen)


def is_remote(location: str | os.PathLike[str] | None) -> bool:
    return isinstance(kb_path(location), ServerURL)


def _backend(location: Location):
    if isinstance(location, ServerURL):
        from pmk_cli.storage.remote.store import RemoteStore

        return RemoteStore
    from pmk_cli.storage.sqlite import SQLiteStore

    return SQLiteStore


def exists(location: str | os.PathLike[str] | None) -> bool:
    target = kb_path(location)
    if isinstance(target, ServerURL):
        from pmk_cli.storage.remote.http import Endpoint
        from pmk_cli.storage.remote.store import RemoteStore

        return RemoteStore(Endpoint.at(target), writable=False).exists()
    return target.exists()


def open_read(location: str | os.PathLike[str] | None, any_schema: bool = False) -> Backend:
    """Open for reading; ``any_schema`` (export) accepts knowledge bases of older pmk versions."""
    target = kb_path(location)
    return _backend(target).open_read(target, any_schema)


def open_write(location: str | os.PathLike[str] | None) -> Backend:
    """Open an existing knowledge base for writing."""
    target = kb_path(location)
    return _backend(target).open_write(target)


def prepare_new(location: str | os.PathLike[str] | None, parents: bool = False) -> None:
    """Before any work on a write that may create the knowledge base: a file KB whose directory
    does not exist is a typo more often than a wish, so it is refused unless ``parents`` (the
    commands' --parents) asks for the directories, as every other output path is."""
    target = kb_path(location)
    if isinstance(target, ServerURL) or target.exists() or target.parent.is_dir():
        return
    if not parents:
        missing = target.parent
        while not missing.parent.is_dir() and missing.parent != missing:
            missing = missing.parent
        raise KBError(f"no directory {target.parent} for the knowledge base {target} ({missing} does not exist)",
                      hint="check the path for a typo; to create the directories, add --parents (or run mkdir -p first)")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise explain_os_error(exc, "create") from None


def create(location: str | os.PathLike[str] | None) -> AbstractContextManager[Backend]:
    """A new knowledge base, in place only when the block succeeds (nothing is left behind by
    a failed first write); raises KBAppeared when another process created it meanwhile."""
    target = kb_path(location)
    return _backend(target).create(target)


def explain(exc: BaseException, location: str | os.PathLike[str] | None) -> PmkError | None:
    """An error of the environment raised anywhere in a command (SQLite's, the operating
    system's), as what it means for the user; None for anything else (a bug)."""
    if type(exc).__module__ == "sqlite3":
        from pmk_cli.storage.sqlite import explain as explain_sqlite

        return explain_sqlite(exc, kb_path(location))
    if isinstance(exc, OSError):
        return explain_os_error(exc)
    return None


def retrying(write: Callable[[], T]) -> T:
    """Run ``write`` (which opens the KB, reads and writes it) again while another writer
    committed first (a server KB's optimistic concurrency: storage.remote.WriteConflict), with
    a random back-off; a file KB never conflicts (its writers wait for the lock)."""
    global conflicts
    for attempt in range(CONFLICT_ATTEMPTS):
        try:
            return write()
        except WriteConflict:
            conflicts += 1
            time.sleep(random.uniform(0, 0.05 * (attempt + 1)))
    raise Busy(f"gave up after {CONFLICT_ATTEMPTS} conflicts with other writers",
                  hint="other processes write to this knowledge base continuously; try again")
