"""What `pmk assert` reads, by format: scene files (scene-format.md), ROS echo dumps and bags.
Detected from the file (a bag by its name or directory, a scene by its `pmk:` key, anything
else an echo dump) or chosen with --format. No knowledge base here: only parsing."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.errors import InputError, Problem, UsageError
from pmk_cli.perception import scene as scenes
from pmk_cli.perception.ros.messages import FORMATS, Message

FORMAT_NAMES = ("auto", "scene", "bag", *FORMATS)


@dataclass
class Inputs:
    scenes: list[tuple[str, bytes]] = field(default_factory=list)  # (name, bytes) of scene files
    messages: list[tuple[str, list[Message]]] = field(default_factory=list)  # (name, messages) of dumps and bags


def _is_scene(data: bytes) -> bool:
    head = data[:4096].decode("utf-8", errors="replace").lstrip()
    if head.startswith("{"):
        try:
            return isinstance(json.loads(data), dict) and "pmk" in json.loads(data)
        except ValueError:
            return True  # a broken JSON document: let the scene parser say what is wrong
    return bool(re.search(r"^pmk\s*:", head, re.M)) or not re.search(r"^(header|markers|detections|transforms)\s*:", head, re.M)


def read(files: list[str], fmt: str = "auto", topics: list[str] | None = None,
         max_bytes: int = scenes.DEFAULT_MAX_BYTES) -> Inputs:
    from pmk_cli.perception.ros import bags, echo

    if fmt not in FORMAT_NAMES:
        raise UsageError(f"unknown format '{fmt}'; choose one of {', '.join(FORMAT_NAMES)}")
    if files.count("-") > 1:
        raise UsageError("'-' (standard input) may be given once")
    out, problems = Inputs(), []
    for name in files:
        shown = "<stdin>" if name == "-" else name
        try:
            path = Path(name)
            if fmt == "bag" or (fmt == "auto" and name != "-" and bags.is_bag(path)):
                if not path.exists():
                    raise InputError([Problem(shown, "", "", "no such file or directory")])
                out.messages.append((shown, bags.read(path, topics, None)))
                continue
            data = scenes.read_bytes(name, max_bytes)
            if fmt == "scene" or (fmt == "auto" and _is_scene(data)):
                out.scenes.append((shown, data))
            else:
                out.messages.append((shown, echo.read(shown, data, None if fmt == "auto" else fmt)))
        except InputError as exc:
            problems.extend(exc.problems)
    if problems:
        unread = all(p.message.startswith(("cannot read the file", "no such file")) for p in problems)
        hint = ("check the path (relative to the working directory, or absolute); `-` reads standard input" if unread else
                "fix the listed fields; the scene format is docs/scene-format.md in pmk's repository")
        raise InputError(problems, hint=hint)
    return out
