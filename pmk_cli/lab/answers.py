"""`pmk lab check`, `pmk lab compile` and `pmk lab list`: a lab file checked without a knowledge
base, the Turtle it compiles to, and the labs a knowledge base holds."""

from __future__ import annotations

from pathlib import Path

from pmk_cli.errors import InputError, Problem
from pmk_cli.lab.compile import compile_lab, turtle
from pmk_cli.lab.files import bundled_lab, bundled_labs, read
from pmk_cli.lab.model import Lab
from pmk_cli.results import Result, Table
from pmk_cli.storage.reader import KB, opened


def _read_file(file: str) -> Lab:
    if file in bundled_labs() and not Path(file).exists():
        source = bundled_lab(file)
        return read(file, source.data)
    try:
        data = Path(file).read_bytes() if file != "-" else __import__("sys").stdin.buffer.read()
    except OSError as exc:
        raise InputError([Problem(file, "", "", f"cannot read the lab file ({exc.strerror or exc})")]) from None
    return read(file if file != "-" else "<stdin>", data)


def check_lab(file: str) -> Result:
    """Every problem of a lab file at once (exit 2), or what it describes."""
    lab = _read_file(file)
    counts: dict[str, int] = {}
    for entry in lab.entries:
        counts[entry.kind] = counts.get(entry.kind, 0) + 1
    counts["class"] = len(lab.classes)
    order = ("class", "robot", "arm", "gripper", "area", "sensor", "process", "furniture", "region", "object", "task", "step")
    rows = [[k, counts[k]] for k in order if counts.get(k)]
    data = {"lab": lab.name, "file": file, "namespace": lab.namespace, "prefix": lab.prefix, "ok": True,
            "counts": {k: n for k, n in rows}, "triples": len(compile_lab(lab))}
    return Result(data, [Table(["described", "count"], rows, title=f"{lab.name} ({file}): ok")])


def compile_file(file: str) -> Result:
    """The Turtle a lab file compiles to (the same file gives the same text)."""
    lab = _read_file(file)
    triples = compile_lab(lab)
    text = turtle(triples, {lab.prefix: lab.namespace})
    return Result({"lab": lab.name, "triples": len(triples), "turtle": text}, [], text=text)


def list_labs(path: KB) -> Result:
    """The labs and ontology files the knowledge base holds, and the bundled labs."""
    with opened(path) as reader:
        listing = list(reader.store.meta("ontologies", []) or [])  # type: ignore[arg-type]
    held = {str(k["name"]) for k in listing}
    rows = [[str(k["name"]), str(k.get("kind", "ontology")), "bundled" if k.get("bundled") else "file"] for k in listing
            if str(k["name"]) != "pmk.ttl"]
    rows += [[name, "lab", "bundled, not in this knowledge base"] for name in bundled_labs() if name not in held]
    data = [{"name": r[0], "kind": r[1], "held": "not in" not in r[2], "from": "bundled" if r[2].startswith("bundled") else "file"}
            for r in rows]
    return Result(data, [Table(["name", "kind", "from"], rows, title="labs and ontologies")])
