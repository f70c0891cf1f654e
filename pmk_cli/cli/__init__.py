"""The thin command line: parse, call one core function, render (:mod:`render`, the only
module that imports rich). See `pmk --help`.

Imports: every package (each command imports the core function it calls when it runs, so a
read never pays for the write path's imports). Even the commands are imported inside
:func:`main`, so that an interrupt while Python loads them gets pmk's one line, not a traceback.
"""

import os
import re
import sys

# pmk's numpy work is element-wise; OpenBLAS's worker threads only cost their start-up (70 ms
# of CPU per process here, competing with the main thread on a 2-core machine). A value the
# user sets wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

_MARKUP = re.compile(r"(\\*)(\[[a-zA-Z#/@][^[]*?\])")  # what rich would read as a style tag
INTERRUPTED = 130


def __getattr__(name: str):
    if name == "app":  # the Typer app, for tests and tools (typer.testing.CliRunner)
        return _app()
    raise AttributeError(name)


# The module that defines each top-level command but `query` (whose subcommands two modules
# define): a command run from the shell loads and converts only its own module's commands (typer
# converts every command it is given, signature and all: a tenth of `pmk list`'s start-up).
# tests/test_cli.py checks every command of the whole app is listed here or in query.
HOME = {"assert": "commands", "retract": "commands", "why": "commands", "list": "commands", "ontology": "commands", "kb": "commands",
        "lab": "labs", "feasible": "planning", "reach": "planning", "plan": "planning", "pddl": "planning",
        "serve": "planning", "show": "show"}


def _app(command: str | None = None):
    """The Typer app: every command, or with ``command`` (a top-level command's name) only it."""
    import importlib

    from pmk_cli.cli import commands

    if command not in HOME:
        from pmk_cli.cli import labs, planning, show  # noqa: F401 - they register their commands

        return commands.app
    importlib.import_module(f"pmk_cli.cli.{HOME[command]}")
    return _only(commands.app, command)


def _only(app, command: str):
    """A copy of ``app`` that holds only ``command`` (its callback and help stay the app's)."""
    import copy

    from typer.main import get_command_name

    small = copy.copy(app)
    small.registered_commands = [c for c in app.registered_commands
                                 if (c.name or get_command_name(c.callback.__name__)) == command]
    small.registered_groups = [g for g in app.registered_groups if g.name == command]
    return small


def _escape_help(cmd) -> None:
    """Help is drawn by rich, which reads "[default: ./pmk.kb]" or 'pip install "pmk-cli[fd]"' as
    style tags and drops them: escape every help text once, here, so authors write plain text."""
    for owner, attr in [(cmd, "help"), (cmd, "epilog"), (cmd, "short_help"), *((p, "help") for p in getattr(cmd, "params", ()))]:
        text = getattr(owner, attr, None)
        if text:
            setattr(owner, attr, _MARKUP.sub(lambda m: m.group(1) * 2 + "\\" + m.group(2), text))
    for sub in getattr(cmd, "commands", {}).values():
        _escape_help(sub)


def _click_errors():
    """click's exception classes, wherever this typer has them (0.26 carries its own click)."""
    import typer

    module = sys.modules[typer.BadParameter.__module__]
    return module.UsageError, module.ClickException, module.Abort, getattr(module, "NoArgsIsHelpError", ())


def _usage_error(exc, no_args) -> int:
    """A usage error as every other error: `pmk: error:` and a `hint:` line (not click's box)."""
    if isinstance(exc, no_args) and exc.ctx is not None:  # `pmk query`: the help is the answer
        exc.ctx.command.get_help(exc.ctx) and print(exc.ctx.get_help())
        return exc.exit_code
    message = exc.format_message()
    message = message[:1].lower() + message[1:] if message[:2] != message[:2].upper() else message
    ctx = getattr(exc, "ctx", None)
    hint = f"`{ctx.command_path} -h` shows the options and an example; usage: {ctx.get_usage().removeprefix('Usage: ')}" if ctx else \
        "`pmk -h` lists the commands"
    sys.stderr.write(f"pmk: error: {message.rstrip('.')}\nhint: {hint}\n")
    return exc.exit_code


def _run() -> int:
    import typer.main

    usage, other, abort, no_args = _click_errors()
    try:
        command = sys.argv[1] if len(sys.argv) > 1 and not os.environ.get("_PMK_COMPLETE") else None
        cli = typer.main.get_command(_app(command))
        _escape_help(cli)
        code = cli.main(prog_name="pmk", standalone_mode=False)
    except abort:  # an interrupt click saw first (it turns Ctrl-C into Abort)
        return INTERRUPTED
    except usage as exc:
        return _usage_error(exc, no_args)
    except other as exc:
        sys.stderr.write(f"pmk: error: {exc.format_message()}\n")
        return exc.exit_code
    return code if isinstance(code, int) else 0


def main() -> None:
    """Run one command and leave without the interpreter's teardown: every command has closed
    its knowledge base and files by the time it returns, and unloading numpy, sqlite3 and the
    rest cost 40 ms of a 450 ms assert here (median of 10, `os._exit` against a normal exit)."""
    try:
        try:
            code: object = _run()
        except SystemExit as exc:  # --help, completion, typer.Exit raised outside a command
            code = exc.code
    except KeyboardInterrupt:
        code = INTERRUPTED
    if code is None:
        code = 0
    elif not isinstance(code, int):  # sys.exit("message"): printed, status 1, as Python does
        print(code, file=sys.stderr)
        code = 1
    if code == INTERRUPTED:  # wherever the interrupt came: the one line that says what the KB holds
        from pmk_cli.commits import interrupted

        sys.stderr.write(f"pmk: {interrupted()}\n")
    replica = sys.modules.get("pmk_cli.storage.remote.replica")
    if replica is not None:  # a server KB's copy kept ahead of its cache file (a stream's writes): os._exit runs no atexit
        replica.flush()
    if sys.gettrace() is not None or sys.getprofile() is not None:
        sys.exit(code)  # a profiler, debugger or coverage tool: let it write its results
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, OSError):  # `pmk ... | head`: the reader left; nothing to tell it
        pass
    os._exit(code)
