"""`pmk kb export`: a knowledge base as N-Quads (or TriG), and the lines of such a backup back
to rows (the restore itself is the write path's: :mod:`pmk_cli.assertion.restore`).

The export is plain N-Quads that any RDF tool reads. Each scene individual's triples are in a
graph of their own (``.../graph/asserted/can01``) so that restoring knows what belongs to which
assertion (a re-assert replaces it); the situation is not exported but recomputed from the
boxes on import; the KB's bookkeeping (ontology list, compiled TBox) travels in a ``meta``
graph as JSON literals. Import writes a new file, so a restore never half-overwrites a KB.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.errors import InputError, Problem, UsageError, explain_os_error
from pmk_cli.results import Result, Table
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.protocol import GRAPH_IRI, SITUATION_SRC, Backend, G, Row

BASE = "https://w3id.org/pmk/graph/"
META_GRAPH, META_NODE = f"<{BASE}meta>", "<urn:pmk:meta>"
EXPORTED = (G.ONTOLOGY, G.CLOSURE, G.ASSERTED, G.INFERRED)  # SITUATION is recomputed; TEMPORAL below
UNNAMED = "(an ontology file of an older export)"
META_KEYS = ("ontologies", "tbox", "single_valued", "ontology_errors", "ontology_findings", "ontology_seconds", "engine_version", "reasoning")


def _graph_iri(g: int, src: str) -> str:
    base = GRAPH_IRI[G(g)]
    # the ontology's rows keep the file they came from (`pmk ontology check` lists them by it)
    return f"<{base}/{_escape(src)}>" if src and G(g) in (G.ONTOLOGY, G.ASSERTED, G.INFERRED) else f"<{base}>"


def _escape(src: str) -> str:
    return "".join(c if c.isalnum() or c in "-._~" else f"%{ord(c):02X}" for c in src)


def _unescape(text: str) -> str:
    import urllib.parse

    return urllib.parse.unquote(text)


def export_lines(store: Backend):
    for key in META_KEYS:
        value = store.meta(key)
        if value is not None:
            yield f"{META_NODE} <urn:pmk:{key}> {t.string(json.dumps(value, sort_keys=True))} {META_GRAPH} .\n"
    # (rows of the situation's entailments, which schema 1 kept as quads, are recomputed on import)
    for g, s, p, o, src in store.quads(EXPORTED, skip_src=SITUATION_SRC):
        yield f"{s} {p} {o} {_graph_iri(g, src)} .\n"
    for s, p, o in store.episode_triples():
        yield f"{s} {p} {o} <{GRAPH_IRI[G.TEMPORAL]}> .\n"


FORMATS = ("nquads", "trig", "turtle")


def export_kb(path: str | None, out: str | None, fmt: str = "nquads") -> Result:
    """The knowledge base as N-Quads or TriG (both restorable by `pmk kb import`), or Turtle
    (every graph merged: a plain RDF view for other tools, not a backup); to ``out``
    atomically, else to stdout (with --json, inside the JSON document as ``data``)."""
    if fmt not in FORMATS:
        raise UsageError(f"unknown format '{fmt}'", hint=f"choose one of {', '.join(FORMATS)}")
    store = backends.open_read(path, any_schema=True)  # an old KB can be exported, then imported
    try:
        text = "".join(export_lines(store))
    finally:
        store.close()
    if fmt != "nquads":
        text = _rdflib_serialize(text, fmt)
    lines = text.count("\n")
    kb = str(kb_path(path))
    if out and out != "-":
        target = Path(out)
        write_atomically(target, text.encode("utf-8"))
        return Result({"kb": kb, "file": str(target), "format": fmt, "lines": lines},
                      [Table(["kb", "exported to", "format", "lines"], [[kb, str(target), fmt, lines]])])
    return Result({"kb": kb, "format": fmt, "lines": lines, "data": text}, [], text=text)


def _rdflib_serialize(nquads: str, fmt: str) -> str:
    import warnings

    import rdflib

    with warnings.catch_warnings():  # rdflib's own deprecations, inside its writers
        warnings.simplefilter("ignore", DeprecationWarning)
        dataset = rdflib.Dataset()
        dataset.parse(data=nquads, format="nquads")
        if fmt == "trig":
            return dataset.serialize(format="trig")
        merged = rdflib.Graph()
        for prefix, ns in t.PREFIXES.items():
            merged.bind(prefix, ns)
        for s, p, o, _g in dataset.quads((None, None, None, None)):
            merged.add((s, p, o))
        return merged.serialize(format="turtle")


def _to_nquads(text: str, source: str) -> str:
    """A TriG backup (`pmk kb export --format trig`) as N-Quads lines; N-Quads as it is."""
    head = next((line for line in text.splitlines() if line.strip() and not line.startswith("#")), "")
    if not head.lstrip().startswith(("@prefix", "PREFIX", "@base", "{", "GRAPH")) and not head.rstrip().endswith("{"):
        return text
    import warnings

    import rdflib

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            dataset = rdflib.Dataset()
            dataset.parse(data=text, format="trig")
            return dataset.serialize(format="nquads")
    except Exception as exc:  # rdflib's parser raises many types; all mean "not valid TriG"
        raise InputError([Problem(source, "", "", f"not a TriG file pmk exported: {str(exc).splitlines()[0][:200]}")]) from None


def _parse_line(line: str, number: int, name: str) -> tuple[str, str, str, str]:
    try:
        return t.split_nquad(line)
    except ValueError as exc:
        raise InputError([Problem(name, f"line {number}", "", f"not an N-Quads line pmk exported: {exc}")],
                         hint="import restores files written by `pmk kb export` (N-Quads)") from None


@dataclass
class Backup:
    """What an export holds: the KB's bookkeeping, its stored rows, its episodes."""

    meta: dict[str, object] = field(default_factory=dict)
    rows: list[Row] = field(default_factory=list)
    episodes: list[tuple[str, str, str, float, float | None]] = field(default_factory=list)


def read_backup(source: str) -> Backup:
    """Parse a `pmk kb export` file; InputError naming the line for anything else."""
    try:
        if source == "-":
            import sys

            text, source = sys.stdin.read(), "<stdin>"
        else:
            text = Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError([Problem(source, "", "", f"cannot read it ({getattr(exc, 'strerror', None) or exc})")]) from None
    text = _to_nquads(text, source)
    by_iri = {f"<{GRAPH_IRI[g]}>": g for g in G}
    backup = Backup()
    episodes: dict[str, dict[str, str]] = {}
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        s, p, o, graph = _parse_line(line, number, source)
        if graph == META_GRAPH:
            backup.meta[p[len("<urn:pmk:"):-1]] = json.loads(str(t.value(o)))
            continue
        if graph in by_iri:
            g, src = by_iri[graph], ""
        else:
            base, _, tail = graph[1:-1].rpartition("/")
            if f"<{base}>" not in by_iri:
                raise InputError([Problem(source, f"line {number}", "", f"graph {graph} is not one pmk exports")])
            g, src = by_iri[f"<{base}>"], _unescape(tail)
        if g == G.TEMPORAL:
            episodes.setdefault(s, {})[p] = o
        elif g == G.ONTOLOGY and not src:  # an export by a pmk that did not keep the files' names
            backup.rows.append((int(g), s, p, o, UNNAMED))
        elif g in EXPORTED:
            backup.rows.append((int(g), s, p, o, src))
    missing = [k for k in ("ontologies", "tbox", "single_valued") if k not in backup.meta]
    if missing:
        raise InputError([Problem(source, "", "", f"no {', '.join(missing)} in its meta graph: not a pmk export")])
    backup.episodes = _episode_rows(episodes)
    return backup


def _episode_rows(episodes: dict[str, dict[str, str]]) -> list[tuple[str, str, str, float, float | None]]:
    """Episode nodes back to (s, p, o, start, end), in the order they were numbered."""
    def num(v: str | None) -> float | None:
        return None if v is None else t.number(v)

    def order(node: str) -> int:
        tail = node.rsplit("-", 1)[-1].rstrip(">")
        return int(tail) if tail.isdigit() else 0

    return [(e[t.pmk("episodeSubject")], e[t.pmk("episodeRelation")], e[t.pmk("episodeObject")],
             num(e.get(t.pmk("start"))), num(e.get(t.pmk("end"))))  # type: ignore[misc]
            for _node, e in sorted(episodes.items(), key=lambda kv: order(kv[0]))]


# The files pmk writes besides the knowledge base (a backup, a picture): whole or not at all.
def write_atomically(target: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``target`` and rename it into place, so a
    half-written file never takes the place of a good one; an OS error (a read-only folder, a
    full disk) is one message naming ``target``."""
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        tmp.write_bytes(data)
        tmp.replace(target)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)  # a full disk's half-written copy
        except OSError:
            pass  # never made (the folder cannot be written)
        raise explain_os_error(OSError(exc.errno, exc.strerror, str(target)), "write") from None
