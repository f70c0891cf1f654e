"""What core functions return: dataclasses that know their JSON shape and their table.

The CLI's one renderer turns any of them into a table, JSON or NDJSON; the core never prints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


class Vector(tuple):
    """A table cell that is a point or an interval: one column in a table ("0.40, -0.35,
    0.06"), one column per axis in CSV and TSV (position_x, position_y, position_z), so that a
    pipeline reads numbers, not a string to split."""

    axes: tuple[str, ...]

    def __new__(cls, values, axes: tuple[str, ...] = ("x", "y", "z")) -> Vector:
        self = super().__new__(cls, values)
        self.axes = axes
        return self


@dataclass
class Table:
    columns: list[str]
    rows: list[list[object]]  # cells: str, numbers, bool, None (empty), a list (of names), a Vector
    title: str | None = None
    brief: list[list[object]] | None = None  # what a table shows instead (a count, not 10,000 ids); JSON and CSV have it all


@dataclass(frozen=True)
class Step:
    """A stage of long work, for a progress display: stage ``index`` of ``total``, over
    ``count`` ``unit`` ("reasoning", 2, 4, 10000, "individuals")."""

    stage: str
    index: int
    total: int
    count: int
    unit: str


@dataclass
class Result:
    """Base: ``data`` is the JSON document; ``answer`` is False for a "no" (exit 1)."""

    data: object
    tables: list[Table] = field(default_factory=list)
    answer: bool | None = None
    warnings: list[str] = field(default_factory=list)
    text: str | None = None  # printed as it is instead of the tables (a PDDL file, say)

    @property
    def is_list(self) -> bool:
        return isinstance(self.data, list)


Progress = Callable[["str | Step"], None]  # how the core reports long work; the CLI draws it
