"""Ontology files: reading them, materialising their OWL 2 RL closure with owlrl, compiling it.

This is the only module that imports rdflib and owlrl, and only inside the functions that need
them: commands that read the knowledge base never come here.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.errors import OntologyError
from pmk_cli.reasoning.tbox import TBox, compile_tbox
from pmk_cli.results import Progress
from pmk_cli.storage import terms as t
from pmk_cli.storage.integrity import finding

Triple = tuple[str, str, str]
METAONTOLOGY = ("pmk.ttl",)  # the only ontology every knowledge base holds; labs are chosen (pmk_cli.lab)
LAB_FORMAT = b"pmk-lab 1"  # bumped when a lab file compiles to other triples: their closures are redone
# Bumped whenever materialisation or compilation changes, so cached closures are redone.
ENGINE_VERSION = "3"  # 2: the complete OWL 2 RL tables (equality, keys, chains, checks); 3: cls-oo, dt-not-type, classes by use

_FORMATS = {".ttl": "turtle", ".turtle": "turtle", ".n3": "n3", ".nt": "nt", ".owl": "xml",
            ".rdf": "xml", ".xml": "xml", ".nq": "nquads", ".trig": "trig"}


@dataclass(frozen=True)
class Source:
    """One ontology file: its name in the knowledge base, its bytes and RDF syntax."""

    name: str
    data: bytes
    fmt: str
    bundled: bool = False
    kind: str = "ontology"  # or "lab": a lab file (YAML or JSON), compiled to ``triples`` by pmk_cli.lab
    triples: tuple[Triple, ...] | None = None  # given: no RDF parser needed
    prefixes: dict[str, str] | None = None  # given: not read off the text
    path: str | None = None  # the file it was read from (None: bundled), whose content is watched
    depends: tuple[tuple[str, str], ...] = ()  # (file, sha256) of what a lab names (URDFs): watched too

    @property
    def sha256(self) -> str:
        """What the closure is kept by: the file's content (and, for a lab, the compiler's
        version and the robot descriptions it names)."""
        extra = (LAB_FORMAT + b"\n" + "".join(f"{sha}\n" for _f, sha in self.depends).encode()) if self.kind == "lab" else b""
        return hashlib.sha256(extra + self.data).hexdigest()

    @property
    def file_sha256(self) -> str:
        """The file's own digest: what a later command compares to notice it changed."""
        return hashlib.sha256(self.data).hexdigest()


@dataclass
class Closure:
    source: dict[str, list[Triple]]  # ontology name -> its triples
    inferred: list[Triple]
    tbox: TBox
    errors: list[str] = field(default_factory=list)
    seconds: float = 0.0
    cached: bool = False  # kept from an earlier knowledge base, not recomputed
    # the errors as `pmk assert --json` lists them: {"rule", "message", "nodes"} (storage.integrity)
    findings: list[dict[str, object]] = field(default_factory=list)


_TURTLE_PREFIX = re.compile(rb"^\s*(?:@prefix|PREFIX)\s+([A-Za-z][\w.-]*)?:\s*<([^>\s]+)>", re.M | re.I)
_XML_PREFIX = re.compile(rb"""\bxmlns:([A-Za-z][\w.-]*)\s*=\s*["']([^"'\s]+)["']""")


def prefixes_of(source: Source) -> dict[str, str]:
    """The prefixes a file declares (Turtle's @prefix / PREFIX, RDF/XML's xmlns:), read from its
    text: SPARQL answers show the user's own names (kit:Mug) as the user wrote them."""
    if source.prefixes is not None:
        return dict(source.prefixes)
    pattern = _XML_PREFIX if source.fmt == "xml" else _TURTLE_PREFIX
    found: dict[str, str] = {}
    for name, iri in pattern.findall(source.data[:1 << 20]):  # declarations lead the file
        if name:
            found.setdefault(name.decode("utf-8", "replace"), iri.decode("utf-8", "replace"))
    return found


def bundled_sources(names: Iterable[str] = METAONTOLOGY) -> list[Source]:
    root = importlib.resources.files("pmk_cli.ontology")
    return [Source(name, (root / name).read_bytes(), "turtle", bundled=True) for name in names]


def read_source(path: str) -> Source:
    if "://" in path:
        raise OntologyError(f"{path}: pmk reads ontology files, it does not fetch URLs",
                            hint="download the file and pass its path (owl:imports are never fetched either)")
    file = Path(path)
    try:
        data = file.read_bytes()
    except OSError as exc:
        raise OntologyError(f"{path}: cannot read ontology file ({exc.strerror or exc})",
                            hint="check the path given to --ontology") from None
    return Source(str(file.resolve()), data, guess_format(file.name, data), path=str(file.resolve()))


def guess_format(name: str, data: bytes) -> str:
    fmt = _FORMATS.get(Path(name).suffix.lower())
    if fmt:
        return fmt
    head = data[:200].lstrip()
    return "xml" if head.startswith(b"<?xml") or head.startswith(b"<rdf:RDF") else "turtle"


def closure_key(sources: Iterable[Source]) -> str:
    digest = hashlib.sha256(ENGINE_VERSION.encode())
    for sha in sorted(s.sha256 for s in sources):
        digest.update(sha.encode())
    return digest.hexdigest()


def to_nt(term: object) -> str:
    from rdflib import BNode, Literal, URIRef

    if isinstance(term, URIRef):
        return f"<{term}>"
    if isinstance(term, BNode):
        return f"_:{term}"
    if isinstance(term, Literal):
        lexical = t.string(str(term))
        if term.language:
            return f"{lexical}@{term.language}"
        if term.datatype:
            return f"{lexical}^^<{term.datatype}>"
        return lexical
    raise TypeError(f"not an RDF term: {term!r}")


def from_nt(term: str):
    """An N-Triples term as an rdflib term, keeping blank-node labels (rdflib's own N-Triples
    parser renames them, which would cut the closure's restrictions off the ontology's)."""
    from rdflib import BNode, Literal, URIRef

    if t.is_iri(term):
        return URIRef(term[1:-1])
    if t.is_bnode(term):
        return BNode(term[2:])
    lexical, datatype, lang = t.literal_parts(term)
    return Literal(lexical, lang=lang, datatype=URIRef(datatype[1:-1]) if datatype else None)


def graph_of(triples: Iterable[Triple]):  # -> rdflib.Graph
    import rdflib

    graph = rdflib.Graph()
    for s, p, o in triples:
        graph.add((from_nt(s), from_nt(p), from_nt(o)))
    return graph


_ENTITY = re.compile(rb"<!ENTITY\s+(%\s*)?[^\s>]+\s+(SYSTEM|PUBLIC|\"[^\"]*\"|'[^']*')", re.I)


def _unsafe_entities(data: bytes) -> str | None:
    """Why the file's DTD entities are refused, or None. rdflib's RDF/XML parser expands them:
    nested ones grow exponentially (a nine-level "billion laughs" file kept it busy for over a
    minute) and external ones read other files. Plain namespace shorthands, as Protege writes
    (<!ENTITY owl "http://www.w3.org/2002/07/owl#">), are kept: they expand linearly."""
    if b"<!ENTITY" not in data and b"<!entity" not in data:
        return None
    found = list(_ENTITY.finditer(data))
    if len(found) != len(re.findall(rb"<!ENTITY", data, re.I)):
        return "an entity declaration pmk cannot check"
    for m in found:
        if m.group(1):
            return "a parameter entity"
        value = m.group(2)
        if value.upper() in (b"SYSTEM", b"PUBLIC"):
            return "an external entity (SYSTEM or PUBLIC)"
        if b"&" in value or b"%" in value:
            return "an entity that refers to other entities"
    return None


def parse(source: Source):  # -> rdflib.Graph
    import rdflib

    why = _unsafe_entities(source.data) if source.fmt == "xml" else None
    if why:
        raise OntologyError(f"{source.name}: {why} in the DTD is not accepted",
                            hint="expand the entities in the file, or export it as Turtle")
    graph = rdflib.Graph()
    try:
        graph.parse(data=source.data, format=source.fmt)
    except Exception as exc:  # rdflib raises many types; all mean "this file is not RDF"
        raise OntologyError(f"{source.name}: not a valid {source.fmt} ontology ({type(exc).__name__}: {exc})",
                            hint="fix the file, or name its syntax with a matching extension (.ttl, .owl, .nt)") from None
    return graph


def parse_all(sources: list[Source]) -> dict[str, list[Triple]]:
    out: dict[str, list[Triple]] = {}
    for source in sources:
        if source.triples is not None:
            out[source.name] = list(source.triples)
        else:
            out[source.name] = [(to_nt(s), to_nt(p), to_nt(o)) for s, p, o in parse(source)]
    return out


def materialise(source_triples: dict[str, list[Triple]], progress: Progress | None = None, engine: str = "pmk") -> Closure:
    """The OWL 2 RL closure of the union of the ontology files, compiled. ``engine``: "pmk"
    (:mod:`schema`: the schema rules and pmk's instance rules, a hundred times faster, equal
    to owlrl's on the bundled ontology, the IEEE 1872 union and random ontologies: the tests
    compare them) or "owlrl" (the reference). Generalised triples (a literal as subject) and
    the reflexive ``x owl:sameAs x`` of rule eq-ref are dropped: the first cannot be stored,
    the second holds of every term and says nothing."""
    import time

    if engine == "pmk":
        from pmk_cli.reasoning.schema import fast_closure

        start = time.perf_counter()
        source = [tr for triples in source_triples.values() for tr in triples]
        inferred, tbox, found = fast_closure(source)
        findings = sorted((e.to_json() for e in found), key=lambda e: str(e["message"]))
        return Closure(source_triples, inferred, tbox, [str(e["message"]) for e in findings], time.perf_counter() - start,
                       findings=findings)

    import owlrl
    import rdflib

    graph = graph_of(tr for triples in source_triples.values() for tr in triples)
    if progress:
        progress(f"materialising OWL 2 RL closure of {len(graph)} ontology triples (owlrl)...")
    start = time.perf_counter()
    base = {(s, p, o) for triples in source_triples.values() for s, p, o in triples}
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    seconds = time.perf_counter() - start
    errors, inferred = [], []
    error_nodes = set(graph.subjects(rdflib.RDF.type, rdflib.URIRef(t.ERRNS + "ErrorMessage")))
    for node in error_nodes:
        errors.extend(str(m) for m in graph.objects(node, rdflib.URIRef(t.ERRNS + "error")))
    same_as = rdflib.OWL.sameAs
    for s, p, o in graph:
        if isinstance(s, rdflib.Literal) or isinstance(p, (rdflib.Literal, rdflib.BNode)):
            continue
        if p == same_as and s == o:
            continue
        if s in error_nodes:
            continue
        triple = (to_nt(s), to_nt(p), to_nt(o))
        if triple not in base:
            inferred.append(triple)
    source = [tr for triples in source_triples.values() for tr in triples]
    tbox = compile_tbox(source + inferred, source)
    if progress:
        progress(f"closure: {len(inferred)} entailed triples in {seconds:.1f} s")
    return Closure(source_triples, sorted(inferred), tbox, sorted(errors), seconds, findings=[finding(m) for m in sorted(errors)])
