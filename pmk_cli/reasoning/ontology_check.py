"""`pmk ontology check`: what the loaded ontologies hold, whether owlrl finds them consistent,
and how pmk's classes align to IEEE 1872."""

from __future__ import annotations

from collections.abc import Sequence

from pmk_cli.reasoning import ontology as onto
from pmk_cli.results import Result, Table
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.protocol import G

IEEE = "http://purl.org/ieee1872-owl/"
STANDARD_CONCEPT = t.pmk("standardConcept")


def check_ontology(path: str | None, ontology_files: Sequence[str] = (), progress=None) -> Result:
    target = kb_path(path)
    there = backends.exists(target)
    if there and not ontology_files:
        store = backends.open_read(target)
        try:
            source: dict[str, list[tuple[str, str, str]]] = {}
            for s, p, o, src in store.graph_rows(G.ONTOLOGY):
                source.setdefault(src, []).append((s, p, o))
            closure_count = store.count(G.CLOSURE)
            errors = list(store.meta("ontology_errors", []))
            classes = len(store.meta("tbox", {}).get("classes", []))
        finally:
            store.close()
    else:
        source = {}
        if there:
            store = backends.open_read(target)
            try:
                for s, p, o, src in store.graph_rows(G.ONTOLOGY):
                    source.setdefault(src, []).append((s, p, o))
            finally:
                store.close()
        else:
            source = onto.parse_all(onto.bundled_sources())
        extra = [onto.read_source(f) for f in ontology_files]
        source.update(onto.parse_all(extra))
        closure = onto.materialise(source, progress, engine="owlrl")  # the check is owlrl's
        closure_count, errors, classes = len(closure.inferred), closure.errors, len(closure.tbox.classes)
    triples = [tr for trs in source.values() for tr in trs]
    declared = {s for s, p, o in triples if p == t.TYPE and o == f"<{t.OWL}Class>"}
    alignment = []
    for s, p, o in sorted(triples):
        if p == t.SUBCLASS and s.startswith(f"<{t.PMK}") and o.startswith(f"<{IEEE}"):
            alignment.append({"class": t.local_name(s), "standard": t.lexical(o), "defined": o in declared})
    notes = sorted((t.local_name(s), str(t.value(o))) for s, p, o in triples if p == STANDARD_CONCEPT)
    data = {
        "ontologies": [{"name": n, "triples": len(trs)} for n, trs in sorted(source.items())],
        "triples": len(triples),
        "inferred": closure_count,
        "classes": classes,
        "consistent": not errors,
        "problems": errors,
        "alignment": alignment,
        "standard_concepts_without_iri": [{"class": c, "concept": n} for c, n in notes],
    }
    tables = [
        Table(["ontology", "triples"], [[o["name"], o["triples"]] for o in data["ontologies"]], "ontologies"),
        Table(["measure", "value"], [["asserted triples", len(triples)], ["inferred triples", closure_count],
                                     ["classes", classes], ["consistent", "yes" if not errors else "no"]], "closure"),
        Table(["class", "IEEE 1872 IRI", "defined in loaded files"],
              [[a["class"], a["standard"], "yes" if a["defined"] else "no"] for a in alignment], "alignment"),
    ]
    if errors:
        tables.append(Table(["problem"], [[e] for e in errors], "consistency problems (owlrl)"))
    return Result(data, tables, answer=not errors)
