"""Naming a fact on the command line: `beaker01 a Fragile`, `wineglass01 inside box01`,
`beaker01 mass 0.1`, `'ex:p1 ex:partOf ex:robot1'`, `<IRI> <IRI> <IRI>`.

Individuals resolve as every command resolves them (local names, then case-insensitively where
that names one); classes and properties by local name, prefixed name or full IRI among the
ontology's terms. A number is compared as a number with the subject's values of the property.
"""

from __future__ import annotations

from collections import defaultdict
from functools import cached_property

from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.explain.view import View
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import close_names

Triple = tuple[str, str, str]
TYPE_WORDS = {"a", "type", "rdf:type", "is", "isa"}
CLASS_OBJECTS = {t.TYPE, t.SUBCLASS, f"<{t.OWL}equivalentClass>", f"<{t.RDFS}domain>", f"<{t.RDFS}range>", f"<{t.OWL}disjointWith>"}
PROPERTY_OBJECTS = {f"<{t.RDFS}subPropertyOf>", f"<{t.OWL}equivalentProperty>", f"<{t.OWL}inverseOf>"}
SPATIAL_WORDS = {"on", "inside", "left", "right", "above", "below", "behind", "in_front_of", "contains", "occupies"}


def split_words(words: list[str]) -> list[str]:
    if len(words) == 1:
        words = words[0].split()
    if len(words) != 3:
        raise UsageError(f"a fact is three words, subject predicate object; got {len(words)}",
                         hint="pmk why OBJ a CLASS; pmk why OBJ inside OTHER; pmk why OBJ mass 0.55 (e.g. pmk why mug1 on table1)")
    return words


class Names:
    """The KB's terms by local name: the ontology's, and individuals through the names table."""

    def __init__(self, view: View) -> None:
        self.view = view
        self.by_local: dict[str, set[str]] = defaultdict(set)
        for s, p, o in view.ontology:
            for term in (s, p, o):
                if t.is_iri(term):
                    self.by_local[t.local_name(term)].add(term)
        listing = view.store.meta("ontologies", []) or []
        self.prefixes = {**t.PREFIXES}
        for entry in listing:  # type: ignore[union-attr]
            self.prefixes.update(dict(entry.get("prefixes") or {}))  # type: ignore[union-attr]

    def term(self, word: str, role: str) -> str:
        if word.startswith("<") and word.endswith(">"):
            return word
        if word.startswith(("http://", "https://", "urn:")):
            return t.iri(word)
        if ":" in word and not word.startswith("_:"):
            prefix, local = word.split(":", 1)
            if prefix in self.prefixes:
                return t.iri(self.prefixes[prefix] + local)
            raise NotFoundError(f"unknown prefix '{prefix}:' in '{word}'", hint=f"known prefixes: {', '.join(sorted(self.prefixes))}")
        if role == "class":  # as a scene's `class:` is read: a declared class's name wins (pmk:Artifact, not sumo-cora's)
            cls, _why = self._classes.find(word)
            if cls is not None:
                return cls
        found = self.view.store.lookup(word) if role != "property" else []
        if len(found) == 1:
            return found[0]
        local = self.by_local.get(word, set())
        if role == "property":
            local = {term for term in local if self._is_property(term)} or local
        if len(local | set(found)) == 1:
            return next(iter(local | set(found)))
        if not local and not found:
            nocase = self._nocase(word, role)
            if len(nocase) == 1:
                return nocase[0]
            local = set(nocase)
        if len(local | set(found)) > 1:
            named = sorted(x[1:-1] for x in local | set(found))
            raise NotFoundError(f"'{word}' names {len(named)} terms: {', '.join(named[:6])}", hint="give a prefixed name or the full IRI")
        candidates = sorted(self.by_local) + [n for n in self._individual_names()]
        close = close_names(word, candidates)
        hint = (f"did you mean {' or '.join(close)}?" if close else
                "`pmk list objects` lists the objects; classes and properties are the ontology's (`pmk query sparql 'SELECT ?c WHERE { ?c a owl:Class }'`)")
        raise NotFoundError(f"unknown {role} '{word}': the knowledge base has no term of that name", hint=hint)

    @cached_property
    def _classes(self):
        from pmk_cli.reasoning.classes import Classes
        from pmk_cli.reasoning.tbox import TBox

        return Classes(TBox.from_json(self.view.store.meta("tbox")))

    def _is_property(self, term: str) -> bool:
        kinds = self.view.spo[term].get(t.TYPE, set())
        return bool(kinds & {f"<{t.OWL}ObjectProperty>", f"<{t.OWL}DatatypeProperty>", f"<{t.RDF}Property>",
                             f"<{t.OWL}AnnotationProperty>"}) or bool(self.view.pos[term])

    def _nocase(self, word: str, role: str) -> list[str]:
        if role != "property":
            found = self.view.store.lookup_nocase(word)
            if found:
                return found
        low = word.lower()
        return sorted({term for name, terms in self.by_local.items() if name.lower() == low for term in terms})

    def _individual_names(self) -> list[str]:
        from pmk_cli.storage.reader import Reader

        return Reader(self.view.store).names("object")

    def predicate(self, word: str) -> str:
        if word.lower() in TYPE_WORDS:
            return t.TYPE
        if word in SPATIAL_WORDS:
            return t.pmk(word)
        return self.term(word, "property")

    def value(self, s: str, p: str, word: str) -> str:
        """The object: a class for rdf:type, a number or a boolean compared with the subject's
        values, else a name."""
        if p in CLASS_OBJECTS:
            return self.term(word, "class")
        if p in PROPERTY_OBJECTS:
            return self.term(word, "property")
        if word.startswith('"') and ('"^^<' in word or '"@' in word):
            return word  # an N-Triples literal, as --json prints it back
        literal = _literal(word)
        if literal is not None:
            kind, value = literal
            for o in sorted(self.view.objects(s, p)):
                if t.is_literal(o) and _same_value(o, kind, value):
                    return o
            if kind == "number":
                return t.double(float(value))  # type: ignore[arg-type]
            if kind == "bool":
                return t.boolean(bool(value))
            return t.string(str(value))
        return self.term(word, "object")


def _literal(word: str) -> tuple[str, object] | None:
    if word.startswith('"') and word.endswith('"') and len(word) >= 2:
        return "string", word[1:-1]
    if word.lower() in ("true", "false"):
        return "bool", word.lower() == "true"
    try:
        return "number", float(word)
    except ValueError:
        return None


def _same_value(term: str, kind: str, value: object) -> bool:
    try:
        mine = t.value(term)
    except (ValueError, TypeError):
        return False
    if kind == "number":
        return isinstance(mine, (int, float)) and not isinstance(mine, bool) and abs(float(mine) - float(value)) <= 1e-12 * max(1.0, abs(float(value)))  # type: ignore[arg-type]
    if kind == "bool":
        return mine is value
    return str(mine) == value
