"""What core functions return: dataclasses that know their JSON shape and their table.

The CLI's one renderer turns any of them into a table, JSON or NDJSON; the core never prints.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Table:
    columns: list[str]
    rows: list[list[object]]
    title: str | None = None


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
