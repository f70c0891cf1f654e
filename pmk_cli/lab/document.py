"""A lab file read with the line of every key, and the checks every section shares.

Refusals name the file, the line and the key path (`robots.panda.arms.panda_arm.gripper.max_aperture`),
so the loader keeps where each key was written: the document is composed (PyYAML's node tree,
with marks) and constructed by the same safe loader a scene uses (numbers as YAML 1.2), and a
walk over both maps each key path to its line. JSON is read the same way (it is YAML too);
a JSON file YAML cannot read is read as JSON, without lines.
"""

from __future__ import annotations

import difflib
import json
import math
from dataclasses import dataclass, field

from pmk_cli.bounds import Bound, check
from pmk_cli.errors import Problem
from pmk_cli.perception.documents import kind
from pmk_cli.perception.scene import ID_RE

Path_ = tuple[object, ...]


@dataclass
class Document:
    """A loaded lab file: its data, the line of each key path, and the problems found so far."""

    file: str
    data: object
    lines: dict[Path_, int] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)

    def bad(self, path: Path_, message: str) -> None:
        line = self.line(path)
        where = f"line {line}" if line else ""
        self.problems.append(Problem(self.file, where, dotted(path), message))

    def line(self, path: Path_) -> int | None:
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return None


def dotted(path: Path_) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def load(file: str, data: bytes) -> Document:
    """The lab document; a Document whose problems say why when it is not YAML or JSON."""
    import yaml

    from pmk_cli.perception.documents import loader

    doc = Document(file, None)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        doc.problems.append(Problem(file, "", "", f"not UTF-8 text ({exc.reason} at byte {exc.start})"))
        return doc
    try:
        node = yaml.compose(text, Loader=loader())
        doc.data = yaml.load(text, Loader=loader())
    except yaml.YAMLError as exc:
        if file.endswith(".json"):
            try:
                doc.data = json.loads(text)
                return doc
            except ValueError:
                pass
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        what = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        doc.problems.append(Problem(file, where, "", f"not valid YAML or JSON: {what}"))
        return doc
    except RecursionError:
        doc.problems.append(Problem(file, "", "", "nested too deeply"))
        return doc
    if node is not None:
        _walk(node, (), doc.lines)
    return doc


def _walk(node, path: Path_, lines: dict[Path_, int]) -> None:
    import yaml

    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            here = (*path, key.value if isinstance(key, yaml.ScalarNode) else str(key))
            lines[here] = key.start_mark.line + 1
            _walk(value, here, lines)
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            lines[(*path, k)] = item.start_mark.line + 1
            _walk(item, (*path, k), lines)


# ---- checks every section shares -------------------------------------------------------------
def suggest(word: str, choices: list[str]) -> str:
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.5)  # 0.5: S2 -> S1, positon -> pose
    return f" (did you mean '{close[0]}'?)" if close else ""


def keys(doc: Document, path: Path_, value: dict, allowed: tuple[str, ...]) -> None:
    """Every key of ``value`` is one the format has; an unknown one is refused with the close one."""
    for key in value:
        if key not in allowed:
            doc.bad((*path, key), f"unknown key '{key}'{suggest(str(key), list(allowed))}; allowed here: {', '.join(allowed)}")


def mapping(doc: Document, path: Path_, value: object, what: str) -> dict | None:
    if value is None:
        return {}
    if not isinstance(value, dict):
        doc.bad(path, f"must be {what} (a mapping), got {kind(value)}")
        return None
    return value


def name(doc: Document, path: Path_, value: object) -> str | None:
    if not isinstance(value, str) or not ID_RE.match(value):
        doc.bad(path, f"{kind(value)} is not a name: letters, digits, '_', '.', '-', not starting with a digit")
        return None
    return value


def text(doc: Document, path: Path_, value: object) -> str | None:
    if not isinstance(value, str) or not value:
        doc.bad(path, f"must be text, got {kind(value)}")
        return None
    return value


def number(doc: Document, path: Path_, value: object, bound: Bound) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = "; numbers are never quoted" if isinstance(value, str) and _numeric(value) else ""
        doc.bad(path, f"must be a number, got {kind(value)}{hint}")
        return None
    why = check(value, bound)
    if why:
        doc.bad(path, why)
        return None
    return float(value)


def vector(doc: Document, path: Path_, value: object, n: int, bound: Bound) -> tuple[float, ...] | None:
    if not isinstance(value, list) or len(value) != n:
        doc.bad(path, f"must be a list of {n} numbers, got {f'a list of {len(value)}' if isinstance(value, list) else kind(value)}")
        return None
    out = [number(doc, (*path, k), v, bound) for k, v in enumerate(value)]
    return None if any(v is None for v in out) else tuple(out)  # type: ignore[arg-type]


def names(doc: Document, path: Path_, value: object) -> list[str]:
    """A name or a list of names."""
    items = value if isinstance(value, list) else [value]
    return [n for k, item in enumerate(items) if (n := name(doc, (*path, k) if isinstance(value, list) else path, item))]


def _numeric(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False
