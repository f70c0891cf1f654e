"""The YAML that `rostopic echo` (ROS 1) and `ros2 topic echo` (ROS 2) print: one document per
message, separated by `---`, often with keys followed by a space, padded numbers and a trailing
empty document. Numbers are read as YAML 1.2 does (1e-05 is a float, not YAML 1.1's string: :mod:`documents`)."""

from __future__ import annotations

import re

from pmk_cli.errors import InputError, Problem
from pmk_cli.perception.documents import loader
from pmk_cli.perception.ros.messages import FORMATS, Bad, Message, guess, problem


def looks_like_echo(data: bytes) -> bool:
    head = data[:4096].decode("utf-8", errors="replace")
    return bool(re.search(r"^(header|markers|detections|transforms):\s*$", head, re.M)) or "\n---" in head


def read(name: str, data: bytes, fmt: str | None) -> list[Message]:
    """Every message of an echo dump; InputError naming the document and field otherwise."""
    import yaml

    try:
        docs = [d for d in yaml.load_all(data.decode("utf-8"), Loader=loader(strict=False)) if d is not None]
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise InputError([Problem(name, "", "", f"not a ROS message dump (YAML): {exc}".splitlines()[0])]) from None
    out, problems = [], []
    for k, doc in enumerate(docs):
        kind = fmt or guess(doc)
        if kind not in FORMATS:
            problems.append(Problem(name, f"message {k}", "", "not a message pmk reads (AlvarMarkers, AprilTagDetectionArray, "
                                    "Detection3DArray, TFMessage); choose one with --format"))
            continue
        try:
            out.append(FORMATS[kind][0](doc, name, k))
        except Bad as bad:
            problems.append(problem(name, k, bad))
    if problems:
        raise InputError(problems, hint="fix or drop the listed messages; nothing was changed")
    return out
