"""Which quads a SPARQL query can read: the (predicate, object) keys of its triple patterns
and property paths, from the query's text, without a SPARQL parser (rdflib's costs ~0.2 s of
imports and 30 ms a query; this reads the text in a millisecond).

Sound by construction, not by coverage: :func:`keys` returns a set only for a query made of
what it fully understands, and then every quad any of its patterns can match has its
(predicate, object) in the set, or its predicate with object None (any object). Anything else
(a variable predicate, a negated property set ``!(...)``, EXISTS, a subquery, SERVICE, FROM, a
collection, BASE or a relative IRI, RDF 1.2's triple terms, a word it does not know) gives
None, and the caller reads the whole dataset as before. A query that is not valid SPARQL may
get a set: Oxigraph refuses it whatever the store holds, with the same message.

Why a pattern's answer depends only on the quads its keys match: a basic graph pattern's
solutions map each triple pattern to a quad of the active graph, with the pattern's constant
predicate (and object); OPTIONAL, UNION, MINUS, FILTER, BIND, VALUES, GRAPH, aggregates and
solution modifiers combine those solutions (``GRAPH ?g`` ranges over the named graphs the query
is given, not over the store's). A property path's every step is a quad of one of its
predicates, except a zero-length step, which binds a node to itself: a path that can be empty
as a whole (``p*``, ``p?``, ``(p|q*)``) matches every node of the active graph (Oxigraph:
every subject and object, and a constant only when it is one), so it is refused; a zero-length
step inside a path that cannot be empty (``rdf:type/rdfs:subClassOf*``) starts at a node of
one of the path's own quads, which any dataset holding those quads has too.

An object is kept only where a pattern's verb is one plain IRI and its object an IRI
(``?c a ioc:Table``: the rdf:type quads whose object is ioc:Table); a literal object, a path,
a variable or a blank node keeps every object of the predicate.
"""

from __future__ import annotations

import re

from pmk_cli.storage.terms import TYPE

Key = tuple[str, "str | None"]  # (predicate, object) as N-Triples terms; object None: any


class Unknown(Exception):
    """The query has something :func:`keys` does not fully understand."""


_PN_CHARS = r"\w\-\u00B7\u0300-\u036F\u203F\u2040"
_PLX = r"%[0-9A-Fa-f]{2}|\\[_~.\-!$&'()*+,;=/?#@%]"
_PREFIX = rf"(?:[^\W\d_](?:[{_PN_CHARS}.]*[{_PN_CHARS}])?)?"
_LOCAL = rf"(?:(?:[\w:]|{_PLX})(?:(?:[{_PN_CHARS}.:]|{_PLX})*(?:[{_PN_CHARS}:]|{_PLX}))?)?"
_TOKEN = re.compile(rf"""
    (?P<ws>\s+|\#[^\n\r]*)
  | (?P<star><<|\{{\||\|\}})
  | (?P<iri><[^<>"{{}}|^`\\\x00-\x20]*>)
  | (?P<pname>{_PREFIX}:{_LOCAL})
  | (?P<var>[?$][{_PN_CHARS}]+)
  | (?P<string>\"\"\"(?:[^"\\]|\\.|"(?!""))*\"\"\"|'''(?:[^'\\]|\\.|'(?!''))*'''|"(?:[^"\\\n\r]|\\.)*"|'(?:[^'\\\n\r]|\\.)*')
  | (?P<lang>@[A-Za-z]+(?:-[A-Za-z0-9]+)*)
  | (?P<number>\d+\.\d*[eE][+-]?\d+|\.\d+[eE][+-]?\d+|\d+[eE][+-]?\d+|\d*\.\d+|\d+)
  | (?P<bnode>_:[{_PN_CHARS}](?:[{_PN_CHARS}.]*[{_PN_CHARS}])?)
  | (?P<word>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<punct>\^\^|&&|\|\||!=|<=|>=|[{{}}()\[\].,;|/^*+?!=<>\-])
""", re.VERBOSE)
# words that put triple patterns or a dataset where this reader does not follow them
_REFUSED = {"EXISTS", "SERVICE", "FROM", "BASE", "CONSTRUCT", "DESCRIBE", "LATERAL", "VERSION", "INSERT", "DELETE",
            "LOAD", "CLEAR", "DROP", "CREATE", "ADD", "MOVE", "COPY", "WITH", "USING"}
_UNESCAPE = re.compile(r"\\(.)")
_ABSOLUTE = re.compile(r"[A-Za-z][A-Za-z0-9+.\-]*:")


def _tokens(query: str) -> list[tuple[str, str]]:
    out = []
    at = 0
    while at < len(query):
        found = _TOKEN.match(query, at)
        if found is None:
            raise Unknown(f"no token at {at}")
        kind = found.lastgroup or ""
        if kind == "star":
            raise Unknown("RDF 1.2 triple terms")
        if kind != "ws":
            out.append((kind, found[0]))
        at = found.end()
    return out


def keys(query: str, prefixes: dict[str, str]) -> frozenset[Key] | None:
    """The keys of every quad the SELECT or ASK ``query`` can match, with ``prefixes``
    predeclared (the query's own PREFIX lines override them); None when it cannot say."""
    try:
        return frozenset(_Reader(_tokens(query), dict(prefixes)).query())
    except (Unknown, IndexError):
        return None


class _Reader:
    def __init__(self, tokens: list[tuple[str, str]], prefixes: dict[str, str]) -> None:
        self.tokens = tokens
        self.at = 0
        self.prefixes = prefixes
        self.found: set[Key] = set()

    # ---- tokens ----------------------------------------------------------------------
    def peek(self, ahead: int = 0) -> tuple[str, str]:
        k = self.at + ahead
        return self.tokens[k] if k < len(self.tokens) else ("end", "")

    def next(self) -> tuple[str, str]:
        token = self.peek()
        if token[0] == "end":
            raise Unknown("unexpected end")
        self.at += 1
        return token

    def is_word(self, word: str, ahead: int = 0) -> bool:
        kind, text = self.peek(ahead)
        return kind == "word" and text.upper() == word

    def is_punct(self, text: str, ahead: int = 0) -> bool:
        return self.peek(ahead) == ("punct", text)

    def expect(self, text: str) -> None:
        if self.next() != ("punct", text):
            raise Unknown(f"expected {text}")

    def iri(self, kind: str, text: str) -> str:
        """An IRI or prefixed name as an N-Triples term."""
        if kind == "iri":
            value = text[1:-1]
        else:
            prefix, local = text.split(":", 1)
            if prefix not in self.prefixes:
                raise Unknown(f"undeclared prefix {prefix}")  # Oxigraph refuses it anyway
            value = self.prefixes[prefix] + _UNESCAPE.sub(r"\1", local)
        if "\\" in value or not _ABSOLUTE.match(value):
            raise Unknown("an escaped or relative IRI")
        return f"<{value}>"

    # ---- the query -------------------------------------------------------------------
    def query(self) -> set[Key]:
        words = [text.upper() for kind, text in self.tokens if kind == "word"]
        if _REFUSED & set(words) or words.count("SELECT") + words.count("ASK") != 1:
            raise Unknown("a form or clause not followed")
        while self.is_word("PREFIX"):
            self.next()
            kind, name = self.next()
            iri_kind, value = self.next()
            if kind != "pname" or not name.endswith(":") or iri_kind != "iri":
                raise Unknown("a PREFIX line")
            self.prefixes[name[:-1]] = self.iri("iri", value)[1:-1]
        if not (self.is_word("SELECT") or self.is_word("ASK")):
            raise Unknown("not SELECT or ASK")
        # the projection has no braces (EXISTS is refused): the first brace opens WHERE's group
        while not self.is_punct("{"):
            self.next()
        self.group()
        # solution modifiers and a final VALUES block: expressions and data, no patterns (and
        # no brace but VALUES's: one would mean the group above ended where it does not)
        while self.peek()[0] != "end":
            if self.is_word("VALUES"):
                self.next()
                self.values()
            elif self.next()[1] in ("{", "}"):
                raise Unknown("a brace after the query's group")
        return self.found

    def group(self) -> None:
        self.expect("{")
        while not self.is_punct("}"):
            kind, text = self.peek()
            word = text.upper() if kind == "word" else ""
            if self.is_punct("."):
                self.next()
            elif word in ("OPTIONAL", "MINUS"):
                self.next()
                self.group()
            elif word == "GRAPH":
                self.next()
                kind, text = self.next()
                if kind == "pname" or kind == "iri":
                    self.iri(kind, text)
                elif kind != "var":
                    raise Unknown("GRAPH's name")
                self.group()
            elif word == "FILTER":
                self.next()
                if not self.is_punct("("):
                    kind, text = self.next()  # a function: a built-in's name or an IRI
                    if kind not in ("word", "pname", "iri"):
                        raise Unknown("FILTER")
                self.balanced()
            elif word == "BIND":
                self.next()
                self.balanced()
            elif word == "VALUES":
                self.next()
                self.values()
            elif self.is_punct("{"):
                self.group()
                while self.is_word("UNION"):
                    self.next()
                    self.group()
            else:
                self.triples()
        self.next()

    def balanced(self) -> None:
        """A parenthesised expression (no braces: EXISTS is refused)."""
        self.expect("(")
        depth = 1
        while depth:
            kind, text = self.next()
            if (kind, text) in (("punct", "{"), ("punct", "}")):
                raise Unknown("a brace in an expression")
            depth += {"(": 1, ")": -1}.get(text, 0) if kind == "punct" else 0

    def values(self) -> None:
        """VALUES ?x { ... } or VALUES (?x ?y) { (...) ... }: data, no patterns."""
        while not self.is_punct("{"):
            kind, text = self.next()
            if kind not in ("var", "punct") or (kind == "punct" and text not in "()"):
                raise Unknown("VALUES")
        self.next()
        while not self.is_punct("}"):
            kind, text = self.next()
            if kind == "punct" and text in "{[":
                raise Unknown("VALUES data")
        self.next()

    # ---- triples ---------------------------------------------------------------------
    def triples(self) -> None:
        """TriplesSameSubjectPath: a subject and its property list."""
        if self.is_punct("["):
            if self.node():  # [ p o ] may stand alone, [] may not
                if self.verb_starts():
                    self.properties()
                return
        else:
            self.term()
        self.properties()

    def node(self) -> bool:
        """A blank node's [ ... ] (or []); True when it had a property list."""
        self.expect("[")
        if self.is_punct("]"):
            self.next()
            return False
        self.properties()
        self.expect("]")
        return True

    def verb_starts(self) -> bool:
        kind, text = self.peek()
        return kind in ("var", "iri", "pname") or (kind == "word" and text == "a") or (
            kind == "punct" and text in ("^", "(", "!"))

    def properties(self) -> None:
        """PropertyListPathNotEmpty: verb objects (; verb objects)*."""
        while True:
            kind, text = self.peek()
            if kind == "var":
                raise Unknown("a variable predicate")
            steps, plain, empty = self.path()
            if empty:
                raise Unknown("a path that can be empty")
            while True:
                obj = self.object()
                for p in steps:
                    self.found.add((p, obj if plain else None))
                if not self.is_punct(","):
                    break
                self.next()
            if not self.is_punct(";"):
                return
            while self.is_punct(";"):
                self.next()
            if not self.verb_starts():
                return

    def object(self) -> str | None:
        """An object: its IRI when it is one, else None (a variable, literal, blank node)."""
        if self.is_punct("["):
            self.node()
            return None
        return self.term()

    def term(self) -> str | None:
        """VarOrTerm (or NIL): an IRI's N-Triples term, None for anything else."""
        kind, text = self.next()
        if kind in ("iri", "pname"):
            return self.iri(kind, text)
        if kind in ("var", "bnode", "number"):
            return None
        if kind == "string":
            if self.peek()[0] == "lang":
                self.next()
            elif self.is_punct("^^"):
                self.next()
                kind, text = self.next()
                if kind not in ("iri", "pname"):
                    raise Unknown("a datatype")
                self.iri(kind, text)
            return None
        if kind == "word" and text.lower() in ("true", "false"):
            return None
        if kind == "punct" and text in ("+", "-") and self.peek()[0] == "number":
            self.next()
            return None
        if (kind, text) == ("punct", "(") and self.is_punct(")"):  # NIL; a collection is refused
            self.next()
            return None
        raise Unknown(f"a term: {text}")

    # ---- property paths --------------------------------------------------------------
    def path(self) -> tuple[set[str], bool, bool]:
        """(the predicates of a verb, whether it is one plain IRI, whether it can be empty)."""
        steps: set[str] = set()
        plain, empty = self.alternative(steps, top=True)
        return steps, plain, empty

    def alternative(self, steps: set[str], top: bool = False) -> tuple[bool, bool]:
        plain, empty = self.sequence(steps, top)
        while self.is_punct("|"):
            self.next()
            plain = False
            empty = self.sequence(steps, False)[1] or empty
        return plain, empty

    def sequence(self, steps: set[str], top: bool) -> tuple[bool, bool]:
        plain, empty = self.element(steps, top)
        while self.is_punct("/"):
            self.next()
            plain = False
            empty = self.element(steps, False)[1] and empty
        return plain, empty

    def element(self, steps: set[str], top: bool) -> tuple[bool, bool]:
        plain = top
        if self.is_punct("^"):
            self.next()
            plain = False
        kind, text = self.next()
        if kind == "word" and text == "a":
            steps.add(TYPE)
            empty = False
        elif kind in ("iri", "pname"):
            steps.add(self.iri(kind, text))
            empty = False
        elif (kind, text) == ("punct", "("):
            plain = False
            empty = self.alternative(steps)[1]
            self.expect(")")
        else:
            raise Unknown(f"a path: {text}")  # ! (a negated property set) among them
        if self.peek() in (("punct", "?"), ("punct", "*"), ("punct", "+")):
            mod = self.next()[1]
            plain = False
            empty = empty or mod in "?*"
        return plain, empty
