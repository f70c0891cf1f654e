"""Run pmk with a real SIGINT sent to itself at one named stage of the write path (a helper of
tests/test_truthful.py, run as a script: `python interrupting.py STAGE pmk ARGS...`).

The signal is the one Ctrl-C sends, delivered by the kernel while the stage runs; the test then
compares pmk's message with what the knowledge base holds. Stages, in the order an assert runs:
"""

import os
import signal
import sys

from pmk_cli import commits
from pmk_cli.assertion import closure, scenes
from pmk_cli.cli import main, render
from pmk_cli.storage import sqlite

STAGES = ("parsing", "reasoning", "situation", "writing", "committing", "committed", "rendering")


def signal_at(owner, name: str, signum: int, when=lambda *a, **k: True, after: bool = False) -> None:
    """Replace ``owner.name`` so that this process gets ``signum`` from the kernel when a call
    matches ``when``: before the call runs, or ``after`` it returned."""
    real = getattr(owner, name)

    def wrapped(*args, **kwargs):
        hit = when(*args, **kwargs)
        if hit and not after:
            os.kill(os.getpid(), signum)
        out = real(*args, **kwargs)
        if hit and after:
            os.kill(os.getpid(), signum)
        return out

    setattr(owner, name, wrapped)


def interrupt_in(owner, name: str, when=lambda *a, **k: True) -> None:
    signal_at(owner, name, signal.SIGINT, when)


def arm(stage: str) -> None:
    if stage == "parsing":
        interrupt_in(scenes.scenes, "parse_scene")
    elif stage == "reasoning":
        interrupt_in(closure, "reason")
    elif stage == "situation":
        interrupt_in(closure, "update_situation")
    elif stage == "writing":  # the last statement of the transaction before its COMMIT
        interrupt_in(sqlite.SQLiteStore, "set_meta", lambda self, key, value: key == "generation")
    elif stage == "committing":  # COMMIT has returned; its record is not yet made (the deferred window)
        interrupt_in(commits, "record")
    elif stage == "committed":  # the transaction is over, the command not yet
        interrupt_in(sqlite.SQLiteStore, "close", lambda self: self.writable)
    elif stage == "rendering":
        interrupt_in(render, "_plain")
    else:
        raise SystemExit(f"unknown stage {stage}; stages: {', '.join(STAGES)}")


def run_armed(arm_at) -> None:
    """`python SCRIPT STAGE pmk ARGS...`: arm STAGE, then run pmk with ARGS in this process."""
    arm_at(sys.argv[1])
    sys.argv = sys.argv[2:]
    main()


if __name__ == "__main__":
    run_armed(arm)
