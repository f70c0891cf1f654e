"""Which backend a knowledge-base location means, and opening it: the one place that knows.

A location is what ``--kb`` / ``PMK_KB`` say, else ``./pmk.kb``. Today every location is an
SQLite file (:mod:`sqlite`); a server backend adds its scheme here and nowhere else.
"""

from __future__ import annotations

import os
from contextlib import AbstractContextManager
from pathlib import Path

from pmk_cli.storage.protocol import Backend

DEFAULT_KB = "pmk.kb"


def kb_path(path: str | os.PathLike[str] | None) -> Path:
    """--kb, else $PMK_KB, else ./pmk.kb."""
    chosen = path if path not in (None, "") else os.environ.get("PMK_KB") or DEFAULT_KB
    return Path(chosen)


def exists(location: str | os.PathLike[str] | None) -> bool:
    return kb_path(location).exists()


def open_read(location: str | os.PathLike[str] | None, any_schema: bool = False) -> Backend:
    """Open for reading; ``any_schema`` (export) accepts knowledge bases of older pmk versions."""
    from pmk_cli.storage.sqlite import SQLiteStore

    return SQLiteStore.open_read(kb_path(location), any_schema)


def open_write(location: str | os.PathLike[str] | None) -> Backend:
    """Open an existing knowledge base for writing."""
    from pmk_cli.storage.sqlite import SQLiteStore

    return SQLiteStore.open_write(kb_path(location))


def create(location: str | os.PathLike[str] | None) -> AbstractContextManager[Backend]:
    """A new knowledge base, in place only when the block succeeds (nothing is left behind by
    a failed first write); raises KBAppeared when another process created it meanwhile."""
    from pmk_cli.storage.sqlite import SQLiteStore

    return SQLiteStore.create(kb_path(location))
