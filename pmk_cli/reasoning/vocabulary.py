"""The metaontology's vocabulary (ontology/pmk.ttl, closed): the classes, individuals and
properties a lab may use. Lab files are checked against it (a `parent: MovableObjekt` is refused
with "did you mean MovableObject?"), and so are the pmk: terms of OWL lab files, which RDF
itself never checks (`pmk:maxApperture` would be one more property, silently).
"""

from __future__ import annotations

import difflib
import functools
from collections import defaultdict
from dataclasses import dataclass, field

from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
OWL_CLASS = f"<{t.OWL}Class>"


@dataclass
class Vocabulary:
    classes: dict[str, str]  # local name -> IRI term, pmk: classes only
    supers: dict[str, set[str]]  # class term -> its superclasses (itself included)
    members: dict[str, set[str]] = field(default_factory=dict)  # class term -> individuals typed with it (closed)
    terms: set[str] = field(default_factory=set)  # every pmk: term pmk.ttl defines or uses as a subject

    def is_a(self, cls: str, ancestor: str) -> bool:
        return ancestor in self.supers.get(cls, {cls})

    def subclasses(self, ancestor: str) -> list[str]:
        """The local names of pmk: classes under ``ancestor`` (a term), itself included."""
        return sorted(n for n, c in self.classes.items() if self.is_a(c, ancestor))

    def individuals(self, cls: str) -> dict[str, str]:
        """Local name -> term of the individuals of class ``cls`` (a term): pmk:Glass for Material."""
        return {t.local_name(x): x for x in self.members.get(cls, ())}

    def unknown(self, term: str) -> str | None:
        """For a pmk: term the metaontology does not define: the message, with the closest one."""
        if not term.startswith(f"<{t.PMK}") or term in self.terms:
            return None
        name = t.local_name(term)
        close = difflib.get_close_matches(name, sorted(t.local_name(x) for x in self.terms), n=1, cutoff=0.75)
        return f"pmk:{name} is not a term of pmk's metaontology" + (f" (did you mean pmk:{close[0]}?)" if close else "")


def of_closure(source: list[Triple], inferred: list[Triple]) -> Vocabulary:
    everything = [*source, *inferred]
    supers: dict[str, set[str]] = defaultdict(set)
    members: dict[str, set[str]] = defaultdict(set)
    for s, p, o in everything:
        if p == t.SUBCLASS and t.is_iri(o):
            supers[s].add(o)
        elif p == t.TYPE:
            members[o].add(s)
    declared = members.get(OWL_CLASS, set()) | set(supers)
    classes = {t.local_name(c): c for c in declared if c.startswith(f"<{t.PMK}")}
    for c in classes.values():
        supers[c].add(c)
    terms = {s for s, _, _ in source if s.startswith(f"<{t.PMK}")}
    return Vocabulary(classes, dict(supers), dict(members), terms)


@functools.cache
def metaontology() -> Vocabulary:
    """pmk.ttl's vocabulary, from its closure (shipped with pmk, or computed once and kept)."""
    from pmk_cli.reasoning import cache
    from pmk_cli.reasoning import ontology as onto

    sources = onto.bundled_sources(onto.METAONTOLOGY)
    key = cache.key_of([s.sha256 for s in sources], onto.ENGINE_VERSION)
    kept = cache.load(key)
    if kept is not None:
        source = [tuple(tr) for sha in kept["source"] for tr in kept["source"][sha]]
        return of_closure(source, [tuple(tr) for tr in kept["inferred"]])  # type: ignore[arg-type]
    closure = onto.materialise(onto.parse_all(sources))
    return of_closure([tr for trs in closure.source.values() for tr in trs], closure.inferred)
