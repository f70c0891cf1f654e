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


DISTRIBUTION = "pmk-cli"  # the name on the package index; the command is `pmk`, the package pmk_cli


def install_hint(extra: str) -> str:
    """How to install an optional extra, from the package index and from a clone."""
    return f'pip install "{DISTRIBUTION}[{extra}]" (from a clone of the repository: pip install ".[{extra}]")'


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


class Busy(KBError):
    """Another writer holds the knowledge base longer than this one would wait (HTTP 409)."""


class KBDamaged(KBError):
    """The knowledge base file is a damaged SQLite file (truncated, overwritten): `pmk kb
    check` answers "no" (exit 1) and every other command stops with exit 2."""

    def __init__(self, path: object, detail: str, hint: str | None = None, message: str | None = None) -> None:
        self.path, self.detail = path, detail
        super().__init__(message or f"{path} is damaged ({detail})",
                         hint=hint or f"`pmk kb check --kb {path}` describes it; restore the last backup with "
                                      f"`pmk kb import BACKUP.nq --kb NEW.kb` (backups: `pmk kb export --out BACKUP.nq`)")


class EnvironmentProblem(PmkError):
    """The machine, not the input: a read-only file or directory, permission denied, a full
    disk. Exit 2, the knowledge base unchanged, and what to do."""


def explain_os_error(exc: OSError, doing: str = "use") -> EnvironmentProblem:
    """An operating-system error as one message saying what to do."""
    import errno

    where = exc.filename or "a file"
    code = exc.errno
    if code in (errno.ENOSPC, errno.EFBIG, getattr(errno, "EDQUOT", -1)):
        return EnvironmentProblem(f"cannot write {where}: no space left (the disk, a quota or a file size limit is full)",
                                  hint="free space there and run the command again; nothing was changed")
    if code == errno.EROFS:
        return EnvironmentProblem(f"cannot write {where}: the file system is read-only",
                                  hint="put the knowledge base somewhere writable (--kb or PMK_KB)")
    if code in (errno.EACCES, errno.EPERM):
        return EnvironmentProblem(f"cannot {doing} {where}: permission denied",
                                  hint="give yourself permission (chmod / chown), or choose another place with --kb or PMK_KB")
    if code == errno.EISDIR:
        return EnvironmentProblem(f"{where} is a directory, not a file", hint="give a file path")
    return EnvironmentProblem(f"cannot {doing} {where}: {exc.strerror or exc}", hint="check the path and its permissions")


class OntologyError(PmkError):
    """An ontology file cannot be read or is unusable."""


class InconsistentError(PmkError):
    """The write would make the knowledge base inconsistent (an OWL 2 RL rule's conclusion is
    false), and it was asked to refuse that (`pmk assert --refuse-inconsistent`)."""


class InternalError(PmkError):
    exit_code = 3
