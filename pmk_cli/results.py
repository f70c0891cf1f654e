"""What core functions return: dataclasses that know their JSON shape and their table.

The CLI's one renderer turns any of them into a table, JSON or NDJSON; the core never prints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class Table:
    columns: list[str]
    rows: list[list[object]]
    title: str | None = None
    brief: list[list[object]] | None = None  # what a person at a terminal sees instead (a count, not 10,000 ids)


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
