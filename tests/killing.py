"""Run pmk and kill it with SIGKILL at one named stage of a write to a server KB (a helper of
tests/test_server_faults.py, run as a script: `python killing.py STAGE pmk ARGS...`): the
process dies as a robot's computer does, with no chance to clean up.

Stages, in the order a write runs: leased (the lease is held, nothing written), staged (the
first staging request has been applied), committed (the commit request has been applied, its
answer not read).
"""

import signal

from interrupting import run_armed, signal_at

from pmk_cli.storage.remote import lease, store
from pmk_cli.storage.remote.http import Endpoint

STAGES = ("leased", "staged", "committed")


def after(owner, name: str, when=lambda *a, **k: True) -> None:
    signal_at(owner, name, signal.SIGKILL, when, after=True)


def arm(stage: str) -> None:
    if stage == "leased":
        after(lease.Lease, "acquire")
    elif stage == "staged":
        after(Endpoint, "update", lambda self, text: "INSERT DATA" in text and store.STAGING in text)
    elif stage == "committed":
        after(Endpoint, "update", lambda self, text: "DELETE {" in text and "generation" in text)
    else:
        raise SystemExit(f"unknown stage {stage}; stages: {', '.join(STAGES)}")


if __name__ == "__main__":
    run_armed(arm)
