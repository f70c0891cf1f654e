"""`pmk kb check` on a server KB: pmk's public graphs as the server holds them, fact by fact,
against what pmk wrote there, at one generation.

pmk writes the public graphs (the plain RDF of :mod:`dataset`) and reasons only over its own
state (the private graph): a fact another client adds with plain SPARQL Update is answered by
`query sparql` and by no other command, and a fact it deletes is still answered by them. Both
are named here (graph, subject, predicate, object), so that a user sees why `query sparql`
and `query spatial` differ.

The comparison is exact while pmk's writers write: the expected facts are computed from the
copy of one generation, and the server's are read between two reads of the generation; when a
write went between, the copy is brought up and the pass is made again, and after a few passes
that writers kept interrupting, once more holding the lease (writers wait for it, as for any
write). Literals are compared by value where servers rewrite them (Virtuoso answers
``"0.10"^^xsd:decimal`` as ``0.1``, and a double to 15 significant digits).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from typing import Any

from pmk_cli.storage import terms as t

RemoteStore = Any  # pmk_cli.storage.remote.store's, which imports this module (not the other way)

PASSES = 3  # unheld passes before the lease is taken for one
_NUMBER = {f"<{t.XSD}{x}>" for x in ("decimal", "integer", "double", "float", "int", "long", "short", "byte", "nonNegativeInteger",
                                     "positiveInteger", "negativeInteger", "nonPositiveInteger", "unsignedLong", "unsignedInt",
                                     "unsignedShort", "unsignedByte")}
_STRING = f"<{t.XSD}string>"
_BOOLEAN = f"<{t.XSD}boolean>"


@dataclass
class Audit:
    """What differs, per graph: facts on the server that pmk did not write (``foreign``), and
    facts pmk wrote that the server no longer holds (``missing``), each ``(s, p, o)``."""

    generation: str | None
    foreign: dict[str, list[tuple[str, str, str]]] = field(default_factory=dict)
    missing: dict[str, list[tuple[str, str, str]]] = field(default_factory=dict)
    held_lease: bool = False  # writers kept writing: the last pass was made holding the lease
    truncated: list[str] = field(default_factory=list)  # graphs the server answered only in part

    def facts(self) -> list[dict[str, str]]:
        """Every difference as JSON: ``{"graph", "subject", "predicate", "object", "kind"}``."""
        out = []
        for kind, found in (("foreign", self.foreign), ("missing", self.missing)):
            for g, triples in sorted(found.items()):
                out += [{"graph": g, "subject": s, "predicate": p, "object": o, "kind": kind} for s, p, o in triples]
        return out

    def problems(self, shown: int = 5) -> list[str]:
        """One line per graph and kind, naming the first facts."""
        lines = []
        for g in self.truncated:
            lines.append(f"{g}: the server answered only part of the graph (a row limit: Virtuoso's ResultSetMaxRows); "
                         "raise it to check the graph exactly (docs/shared-kb.md, \"Setting up a server\")")
        for g, triples in sorted(self.foreign.items()):
            lines.append(f"{g} holds {len(triples)} fact{'s' if len(triples) != 1 else ''} pmk did not write: {_named(triples, shown)}; "
                         "another client's SPARQL Update, answered by `query sparql` and by no other command; assert them as a "
                         "scene or an ontology file, or delete them (docs/shared-kb.md, \"Other writers\")")
        for g, triples in sorted(self.missing.items()):
            lines.append(f"{g} lacks {len(triples)} fact{'s' if len(triples) != 1 else ''} pmk wrote: {_named(triples, shown)}; "
                         "deleted by another client: `query sparql` no longer answers them, every other command still does "
                         "(from pmk's state); `pmk kb repair` writes them back")
        return lines


def audit(store: RemoteStore) -> Audit:
    """The public graphs against what pmk wrote, at one generation (module docstring)."""
    for _ in range(PASSES):
        generation = store.read_generation
        found = _compare(store, generation)
        if store.version() == generation:
            return found
        store.load()  # a writer committed meanwhile: again, from its state
    store.begin_write()  # writers never paused: one pass while they wait
    try:
        found = _compare(store, store.read_generation)
        found.held_lease = True
        return found
    finally:
        store.end_write()


def _compare(store: RemoteStore, generation: str | None) -> Audit:
    from pmk_cli.storage.dataset import DEFAULT, row_quads, situation_quads
    from pmk_cli.storage.protocol import GRAPH_IRI

    expected: dict[str, dict[str, tuple[str, str, str]]] = {}
    for quads in (row_quads, situation_quads):
        for batch in quads(store):
            for g, s, p, o in batch:
                triple = (t.skolem(s), p, t.skolem(o))
                expected.setdefault(g, {})[_key(*triple)] = triple
    found = Audit(generation)
    graphs = sorted({*GRAPH_IRI.values(), *DEFAULT})
    for g in graphs:
        body = store.endpoint.construct(f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ GRAPH <{g}> {{ ?s ?p ?o }} }}")
        have: dict[str, str] = {}  # key -> the line as the server wrote it
        for line in body.decode("utf-8", "replace").splitlines():
            core = line[:-2]
            if line.endswith(" .") and '"' not in core and "\t" not in core:  # IRIs, one space apart: the key itself
                have[core] = core
                continue
            triple = _triple(line)
            if triple is not None:
                have[_key(*triple)] = line
        mine = expected.get(g, {})
        if len(have) < _count(store, g):
            found.truncated.append(g)
            continue
        foreign = sorted(_triple(have[k] if have[k].endswith(".") else have[k] + " .") for k in have.keys() - mine.keys())
        missing = sorted(mine[k] for k in mine.keys() - have.keys())
        if foreign:
            found.foreign[g] = foreign
        if missing:
            found.missing[g] = missing
    return found


def _count(store: RemoteStore, graph: str) -> int:
    rows = store.endpoint.rows(f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{graph}> {{ ?s ?p ?o }} }}")
    return int(rows[0]["n"]) if rows else 0


def _triple(line: str) -> tuple[str, str, str] | None:
    """An N-Triples line (servers separate terms by spaces or tabs) as its three terms."""
    line = line.strip()
    if not line or line.startswith("#") or not line.endswith("."):
        return None
    found = line[:-1].rstrip().split(None, 2)
    return (found[0], found[1], found[2]) if len(found) == 3 else None


def _key(s: str, p: str, o: str) -> str:
    return f"{s} {p} {_canonical(o)}"


def _canonical(term: str) -> str:
    """A term as servers may rewrite it compared by what it means: a number by its value
    (``"0.10"^^xsd:decimal`` is 0.1), a boolean by its truth, a string without xsd:string."""
    if not term.startswith('"'):
        return term
    try:
        lexical, datatype, language = t.literal_parts(term)
    except ValueError:
        return term
    if language:
        return f"{t.string(lexical)}@{language.lower()}"
    if datatype in _NUMBER:
        try:
            # a double to 15 significant digits: Virtuoso writes 0.29000000000000004 as 0.29
            number = Decimal(f"{float(lexical):.15g}") if datatype.endswith(("double>", "float>")) else Decimal(lexical.strip())
            return f'"{number.normalize():f}"^^<number>'
        except (InvalidOperation, ValueError):
            return term
    if datatype == _BOOLEAN:
        return '"true"^^<boolean>' if lexical.strip() in ("true", "1") else '"false"^^<boolean>'
    if datatype in (None, _STRING):
        return t.string(lexical)
    return f"{t.string(lexical)}^^{datatype}"


def _named(triples: list[tuple[str, str, str]], shown: int) -> str:
    head = "; ".join(" ".join(x) for x in triples[:shown])
    return head + (f"; and {len(triples) - shown} more (`--json` lists them all)" if len(triples) > shown else "")
