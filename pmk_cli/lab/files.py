"""Lab files as ontology sources: the bundled labs (`ioc-lab`), a lab named by a path, and the
check that turns every problem into one refusal. A compiled lab is a Source with its triples
already made, so no RDF parser runs for it; its closure is kept by the file's content and the
compiler's version (:data:`pmk_cli.reasoning.ontology.LAB_FORMAT`).

A bundled lab also ships compiled (ontology/closures/lab-<digest>.json, written with the
closures by `python -m pmk_cli.lab.shipped`): a new knowledge base of the case study then
reads no YAML and imports no lab reader (a sixth of a 1,000-object first assert's own work)."""

from __future__ import annotations

import functools
import hashlib
import importlib.resources
import json
from pathlib import Path
from typing import TYPE_CHECKING

from pmk_cli.errors import InputError, Problem
from pmk_cli.reasoning.ontology import LAB_FORMAT, Source

if TYPE_CHECKING:
    from pmk_cli.lab.model import Lab

SUFFIXES = (".yaml", ".yml", ".json")
HINT = "fix the listed keys and values; the lab format is docs/lab-format.md in pmk's repository"


def _folder():
    return importlib.resources.files("pmk_cli.ontology") / "labs"


@functools.cache
def bundled_labs() -> tuple[str, ...]:
    """The names of the labs that ship with pmk (`ioc-lab`)."""
    return tuple(sorted(p.name.rsplit(".", 1)[0] for p in _folder().iterdir() if p.name.endswith(SUFFIXES)))


def read(file: str, data: bytes, package_path: tuple[str, ...] = ()) -> Lab:
    """The lab of a file's bytes; InputError listing every problem (file, line, key path).
    ``package_path``: where `package://` names in it are looked for (with $ROS_PACKAGE_PATH)."""
    from pmk_cli.lab.document import load
    from pmk_cli.lab.reading import Reader
    from pmk_cli.reasoning.vocabulary import metaontology

    doc = load(file, data)
    lab = Reader(doc, metaontology(), package_path).read() if not doc.problems else None
    if doc.problems or lab is None:
        line = lambda p: int(p.where.split()[1]) if p.where.startswith("line ") else 0  # noqa: E731
        raise InputError(sorted(doc.problems, key=line), hint=HINT)  # in the file's order
    return lab


def source(name: str, data: bytes, path: str | None = None, bundled: bool = False, package_path: tuple[str, ...] = ()) -> Source:
    from pmk_cli.lab.compile import compile_lab

    lab = read(path or name, data, package_path)
    return Source(name, data, "pmk-lab", bundled=bundled, kind="lab", triples=tuple(compile_lab(lab)),
                  prefixes={lab.prefix: lab.namespace}, path=path, depends=tuple(lab.depends))


@functools.cache
def bundled_lab(name: str) -> Source:
    """A bundled lab, compiled once per process: it cannot change while pmk runs, and every
    write of a stream (`assert --follow`, `pmk serve`) checks the KB's labs."""
    if name not in bundled_labs():
        raise InputError([Problem(name, "", "", f"no bundled lab is called '{name}'; bundled labs: {', '.join(bundled_labs())}")],
                         hint="name a bundled lab, or give a lab file's path (docs/lab-format.md)")
    file = next(p for p in _folder().iterdir() if p.name.rsplit(".", 1)[0] == name and p.name.endswith(SUFFIXES))
    data = file.read_bytes()
    try:
        shipped = json.loads((_compiled_folder() / compiled_name(data)).read_text())
    except (OSError, ValueError):  # not shipped for this content (an edited lab): compiled now
        return source(name, data, bundled=True)
    return Source(name, data, "pmk-lab", bundled=True, kind="lab", triples=tuple(tuple(x) for x in shipped["triples"]),
                  prefixes=shipped["prefixes"])


def _compiled_folder():
    from pmk_cli.reasoning.cache import SHIPPED

    return importlib.resources.files("pmk_cli.ontology") / SHIPPED


def compiled_name(data: bytes) -> str:
    """The shipped compiled form of a bundled lab's bytes, by content and compiler version."""
    digest = hashlib.sha256(LAB_FORMAT + b"\n" + data).hexdigest()
    return f"lab-{digest}.json"


def compiled(source: Source) -> str:
    """What :func:`bundled_lab` reads back: the compiled triples and prefixes, as JSON."""
    if source.depends:
        raise ValueError(f"{source.name} names robot descriptions: it is compiled where it is read")
    return json.dumps({"triples": [list(x) for x in source.triples or ()], "prefixes": source.prefixes}, separators=(",", ":")) + "\n"


def is_lab_file(path: str | Path) -> bool:
    """A YAML or JSON file that says it is a lab (`pmk-lab:` among its first lines)."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        return False
    try:
        head = path.read_bytes()[:4096]
    except OSError:
        return False
    return b"pmk-lab" in head


def lab_source(ref: str, base: Path | None = None, package_path: tuple[str, ...] = ()) -> Source:
    """A lab named by a bundled name (`ioc-lab`) or a path (relative to ``base``: the scene
    file that named it, else the current directory)."""
    if ref in bundled_labs() and not Path(ref).suffix:
        return bundled_lab(ref)
    path = Path(ref) if base is None or Path(ref).is_absolute() else base / ref
    if not path.suffix and not path.exists():
        raise InputError([Problem(ref, "", "", f"no bundled lab is called '{ref}' and there is no such file; "
                                                f"bundled labs: {', '.join(bundled_labs())}")], hint=HINT)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError([Problem(str(path), "", "", f"cannot read the lab file ({exc.strerror or exc})")], hint=HINT) from None
    return source(str(path.resolve()), data, path=str(path.resolve()), package_path=package_path)


@functools.cache
def bundled_classes() -> dict[str, str]:
    """Class name -> the bundled lab that defines it: what a scene that names a lab's class
    without naming the lab is told to add."""
    out: dict[str, str] = {}
    for name in bundled_labs():
        try:
            lab = read(name, next(p for p in _folder().iterdir() if p.name.rsplit(".", 1)[0] == name).read_bytes())
        except InputError:
            continue
        for cls in lab.classes:
            out.setdefault(cls.name, name)
    return out
