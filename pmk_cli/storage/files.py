"""The files pmk writes besides the knowledge base (a backup, a picture): whole or not at all."""

from __future__ import annotations

from pathlib import Path

from pmk_cli.errors import explain_os_error


def write_atomically(target: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``target`` and rename it into place, so a
    half-written file never takes the place of a good one; an OS error (a read-only folder, a
    full disk) is one message naming ``target``."""
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        tmp.write_bytes(data)
        tmp.replace(target)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)  # a full disk's half-written copy
        except OSError:
            pass  # never made (the folder cannot be written)
        raise explain_os_error(OSError(exc.errno, exc.strerror, str(target)), "write") from None
