"""Options every command shares, and the decorator that gives every command the same output
options, the same error handling and the same exit codes."""

import functools
import inspect
import sys
from typing import Annotated, Optional

import typer

from pmk_cli.cli.render import Format, end_progress, render


def names(kind: str):
    """Shell completion of an argument from the knowledge base's names of one kind (`pmk list`).
    Completion must never print: a missing or damaged KB completes nothing."""

    def complete(ctx: typer.Context, incomplete: str) -> list[str]:
        try:
            from pmk_cli.storage.reader import opened

            with opened(ctx.params.get("kb")) as reader:
                found = reader.names(kind)
        except Exception:  # noqa: BLE001 - see the docstring
            return []
        return [n for n in found if n.lower().startswith(incomplete.lower())]

    return complete


def a_name(kb: str | None, kind: str, placeholder: str) -> str:
    """One of the knowledge base's names of a kind, for a hint's example (so that a hint in a
    user's lab names their arm, not the case study's); ``placeholder`` where it has none or
    cannot be read (the command's own error says why, if it matters)."""
    try:
        from pmk_cli.storage.reader import opened

        with opened(kb) as reader:
            found = reader.names(kind)
    except Exception:  # noqa: BLE001 - a hint never fails the command it helps
        return placeholder
    return found[0] if found else placeholder


KbOpt = Annotated[Optional[str], typer.Option("--kb", envvar="PMK_KB", show_envvar=True, metavar="PATH|URL",
                                              help="Knowledge base: a file [default: ./pmk.kb], or a SPARQL 1.1 server's query "
                                                   "endpoint (http://host:7878/query), shared by every robot that points at it.")]
ParentsOpt = Annotated[bool, typer.Option("--parents", help="Create the missing directories of a new knowledge base file (as mkdir -p); without it a missing directory is refused, as a typo.")]
LabOpt = Annotated[Optional[list[str]], typer.Option("--lab", "-l", metavar="LAB|FILE",
                   help="A lab: a bundled one by name (ioc-lab) or a lab file (YAML or JSON, docs/lab-format.md); "
                        "the knowledge base remembers it. Repeatable. A new KB without one takes $PMK_LAB's.")]
PackagePathOpt = Annotated[Optional[list[str]], typer.Option("--package-path", metavar="DIR",
                           help="Where a lab's package:// names (URDFs) are found, as ROS_PACKAGE_PATH. Repeatable.")]


def use_package_path(dirs: Optional[list[str]]) -> None:
    """--package-path: before $PMK_PACKAGE_PATH and $ROS_PACKAGE_PATH, for this command."""
    import os

    if dirs:
        os.environ["PMK_PACKAGE_PATH"] = os.pathsep.join([*dirs, *filter(None, [os.environ.get("PMK_PACKAGE_PATH")])])


IriOpt = Annotated[bool, typer.Option("--iri", help="Print full IRIs instead of local names.")]
ProbOpt = Annotated[bool, typer.Option("--prob", help="With each answer, how likely it is given the poses' uncertainty (sigma or covariance in the scene; docs/uncertainty.md).")]
MinProbOpt = Annotated[Optional[float], typer.Option("--min-prob", metavar="P", help="With --prob: only answers at least this likely [default: 0.05].")]
SamplesOpt = Annotated[int, typer.Option("--samples", metavar="N", help="With --prob: poses drawn per uncertain object.")]
SeedOpt = Annotated[int, typer.Option("--seed", help="With --prob: the draws' seed (the same seed, the same numbers).")]


def chance(prob: bool, min_prob: float | None, samples: int, seed: int):
    """The core's Chance when a probability is asked for (--prob, or --min-prob alone), else None."""
    if not prob and min_prob is None:
        return None
    from pmk_cli.situation.query import Chance

    return Chance(0.05 if min_prob is None else min_prob, samples, seed)
OntologyOpt = Annotated[Optional[list[str]], typer.Option("--ontology", "-o", metavar="FILE",
                        help="Add an ontology file (Turtle or RDF/XML); the knowledge base remembers it. Repeatable.")]

_OUTPUT = [
    inspect.Parameter("json_", inspect.Parameter.KEYWORD_ONLY, default=False,
                      annotation=Annotated[bool, typer.Option("--json", help="One JSON document on stdout.")]),
    inspect.Parameter("ndjson", inspect.Parameter.KEYWORD_ONLY, default=False,
                      annotation=Annotated[bool, typer.Option("--ndjson", help="One JSON object per line.")]),
    inspect.Parameter("csv_", inspect.Parameter.KEYWORD_ONLY, default=False,
                      annotation=Annotated[bool, typer.Option("--csv", help="The table as CSV: a header row, then one row per table row.")]),
    inspect.Parameter("tsv", inspect.Parameter.KEYWORD_ONLY, default=False,
                      annotation=Annotated[bool, typer.Option("--tsv", help="The table as tab-separated values.")]),
]


def missing(ctx: typer.Context, message: str) -> Exception:
    """A usage error found inside a command (arguments that go together), shown as click's own
    are: `pmk: error: missing argument 'OBJ'` and the command's usage as the hint."""
    return sys.modules[typer.BadParameter.__module__].UsageError(message, ctx=ctx)


def command(func):
    """Wrap a command that returns a core Result: add --json/--ndjson/--csv/--tsv, render the result,
    exit 1 for a "no", and turn every pmk error into its message and exit code."""
    signature = inspect.signature(func)

    @functools.wraps(func)
    def wrapper(*args, json_: bool = False, ndjson: bool = False, csv_: bool = False, tsv: bool = False, **kwargs):
        from pmk_cli.errors import PmkError

        chosen = [f for f, on in ((Format.json, json_), (Format.ndjson, ndjson), (Format.csv, csv_), (Format.tsv, tsv)) if on]
        if len(chosen) > 1:
            sys.stderr.write(f"pmk: error: choose one output format, not {' and '.join('--' + f.value for f in chosen)}\n")
            raise typer.Exit(2)
        fmt = chosen[0] if chosen else Format.table
        try:
            try:
                result = func(*args, **kwargs)
            finally:
                end_progress()
            from pmk_cli.commits import take_notices

            result.warnings[:0] = [n for n in take_notices() if n not in result.warnings]
            render(result, fmt)
        except PmkError as exc:
            sys.stderr.write(f"pmk: error: {exc}\n")
            raise typer.Exit(exc.exit_code) from None
        except typer.Exit:
            raise
        except typer.BadParameter as exc:  # a parameter check inside a command: usage, not a bug
            sys.stderr.write(f"pmk: error: {exc.format_message()}\n")
            raise typer.Exit(2) from None
        except sys.modules[typer.BadParameter.__module__].UsageError:  # missing(): the CLI's usage error, with the usage
            raise
        except KeyboardInterrupt:  # main() says what the knowledge base holds
            raise typer.Exit(130) from None
        except Exception as exc:  # the environment's (a full disk), else a bug: one line, never a traceback
            from pmk_cli.storage.backends import explain

            known = explain(exc, kwargs.get("kb"))
            if known is not None:
                sys.stderr.write(f"pmk: error: {known}\n")
                raise typer.Exit(known.exit_code) from None
            sys.stderr.write(f"pmk: internal error: {type(exc).__name__}: {exc}\n"
                             "pmk: this is a bug in pmk; please report it with the command you ran\n")
            raise typer.Exit(3) from None
        if result.answer is False:
            raise typer.Exit(1)

    wrapper.__signature__ = signature.replace(parameters=[*signature.parameters.values(), *_OUTPUT])
    wrapper.__annotations__ = {**func.__annotations__, **{p.name: p.annotation for p in _OUTPUT}}
    return wrapper
