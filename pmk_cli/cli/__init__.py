"""The thin command line: parse, call one core function, render. See `pmk --help`."""

import os

# pmk's numpy work is element-wise; OpenBLAS's worker threads only cost their start-up (70 ms
# of CPU per process here, competing with the main thread on a 2-core machine). A value the
# user sets wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pmk_cli.cli import commands, planning  # noqa: E402,F401 - planning registers its commands

app = commands.app


def main() -> None:
    app(prog_name="pmk")
