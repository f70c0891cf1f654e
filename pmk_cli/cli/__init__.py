"""The thin command line: parse, call one core function, render (:mod:`render`, the only
module that imports rich). See `pmk --help`.

Imports: every package (each command imports the core function it calls when it runs, so a
read never pays for the write path's imports).
"""

import os
import re
import sys

# pmk's numpy work is element-wise; OpenBLAS's worker threads only cost their start-up (70 ms
# of CPU per process here, competing with the main thread on a 2-core machine). A value the
# user sets wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pmk_cli.cli import commands, planning, show  # noqa: E402,F401 - planning and show register their commands

app = commands.app
_MARKUP = re.compile(r"(\\*)(\[[a-zA-Z#/@][^[]*?\])")  # what rich would read as a style tag


def _escape_help(cmd) -> None:
    """Help is drawn by rich, which reads "[default: ./pmk.kb]" or 'pip install "pmk[fd]"' as
    style tags and drops them: escape every help text once, here, so authors write plain text."""
    for owner, attr in [(cmd, "help"), (cmd, "epilog"), (cmd, "short_help"), *((p, "help") for p in getattr(cmd, "params", ()))]:
        text = getattr(owner, attr, None)
        if text:
            setattr(owner, attr, _MARKUP.sub(lambda m: m.group(1) * 2 + "\\" + m.group(2), text))
    for sub in getattr(cmd, "commands", {}).values():
        _escape_help(sub)


def main() -> None:
    """Run one command and leave without the interpreter's teardown: every command has closed
    its knowledge base and files by the time it returns, and unloading numpy, sqlite3 and the
    rest cost 40 ms of a 450 ms assert here (median of 10, `os._exit` against a normal exit)."""
    import typer.main

    cli = typer.main.get_command(app)
    _escape_help(cli)
    try:
        cli.main(prog_name="pmk")
        code: object = 0
    except SystemExit as exc:
        code = exc.code
    if code is None:
        code = 0
    elif not isinstance(code, int):  # sys.exit("message"): printed, status 1, as Python does
        print(code, file=sys.stderr)
        code = 1
    if sys.gettrace() is not None or sys.getprofile() is not None:
        sys.exit(code)  # a profiler, debugger or coverage tool: let it write its results
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, OSError):  # `pmk ... | head`: the reader left; nothing to tell it
        pass
    os._exit(code)
