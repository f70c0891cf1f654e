"""The one renderer: any core Result as a table, JSON or NDJSON on stdout.

Tables are drawn with rich on a terminal; in a pipe they are plain aligned text, never
truncated, so `pmk query spatial | grep inside` sees every row. Diagnostics go to stderr.
"""

import json
import os
import sys
from enum import Enum

from pmk_cli.results import Result, Step, Table, Vector


class Format(str, Enum):
    table = "table"
    json = "json"
    ndjson = "ndjson"
    csv = "csv"
    tsv = "tsv"


def warn(message: str) -> None:
    sys.stderr.write(f"pmk: {message}\n")


_bar = None  # the progress display of the running command, if one is shown


def progress(message: str | Step) -> None:
    """Progress of long work, shown only to a person at a terminal: a message as a line, a
    Step as a bar over the stages with the counts (drawn by rich, gone when the work is)."""
    global _bar
    if not sys.stderr.isatty():
        return
    if isinstance(message, str):
        sys.stderr.write(f"pmk: {message}\n")
        sys.stderr.flush()
        return
    if _bar is None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        _bar = Progress(TextColumn("pmk: {task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                        console=Console(stderr=True), transient=True)
        _bar.start()
        _bar.add_task("", total=message.total)
    task = _bar.tasks[0].id
    _bar.update(task, completed=message.index - 1, total=message.total,
                description=f"{message.stage} {message.count:,} {message.unit}", refresh=True)  # each stage drawn, however short


def end_progress() -> None:
    """Take the progress display away (the command has finished, or failed)."""
    global _bar
    if _bar is not None:
        _bar.stop()
        _bar = None


def render(result: Result, fmt: Format) -> None:
    for message in result.warnings:
        warn(f"warning: {message}")
    try:
        if fmt is Format.json:
            sys.stdout.write(json.dumps(result.data, indent=2, ensure_ascii=False) + "\n")
        elif fmt is Format.ndjson:
            items = result.data if isinstance(result.data, list) else [result.data]
            sys.stdout.write("".join(json.dumps(i, ensure_ascii=False, separators=(",", ":")) + "\n" for i in items))
        elif result.text is not None:
            sys.stdout.write(result.text)
        elif fmt in (Format.csv, Format.tsv):
            sys.stdout.write(_delimited(result.tables, "," if fmt is Format.csv else "\t"))
        elif sys.stdout.isatty():
            _rich(result.tables)
        else:
            sys.stdout.write(_plain(result.tables))
        sys.stdout.flush()
    except BrokenPipeError:
        # The reader (`| head`) has had enough: that is not an error.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


def _number(value: float) -> str:
    """A figure as people read it: two decimals where that is exact (0.40, -0.35), else six
    significant digits (0.006, 1.61865): rounded here, at the display; JSON keeps the value."""
    if value != value or value in (float("inf"), float("-inf")):
        return str(value)
    return f"{value:.2f}" if abs(value - round(value, 2)) < 1e-9 and abs(value) < 1e6 else f"{value:.6g}"


def _text(value: object) -> str:
    """A cell for people: '-' when empty."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, Vector):  # one precision for every component: 0.0000, 0.0500, 0.9988
        two = all(abs(float(v) - round(float(v), 2)) < 1e-9 for v in value)
        return ", ".join(f"{float(v):.2f}" if two else f"{float(v):.4f}" for v in value) or "-"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_text(v) for v in value) or "-"
    return str(value)


def _field(value: object) -> str:
    """A cell for CSV and TSV: empty when empty, numbers in full."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(_field(v) for v in value)
    return str(value)


def _columns(table: Table) -> tuple[list[str], list[list[object]]]:
    """The table with each column of vectors (every filled cell a Vector of one length) spread
    over one column per axis."""
    widths = []
    for k in range(len(table.columns)):
        cells = [row[k] for row in table.rows if row[k] is not None]
        vectors = cells and all(isinstance(c, Vector) and len(c) == len(cells[0]) for c in cells)
        widths.append(cells[0].axes[:len(cells[0])] if vectors else None)  # type: ignore[union-attr]
    header: list[str] = []
    for name, axes in zip(table.columns, widths):
        base, unit = (name.split(" (", 1) + [""])[:2]  # "range (m)" -> "range_min (m)"
        header.extend([f"{base}_{axis}".replace(" ", "_") + (f" ({unit}" if unit else "") for axis in axes] if axes else [name])
    rows = []
    for row in table.rows:
        out: list[object] = []
        for cell, axes in zip(row, widths):
            out.extend((list(cell) if cell is not None else [None] * len(axes)) if axes else [cell])  # type: ignore[arg-type]
        rows.append(out)
    return header, rows


def _delimited(tables: list[Table], sep: str) -> str:
    """RFC 4180 CSV (or TSV) of each table; several tables (a feasibility report's) are
    separated by an empty line, each with its own header."""
    import csv
    import io

    out = io.StringIO()
    for i, table in enumerate(tables):
        if i:
            out.write("\n")
        writer = csv.writer(out, delimiter=sep, lineterminator="\n")
        header, rows = _columns(table)
        writer.writerow(header)
        writer.writerows([_field(v) for v in row] for row in rows)
    return out.getvalue()


def _plain(tables: list[Table]) -> str:
    out = []
    for table in tables:
        if table.title and len(tables) > 1:
            out.append(f"# {table.title}")
        cells = [[_text(v) for v in row] for row in (table.brief if table.brief is not None else table.rows)]
        widths = [max([len(c)] + [len(r[i]) for r in cells]) for i, c in enumerate(table.columns)]
        line = lambda row: "  ".join(v.ljust(w) for v, w in zip(row, widths)).rstrip()  # noqa: E731
        out.append(line(table.columns))
        out.extend(line(r) for r in cells)
        if len(tables) > 1:
            out.append("")
    return "\n".join(out).rstrip("\n") + "\n"


def _rich(tables: list[Table]) -> None:
    from rich.console import Console
    from rich.table import Table as RichTable

    console = Console()
    for table in tables:
        shown = RichTable(title=table.title, show_lines=False)
        for column in table.columns:
            shown.add_column(column, overflow="fold")
        for row in table.brief if table.brief is not None else table.rows:
            shown.add_row(*[_text(v) for v in row])
        console.print(shown)
