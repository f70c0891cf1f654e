"""Class names for what users and detectors write: a scene's `class: Wineglass`, a detector's
class id `wine glass`, resolved against every loaded ontology's local names and labels."""

from __future__ import annotations

import difflib
from collections import defaultdict

from pmk_cli.reasoning.tbox import TBox
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import Reader


class Classes:
    """Class names of the loaded ontologies: local names and labels, for scene files."""

    def __init__(self, tb: TBox) -> None:
        self.tb = tb
        # declared classes first: a name only an undeclared class has (ex:Tumbler rdfs:subClassOf
        # ioc:Cup) is found next, and one it shares with a declared class is the declared one's
        # (pmk:Artifact, not the IEEE class sumo-cora:Artifact it is aligned with)
        self.by_name: dict[str, set[str]] = defaultdict(set)
        self.used: dict[str, set[str]] = defaultdict(set)
        for table, classes in ((self.by_name, tb.classes), (self.used, tb.used_classes)):
            for c in classes:
                table[t.local_name(c)].add(c)
                for label in tb.labels.get(c, []):
                    table[label].add(c)
        self.known = set(tb.classes) | set(tb.used_classes) | set(tb.super_sets)

    def find(self, name: str) -> tuple[str | None, str | None]:
        if name.startswith(("http://", "https://", "urn:")):
            term = t.iri(name)
            return (term, None) if term in self.known else (None, f"unknown class IRI '{name}'")
        found = sorted(self.by_name.get(name) or self.used.get(name, ()))
        if len(found) == 1:
            return found[0], None
        if found:
            return None, f"class '{name}' is ambiguous: {', '.join(f[1:-1] for f in found)}; give the full IRI"
        close = difflib.get_close_matches(name, [*self.by_name, *self.used], n=1)
        return None, f"unknown class '{name}'" + (f" (did you mean '{close[0]}'?)" if close else "") + \
            "; classes come from the knowledge base's labs and ontologies (describe one in a lab file: --lab, docs/lab-format.md; or --ontology)"


class DetectorClasses:
    """Detector class ids to classes: pmk:detectorLabel, else a class's name or label, any case."""

    def __init__(self, view: Reader, tb: TBox) -> None:
        self.exact = Classes(tb)
        self.folded: dict[str, set[str]] = defaultdict(set)
        for name, classes in {**self.exact.used, **self.exact.by_name}.items():  # a declared class's name wins
            self.folded[name.lower()].update(classes)
        self.mapped: dict[str, set[str]] = defaultdict(set)
        for _g, c in view.store.subjects_with(t.pmk("detectorLabel")):
            for label in view.values(c, t.pmk("detectorLabel")):
                self.mapped[str(t.value(label)).lower()].add(c)

    def find(self, name: str) -> tuple[str | None, str | None]:
        for table in (self.mapped, self.folded):
            found = sorted(table.get(name.lower(), ()))
            if len(found) == 1:
                return found[0], None
            if found:
                return None, f"ambiguous: {', '.join(t.local_name(c) for c in found)}"
        return self.exact.find(name)
