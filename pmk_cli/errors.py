"""The one exception tree of pmk. The CLI maps it to exit codes in one place.

Exit codes (cli.md): 0 success, 1 a yes/no question answered "no" (not an exception: a
result carries it), 2 bad input or usage, with the knowledge base untouched. 3 is an internal
error, i.e. a bug in pmk.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input: where it is and how to fix it."""

    file: str
    where: str  # "object 'wineglass01'", "objects[3]", "" for the whole file
    field: str  # "pose.position", "" for the whole object
    message: str

    def __str__(self) -> str:
        place = ", ".join(part for part in (self.where, f"field '{self.field}'" if self.field else "") if part)
        return f"{self.file}: {place}: {self.message}" if place else f"{self.file}: {self.message}"


class PmkError(Exception):
    """Base of every error pmk reports to the user; ``exit_code`` is what the CLI returns."""

    exit_code = 2

    def __init__(self, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return self.message if not self.hint else f"{self.message}\nhint: {self.hint}"


class InputError(PmkError):
    """Bad input file(s): every problem found, so the user can fix them in one go."""

    def __init__(self, problems: list[Problem], hint: str | None = None) -> None:
        self.problems = problems
        count = len(problems)
        head = f"refused: {count} problem{'s' if count != 1 else ''} found, nothing was changed"
        super().__init__("\n".join([head] + [f"  - {p}" for p in problems]), hint)


class UsageError(PmkError):
    """A bad option value or combination."""


class NotFoundError(PmkError):
    """An object, arm, robot, region or sensor the knowledge base does not know."""


class KBError(PmkError):
    """The knowledge base is missing, unreadable or of another version."""


class OntologyError(PmkError):
    """An ontology file cannot be read or is unusable."""


class InconsistentError(PmkError):
    """The write would make the knowledge base inconsistent (an OWL 2 RL rule's conclusion is
    false), and it was asked to refuse that (`pmk assert --refuse-inconsistent`)."""


class InternalError(PmkError):
    exit_code = 3
