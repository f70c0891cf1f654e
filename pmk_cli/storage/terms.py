"""RDF terms as N-Triples strings.

The knowledge base stores every term in its N-Triples form (``<iri>``, ``_:b``, ``"lex"^^<dt>``)
so that a read needs neither rdflib nor a parser: decoding a literal is a string split, and the
stored rows concatenate into valid N-Quads for the SPARQL engine.
"""

from __future__ import annotations

import math
import re

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
XSD = "http://www.w3.org/2001/XMLSchema#"
PMK = "https://w3id.org/pmk#"
IOC = "https://w3id.org/pmk/ioc-lab#"
KB = "https://w3id.org/pmk/kb#"
ERRNS = "http://www.daml.org/2002/03/agents/agent-ont#"

# Predeclared in `pmk query sparql` and used to print IRIs compactly: the project's
# vocabularies, the IOC-Lab's, the KB's own individuals and graphs, and IEEE 1872-owl's.
PREFIXES = {"pmk": PMK, "ioc": IOC, "kb": KB, "graph": "https://w3id.org/pmk/graph/", "rdf": RDF, "rdfs": RDFS, "owl": OWL,
            "xsd": XSD, "sumo": "http://purl.org/ieee1872-owl/sumo-cora#", "cora": "http://purl.org/ieee1872-owl/cora-bare#",
            "corax": "http://purl.org/ieee1872-owl/corax#", "rparts": "http://purl.org/ieee1872-owl/rparts#",
            "pos": "http://purl.org/ieee1872-owl/pos#"}

TYPE = f"<{RDF}type>"
SUBCLASS = f"<{RDFS}subClassOf>"
LABEL = f"<{RDFS}label>"
THING = f"<{OWL}Thing>"
NOTHING = f"<{OWL}Nothing>"

_DOUBLE = f"<{XSD}double>"
_NUMERIC = {f"<{XSD}{t}>" for t in ("double", "decimal", "float", "integer", "int", "long",
                                     "short", "nonNegativeInteger", "positiveInteger")}
_BOOLEAN = f"<{XSD}boolean>"
_INTEGER = f"<{XSD}integer>"


# RDF 1.1's skolem IRIs of pmk's blank nodes on a SPARQL server: written in several requests, a
# node stays one node, and a later write can delete it
GENID = "https://w3id.org/pmk/.well-known/genid/"


def skolem(term: str) -> str:
    """A blank node as its skolem IRI; any other term as it is."""
    return f"<{GENID}{term[2:]}>" if term.startswith("_:") else term


def iri(value: str) -> str:
    return f"<{value}>"


def pmk(local: str) -> str:
    return f"<{PMK}{local}>"


def kb(local: str) -> str:
    return f"<{KB}{local}>"


def is_iri(term: str) -> bool:
    return term.startswith("<")


def is_literal(term: str) -> bool:
    return term.startswith('"')


def is_bnode(term: str) -> bool:
    return term.startswith("_:")


def iri_value(term: str) -> str:
    return term[1:-1]


def local_name(term: str) -> str:
    """``<https://w3id.org/pmk/ioc-lab#PR1>`` -> ``PR1``; a bnode or literal is returned as is."""
    if not is_iri(term):
        return term
    value = term[1:-1]
    for sep in ("#", "/", ":"):
        if sep in value:
            tail = value.rsplit(sep, 1)[1]
            if tail:
                return tail
    return value


def _escape(text: str) -> str:
    return (text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
            .replace("\r", "\\r"))


def string(text: str) -> str:
    return f'"{_escape(text)}"'


def double(value: float) -> str:
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {value!r}")
    return f'"{float(value)!r}"^^{_DOUBLE}'


def integer(value: int) -> str:
    return f'"{int(value)}"^^{_INTEGER}'


def boolean(value: bool) -> str:
    return f'"{"true" if value else "false"}"^^{_BOOLEAN}'


_LIT = re.compile(r'^"(.*)"(?:\^\^(<[^>]*>)|@([A-Za-z0-9-]+))?$', re.S)
_UNESCAPE = re.compile(r'\\(u[0-9A-Fa-f]{4}|U[0-9A-Fa-f]{8}|.)', re.S)
_SIMPLE = {"t": "\t", "b": "\b", "n": "\n", "r": "\r", "f": "\f", '"': '"', "'": "'", "\\": "\\"}


def _unescape(text: str) -> str:
    if "\\" not in text:
        return text

    def sub(match: re.Match[str]) -> str:
        code = match.group(1)
        if code[0] in "uU" and len(code) > 1:
            return chr(int(code[1:], 16))
        return _SIMPLE.get(code, code)

    return _UNESCAPE.sub(sub, text)


def literal_parts(term: str) -> tuple[str, str | None, str | None]:
    """Lexical form, datatype term and language tag of a literal term."""
    match = _LIT.match(term)
    if not match:
        raise ValueError(f"not a literal term: {term!r}")
    return _unescape(match.group(1)), match.group(2), match.group(3)


def value(term: str) -> object:
    """The Python value of a term: numbers, booleans and strings for literals, the local name
    for IRIs (what pmk prints), the bnode label otherwise."""
    if is_literal(term):
        lexical, datatype, _ = literal_parts(term)
        if datatype in _NUMERIC:
            number = float(lexical)
            if datatype != _DOUBLE and number.is_integer() and "." not in lexical and "e" not in lexical.lower():
                return int(number)
            return number
        if datatype == _BOOLEAN:
            return lexical in ("true", "1")
        return lexical
    return local_name(term)


_DOUBLE_SUFFIX = f'"^^{_DOUBLE}'


def number(term: str) -> float:
    """A numeric literal as float; raises ValueError for anything else."""
    if term.endswith(_DOUBLE_SUFFIX) and term[0] == '"':  # poses and sizes: most numbers read
        try:
            return float(term[1:-len(_DOUBLE_SUFFIX)])
        except ValueError:
            pass  # not a plain lexical form: the general path decides
    result = value(term)
    if isinstance(result, bool) or not isinstance(result, (int, float)):
        raise ValueError(f"not a number: {term}")
    return float(result)


def lexical(term: str) -> str:
    """SPARQL-style plain string of a term: full IRI, literal's lexical form, bnode label."""
    if is_iri(term):
        return term[1:-1]
    if is_literal(term):
        return literal_parts(term)[0]
    return term


_TERM = re.compile(r'\s*(<[^>\s]*>|_:[^\s]+|"(?:[^"\\]|\\.)*"(?:@[A-Za-z0-9-]+|\^\^<[^>\s]*>)?)')


def split_nquad(line: str) -> tuple[str, str, str, str]:
    """(s, p, o, graph) terms of one N-Quads line, as pmk writes them; ValueError otherwise."""
    out, pos = [], 0
    for _ in range(4):
        m = _TERM.match(line, pos)
        if not m:
            raise ValueError(f"no term at column {pos + 1}")
        out.append(m.group(1))
        pos = m.end()
    if line[pos:].strip() != ".":
        raise ValueError("a line ends with ' .'")
    return out[0], out[1], out[2], out[3]


_INTEGERS = {f"{XSD}{t}" for t in ("integer", "int", "long", "short", "byte", "nonNegativeInteger", "positiveInteger",
                                     "nonPositiveInteger", "negativeInteger", "unsignedLong", "unsignedInt",
                                     "unsignedShort", "unsignedByte")}
_REALS = {f"{XSD}{t}" for t in ("decimal", "double", "float")}


def json_value(lexical: str, datatype: str | None) -> object:
    """A literal as JSON: numbers of the numeric XSD types, booleans of xsd:boolean (so that a
    pipeline reads a COUNT as 66, not "66"), its lexical form otherwise, and when the lexical
    form is not a valid one of its type (JSON has no NaN, so "NaN"^^xsd:double stays a string)."""
    try:
        if datatype in _INTEGERS:
            return int(lexical.strip())
        if datatype in _REALS:
            number = float(lexical.strip())
            return number if math.isfinite(number) else lexical
    except ValueError:
        return lexical
    if datatype == f"{XSD}boolean" and lexical.strip() in ("true", "false", "1", "0"):
        return lexical.strip() in ("true", "1")
    return lexical


def compact(value: str, prefixes: dict[str, str] | None = None) -> str:
    """An IRI (plain, not N-Triples) as prefix:local where a PREFIXES entry (or one of
    ``prefixes``, a user's ontology's) fits and the local part is a plain name, else as it is."""
    for prefix, ns in [*PREFIXES.items(), *(prefixes or {}).items()]:
        if value.startswith(ns) and re.fullmatch(r"[A-Za-z_][\w.-]*", value[len(ns):] or "-"):
            return f"{prefix}:{value[len(ns):]}"
    return value
