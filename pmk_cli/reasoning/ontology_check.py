"""`pmk ontology check`: what the loaded ontologies hold, whether owlrl finds them consistent
(and, for the knowledge base as it is, whether its asserted scenes keep it so), how pmk's
classes align to IEEE 1872, and which pmk: terms of the user's files pmk's metaontology does
not define (exit 1 on inconsistency or on such a term)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.vocabulary import metaontology
from pmk_cli.results import Result, Table
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.integrity import scene_findings
from pmk_cli.storage.protocol import G

IEEE = "http://purl.org/ieee1872-owl/"
STANDARD_CONCEPT = t.pmk("standardConcept")
IMPORTS, ONTOLOGY = f"<{t.OWL}imports>", f"<{t.OWL}Ontology>"
RDF_SUFFIXES = (".owl", ".ttl", ".rdf", ".xml", ".nt", ".n3", ".owx")


def check_ontology(path: str | None, ontology_files: Sequence[str] = (), progress=None) -> Result:
    target = kb_path(path)
    there = backends.exists(target)
    imports: list[dict[str, str | None]] = []
    scenes: list[dict[str, object]] = []  # with files given, the scenes' findings were of another ontology: not shown
    if there and not ontology_files:
        store = backends.open_read(target)
        try:
            source: dict[str, list[tuple[str, str, str]]] = {}
            for s, p, o, src in store.graph_rows(G.ONTOLOGY):
                source.setdefault(src, []).append((s, p, o))
            closure_count = store.count(G.CLOSURE)
            errors = list(store.meta("ontology_errors", []))
            classes = len(store.meta("tbox", {}).get("classes", []))
            # the KB as it is: its scenes may make it inconsistent where the ontology alone is not
            scenes = scene_findings(store)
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
        parsed, imports = with_imports(ontology_files)
        source.update(parsed)
        closure = onto.materialise(source, progress, engine="owlrl")  # the check is owlrl's
        closure_count, errors, classes = len(closure.inferred), closure.errors, len(closure.tbox.classes)
    triples = [tr for trs in source.values() for tr in trs]
    declared = {s for s, p, o in triples if p == t.TYPE and o == f"<{t.OWL}Class>"}
    alignment = []
    for s, p, o in sorted(triples):
        if p == t.SUBCLASS and s.startswith(f"<{t.PMK}") and o.startswith(f"<{IEEE}"):
            alignment.append({"class": t.local_name(s), "standard": t.lexical(o), "defined": o in declared})
    notes = sorted((t.local_name(s), str(t.value(o))) for s, p, o in triples if p == STANDARD_CONCEPT)
    vocab = metaontology()
    unknown = [{"ontology": name, "term": t.lexical(term), "problem": why} for name, trs in sorted(source.items())
               if name not in onto.METAONTOLOGY for term in sorted({x for tr in trs for x in tr}) if (why := vocab.unknown(term))]
    data = {
        "ontologies": [{"name": n, "triples": len(trs)} for n, trs in sorted(source.items())],
        "triples": len(triples),
        "inferred": closure_count,
        "classes": classes,
        "consistent": not errors and not scenes,
        "problems": errors,
        "inconsistent": [part for part, found in (("ontology", errors), ("scenes", scenes)) if found],
        "scene_problems": [str(f["message"]) for f in scenes],
        "alignment": alignment,
        "standard_concepts_without_iri": [{"class": c, "concept": n} for c, n in notes],
        "unknown_pmk_terms": unknown,
    }
    tables = [
        Table(["ontology", "triples"], [[o["name"], o["triples"]] for o in data["ontologies"]], "ontologies"),
        Table(["measure", "value"], [["asserted triples", len(triples)], ["inferred triples", closure_count],
                                     ["classes", classes], ["consistent", _consistent(errors, scenes)]], "closure"),
        Table(["class", "IEEE 1872 IRI", "defined in loaded files"],
              [[a["class"], a["standard"], "yes" if a["defined"] else "no"] for a in alignment], "alignment"),
    ]
    if imports:
        data["imports"] = imports
        tables.insert(1, Table(["file", "imports", "followed"], [[Path(i["file"]).name, i["imports"], Path(i["followed"]).name
                                                                   if i["followed"] else "no: " + str(i["why"])] for i in imports], "owl:imports"))
    if errors:
        tables.append(Table(["problem"], [[e] for e in errors], "consistency problems (owlrl)"))
    if scenes:
        tables.append(Table(["problem"], [[f["message"]] for f in scenes], "inconsistencies of the asserted scenes"))
    if unknown:  # a typo in pmk's namespace is one more property to RDF, and a silent wrong answer to pmk
        tables.append(Table(["ontology", "problem"], [[u["ontology"], u["problem"]] for u in unknown], "pmk: terms the metaontology does not define"))
    warnings = [f"{Path(i['file']).name} imports {i['imports']}, not followed: {i['why']}" for i in imports if not i["followed"]]
    return Result(data, tables, answer=not errors and not scenes and not unknown, warnings=warnings)


def _consistent(errors: list[str], scenes: list[dict[str, object]]) -> str:
    """The closure table's answer, naming the part that is inconsistent: the ontology alone
    being consistent does not make a knowledge base whose scenes contradict it consistent."""
    if not errors and not scenes:
        return "yes"
    parts = [part for part, found in (("the ontology", errors), ("the asserted scenes", scenes)) if found]
    count = len(errors) + len(scenes)
    return f"no: {' and '.join(parts)} ({count} rule violation{'s' if count != 1 else ''})"


def with_imports(files: Sequence[str]) -> tuple[dict[str, list[tuple[str, str, str]]], list[dict[str, str | None]]]:
    """The files' triples and those of the files their owl:imports name, found next to the
    importing file (never fetched): a file whose name is the import IRI's last segment with an
    RDF extension (http://purl.org/ieee1872-owl/sumo-cora -> sumo-cora.owl), or whose
    owl:Ontology is that IRI. Returns the triples per file and one row per import: followed to
    which file, or why not."""
    parsed: dict[str, list[tuple[str, str, str]]] = {}
    report: list[dict[str, str | None]] = []
    queue = [onto.read_source(f) for f in files]
    while queue:
        src = queue.pop(0)
        if src.name in parsed:
            continue
        parsed.update(onto.parse_all([src]))
        for _s, _p, target in sorted(tr for tr in parsed[src.name] if tr[1] == IMPORTS):
            iri = t.lexical(target)
            if iri in _ontology_iris(parsed):
                report.append({"file": src.name, "imports": iri, "followed": "(already loaded)", "why": None})
                continue
            found = _beside(Path(src.name).parent, iri)
            report.append({"file": src.name, "imports": iri, "followed": str(found) if found else None,
                           "why": None if found else f"no file for it in {Path(src.name).parent}"})
            if found:
                queue.append(onto.read_source(str(found)))
    return parsed, report


def _ontology_iris(parsed: dict[str, list[tuple[str, str, str]]]) -> set[str]:
    return {t.lexical(s) for trs in parsed.values() for s, p, o in trs if p == t.TYPE and o == ONTOLOGY}


def _beside(folder: Path, iri: str) -> Path | None:
    stem = iri.rstrip("/#").rsplit("/", 1)[-1].rsplit("#", 1)[-1]
    for suffix in RDF_SUFFIXES:
        candidate = folder / f"{stem}{suffix}"
        if candidate.is_file():
            return candidate.resolve()
    for candidate in sorted(folder.iterdir()) if folder.is_dir() else []:
        if candidate.suffix.lower() in RDF_SUFFIXES and candidate.is_file():
            try:
                head = candidate.read_bytes()[:20000].decode("utf-8", errors="replace")
            except OSError:
                continue
            if f'rdf:about="{iri}"' in head and "Ontology" in head or f"<{iri}> a owl:Ontology" in head:
                return candidate.resolve()
    return None
