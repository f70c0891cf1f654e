"""The OWL 2 datatype map (W3C OWL 2 Structural Specification, section 4), for rule dt-not-type:
whether a literal's value is in a datatype's value space.

The value spaces fall into families that are pairwise disjoint: the reals (owl:real and
owl:rational, xsd:decimal, xsd:integer and its subtypes, each an interval of the integers),
xsd:double, xsd:float (OWL 2 makes these two and the reals three disjoint spaces, although the
numbers look alike), the strings (xsd:string and its subtypes, each a lexical pattern; with
rdf:PlainLiteral also holding the language-tagged strings), xsd:boolean, xsd:hexBinary,
xsd:base64Binary, xsd:anyURI, the time instants (xsd:dateTime; xsd:dateTimeStamp those with a
time zone) and rdf:XMLLiteral. rdfs:Literal holds every value. A literal is taken as its
datatype says (``"1"^^xsd:integer`` is in xsd:byte, ``"1.5"^^xsd:decimal`` is not in
xsd:integer, ``"0.3"^^xsd:double`` is in no real datatype); a plain literal is a string, as RDF
1.1 reads it. owlrl checks less: only the top families of its disjointness table, and only
between datatypes its input's literals use (tests/test_differential.py pins the difference).

Nothing is said (None) of a datatype outside the map (a user's own, xsd:date) nor of a literal
whose lexical form its datatype does not accept: owlrl's lexical check rejects valid doubles
("0.0"), and pmk does not report ill-typed literals.
"""

from __future__ import annotations

import re
from decimal import Decimal, InvalidOperation

from pmk_cli.storage import terms as t

_X, _O, _R, _F = t.XSD, t.OWL, t.RDFS, t.RDF
LITERAL = f"<{_R}Literal>"
PLAIN = f"<{_F}PlainLiteral>"
LANG_STRING = f"<{_F}langString>"

# the integer datatypes, as intervals (None: unbounded)
_INTERVALS: dict[str, tuple[int | None, int | None]] = {
    "integer": (None, None), "nonNegativeInteger": (0, None), "positiveInteger": (1, None),
    "nonPositiveInteger": (None, 0), "negativeInteger": (None, -1),
    "long": (-2**63, 2**63 - 1), "int": (-2**31, 2**31 - 1), "short": (-2**15, 2**15 - 1), "byte": (-128, 127),
    "unsignedLong": (0, 2**64 - 1), "unsignedInt": (0, 2**32 - 1), "unsignedShort": (0, 2**16 - 1), "unsignedByte": (0, 255),
}
INTEGERS = {f"<{_X}{n}>": bounds for n, bounds in _INTERVALS.items()}
REALS = {f"<{_X}decimal>", f"<{_O}real>", f"<{_O}rational>"}
# the string datatypes, as the patterns of their lexical forms (XML's names approximated by \w)
_NAME = r"[^\W\d][\w.:-]*"
STRINGS: dict[str, re.Pattern[str] | None] = {
    f"<{_X}string>": None,
    f"<{_X}normalizedString>": re.compile(r"[^\r\n\t]*"),
    f"<{_X}token>": re.compile(r"(?:[^\s]+(?: [^\s]+)*)?"),
    f"<{_X}language>": re.compile(r"[a-zA-Z]{1,8}(?:-[a-zA-Z0-9]{1,8})*"),
    f"<{_X}Name>": re.compile(_NAME),
    f"<{_X}NCName>": re.compile(_NAME.replace(":", "")),
    f"<{_X}NMTOKEN>": re.compile(r"[\w.:-]+"),
}
_OTHERS = ("double", "float", "boolean", "hexBinary", "base64Binary", "anyURI", "dateTime")
STAMP = f"<{_X}dateTimeStamp>"
XML = f"<{_F}XMLLiteral>"
_ZONE = re.compile(r"(?:Z|[+-]\d\d:\d\d)$")


def family(datatype: str) -> str | None:
    """The family of disjoint value spaces a datatype of the map belongs to, or None."""
    if datatype in REALS or datatype in INTEGERS:
        return "real"
    if datatype in STRINGS or datatype == PLAIN:
        return "string"
    if datatype == STAMP:
        return f"<{_X}dateTime>"
    if datatype == XML or datatype in {f"<{_X}{n}>" for n in _OTHERS}:
        return datatype
    return None


SUPPORTED = {*REALS, *INTEGERS, *STRINGS, PLAIN, STAMP, XML, LITERAL, *(f"<{_X}{n}>" for n in _OTHERS)}


def contains(datatype: str, literal: str) -> bool | None:
    """Whether ``literal``'s value is in ``datatype``'s value space; None: the map does not say."""
    if datatype == LITERAL:
        return True
    target = family(datatype)
    lexical, own, lang = t.literal_parts(literal)
    if lang is not None:  # a language-tagged string: in rdf:PlainLiteral only
        return None if target is None else datatype == PLAIN
    own = own or f"<{_X}string>"
    mine = family(own)
    if target is None or mine is None:
        return None
    if mine != target:
        return False
    if target == "real":
        return _in_reals(datatype, own, lexical)
    if target == "string":
        pattern = STRINGS.get(datatype)
        return True if pattern is None else bool(pattern.fullmatch(lexical))
    if datatype == STAMP and own != STAMP:
        return bool(_ZONE.search(lexical.strip()))
    return True


def _in_reals(datatype: str, own: str, lexical: str) -> bool | None:
    if datatype not in INTEGERS:
        return True  # every value of a real datatype is a decimal's, a rational's, a real's
    if own in INTEGERS and INTEGERS[datatype] == (None, None):
        return True  # an integer datatype's literal is an integer
    try:
        number = Decimal(lexical.strip())
    except InvalidOperation:
        return None
    if not number.is_finite() or number != number.to_integral_value():
        return False if number.is_finite() else None
    low, high = INTEGERS[datatype]
    return (low is None or number >= low) and (high is None or number <= high)
