"""Ontology files into a knowledge base: which sources changed (by content), their OWL 2 RL
closure (owlrl, the reference), and writing the ontology, closure, compiled TBox and names.
Used by every write that may bring ontologies (`pmk assert --ontology`, `pmk kb init`)."""

from __future__ import annotations

import os
import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli import bounds
from pmk_cli.errors import OntologyError, UsageError
from pmk_cli.lab.files import bundled_lab, is_lab_file, lab_source
from pmk_cli.reasoning import cache
from pmk_cli.reasoning import ontology as onto
from pmk_cli.reasoning.tbox import TBox
from pmk_cli.reasoning.values import resolve
from pmk_cli.reasoning.vocabulary import metaontology
from pmk_cli.results import Progress
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.integrity import finding
from pmk_cli.storage.protocol import Backend, G

Triple = tuple[str, str, str]
ONTOLOGY_SRC = "#ontology"


def default_labs() -> list[str]:
    """The lab a new knowledge base starts with when nothing names one: $PMK_LAB (ioc-lab)."""
    chosen = os.environ.get("PMK_LAB", "").strip()
    return [chosen] if chosen else []


@dataclass
class InitResult:
    kb: str
    ontologies: list[str]
    triples: int
    seconds: float
    inconsistencies: list[dict[str, object]] = field(default_factory=list)  # the ontology's own (storage.integrity)


@dataclass
class OntologyPlan:
    """What a write brings to the knowledge base's ontology: the sources to (re)load (none when
    nothing changed), the KB's new list of sources, and what the user should hear."""

    changed: list[onto.Source]
    listing: list[dict[str, object]]
    warnings: list[str] = field(default_factory=list)


def read_sources(files: Sequence[str] = (), labs: Sequence[str] = (), base: Path | None = None) -> list[onto.Source]:
    """The sources named on a command line: ontology files (a YAML or JSON lab given as an
    ontology is read as the lab it is) and labs (bundled names or paths)."""
    out = [lab_source(f) if is_lab_file(f) else onto.read_source(f) for f in files]
    return out + [lab_source(ref, base) for ref in labs]


def _entry(s: onto.Source) -> dict[str, object]:
    out: dict[str, object] = {"name": s.name, "sha256": s.sha256, "file_sha256": s.file_sha256, "bundled": s.bundled, "kind": s.kind,
                              "prefixes": onto.prefixes_of(s)}
    if s.depends:
        out["depends"] = [list(d) for d in s.depends]
    return out


def _unchanged(entry: dict[str, object]) -> bool:
    """The remembered file and what it names (a lab's URDFs) are what was loaded, by content."""
    import hashlib

    for file, want in [(entry["name"], entry.get("file_sha256") or entry["sha256"]), *(entry.get("depends") or [])]:  # type: ignore[misc]
        try:
            if hashlib.sha256(Path(str(file)).read_bytes()).hexdigest() != want:
                return False
        except OSError:
            return False
    return True


def plan_ontology(store: Backend | None, given: Sequence[onto.Source] = ()) -> OntologyPlan:
    """The sources to (re)load: the metaontology (a newer pmk may ship a changed one), the
    bundled labs the KB holds (likewise), the ``given`` sources, and every remembered file
    whose content changed on disk since it was loaded: a remembered file is never silently
    stale. A remembered file that is gone is kept as it was, with a warning."""
    known = [dict(k) for k in (store.meta("ontologies", []) if store else []) or []]  # type: ignore[union-attr]
    names = {s.name for s in given}
    incoming = list(onto.bundled_sources())
    warnings: list[str] = []
    for k in known:
        name = str(k["name"])
        if name in names or name in onto.METAONTOLOGY:
            continue
        if k.get("bundled") and k.get("kind") == "lab":
            incoming.append(bundled_lab(name))
        elif not k.get("bundled") and Path(name).is_absolute():
            if not Path(name).is_file():
                warnings.append(f"{name}, which this knowledge base was given, is gone; it keeps what it had of it")
                continue
            if _unchanged(k):  # by content, without compiling it again (a write's common case)
                continue
            now = lab_source(name) if k.get("kind") == "lab" else onto.read_source(name)
            if now.sha256 != k["sha256"]:
                warnings.append(f"{name} changed since the knowledge base loaded it: re-read and re-reasoned")
                incoming.append(now)
    incoming += list(given)
    changed = [s for s in incoming if not any(k["name"] == s.name and k["sha256"] == s.sha256 for k in known)]
    if store and store.meta("engine_version") != onto.ENGINE_VERSION:
        # compiled by another pmk: the bundled files are re-read, so everything is re-closed
        changed += [s for s in incoming if s.bundled and s not in changed]
    if not changed:
        return OntologyPlan([], known, warnings)
    renamed = {s.name for s in changed}
    listing = [k for k in known if k["name"] not in renamed] + [_entry(s) for s in changed]
    return OntologyPlan(changed, listing, warnings)


def unknown_terms(source: dict[str, list[Triple]], names: set[str]) -> list[str]:
    """For the sources ``names`` (OWL files a user wrote): every pmk: term the metaontology
    does not define, once, with the closest one (pmk:maxApperture -> pmk:maxAperture)."""
    vocab = metaontology()
    out: list[str] = []
    for name in sorted(names):
        seen: set[str] = set()
        for triple in source.get(name, []):
            for term in triple:
                if term not in seen:
                    seen.add(term)
                    why = vocab.unknown(term)
                    if why:
                        out.append(f"{name}: {why}")
    return out


# The figures of pmk's vocabulary, with the bounds of docs/scene-format.md: an ontology file's
# value outside them is refused as a scene's is (a 1e308 m table is no table).
_BOUNDED = {**{t.pmk(p): bounds.POSITION for p in ("x", "y", "z", "minX", "maxX", "minY", "maxY", "minZ", "maxZ")},
            **{t.pmk(p): bounds.SIZE for p in ("dx", "dy", "dz", "width")},
            **{t.pmk(p): bounds.MASS for p in ("mass", "contentMass", "payload")},
            **{t.pmk(p): bounds.QUATERNION for p in ("qx", "qy", "qz", "qw")},
            **{t.pmk(p): bounds.OPENING for p in ("minAperture", "maxAperture")},
            **{t.pmk(p): bounds.RANGE for p in ("minRange", "maxRange")},
            t.pmk("maxPushForce"): bounds.FORCE, t.pmk("friction"): bounds.FRICTION, t.pmk("tagId"): bounds.TAG}
_ON, _HAS_VALUE = f"<{t.OWL}onProperty>", f"<{t.OWL}hasValue>"


def check_bounds(source: dict[str, list[Triple]]) -> None:
    """Every figure of pmk's vocabulary in the ontology files, stated (ex:mug pmk:mass 0.3) or
    a class's default (a restriction's owl:hasValue on pmk:mass), within its bound; else an
    OntologyError listing each, with file and subject."""
    problems = []
    for name, triples in source.items():
        restricted = {s: o for s, p, o in triples if p == _ON and o in _BOUNDED}
        owner = {o: s for s, p, o in triples if p in (t.SUBCLASS, f"<{t.OWL}equivalentClass>") and o in restricted}
        for s, p, o in triples:
            bound = _BOUNDED.get(p) or (_BOUNDED.get(restricted[s]) if p == _HAS_VALUE and s in restricted else None)
            if bound is None or not t.is_literal(o):
                continue
            try:
                why = bounds.check(t.number(o), bound)
            except ValueError:
                continue  # not a number: the reasoner's datatype checks say so
            if why:
                prop = restricted[s] if p == _HAS_VALUE else p
                subject = f"{t.local_name(owner[s]) if s in owner else 'a class'}'s default" if p == _HAS_VALUE else t.local_name(s)
                problems.append(f"{name}: {subject}, {t.local_name(prop)}: {why}")
    if problems:
        raise OntologyError("refused: " + ("1 value" if len(problems) == 1 else f"{len(problems)} values") +
                            " outside what pmk accepts, nothing was changed\n" + "\n".join(f"  - {p}" for p in problems),
                            hint="fix the values (the bounds: docs/scene-format.md)")


def closure_of(store: Backend | None, changed: list[onto.Source], progress: Progress | None,
               listing: list[dict[str, object]]) -> onto.Closure:
    """The OWL 2 RL closure of every source in ``listing``: kept from an earlier knowledge base
    with the same files (:mod:`pmk_cli.reasoning.cache`), else computed, then kept."""
    shas = {str(k["name"]): str(k["sha256"]) for k in listing}
    key = cache.key_of(list(shas.values()), onto.ENGINE_VERSION)
    kept = cache.load(key)
    if kept is not None and all(sha in kept["source"] for sha in shas.values()):
        source = {name: [tuple(tr) for tr in kept["source"][sha]] for name, sha in shas.items()}
        check_bounds({s.name: source[s.name] for s in changed if s.name in source})  # type: ignore[misc]
        return onto.Closure(source, [tuple(tr) for tr in kept["inferred"]], TBox.from_json(kept["tbox"]),  # type: ignore[misc]
                            list(kept["errors"]), float(kept["seconds"]), cached=True,
                            findings=list(kept.get("findings") or [finding(str(m)) for m in kept["errors"]]))
    triples: dict[str, list[Triple]] = defaultdict(list)
    if store:
        for s, p, o, src in store.graph_rows(G.ONTOLOGY):
            triples[src].append((s, p, o))
    for name in [s.name for s in changed]:
        triples.pop(name, None)
    parsed = onto.parse_all(changed)
    check_bounds(parsed)
    triples.update(parsed)
    closure = onto.materialise(dict(triples), progress)
    cache.save(key, cache.pack({shas[name]: got for name, got in closure.source.items() if name in shas},
                               closure.inferred, closure.tbox, closure.errors, closure.seconds, closure.findings))
    return closure


def write_ontology(store: Backend, closure: onto.Closure, listing: list[dict[str, object]]) -> None:
    tb = closure.tbox
    store.clear(G.ONTOLOGY)
    store.clear(G.CLOSURE)
    for name, triples in closure.source.items():
        store.insert((int(G.ONTOLOGY), s, p, o, name) for s, p, o in triples)
    source = {tr for triples in closure.source.values() for tr in triples}
    store.insert((int(G.CLOSURE), s, p, o, "") for s, p, o in _resolve_closure(tb, source, closure.inferred))
    store.set_meta("ontologies", listing)
    store.set_meta("tbox", tb.to_json())
    store.set_meta("engine_version", onto.ENGINE_VERSION)
    store.set_meta("single_valued", tb.single_valued)
    store.set_meta("ontology_errors", closure.errors)
    store.set_meta("ontology_findings", closure.findings)  # the same, with rules and nodes (`pmk kb check`)
    store.set_meta("ontology_seconds", round(closure.seconds, 3))
    store.delete_names([ONTOLOGY_SRC])
    classes = set(tb.classes)
    individuals = {s for s, p, o in source | set(closure.inferred) if p == t.TYPE and t.is_iri(s) and s not in classes}
    store.add_names((t.local_name(s), s, ONTOLOGY_SRC) for s in individuals)


def _resolve_closure(tb: TBox, source: set[Triple], inferred: list[Triple]) -> list[Triple]:
    """The closure with one value per single-valued property of each ontology individual."""
    own: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    entailed: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    types: dict[str, set[str]] = defaultdict(set)
    for s, p, o in source:
        if p in tb.single_set:
            own[s][p].add(o)
        elif p == t.TYPE:
            types[s].add(o)
    for s, p, o in inferred:
        if p in tb.single_set:
            entailed[s][p].add(o)
        elif p == t.TYPE:
            types[s].add(o)
    drop: set[Triple] = set()
    for s in entailed:
        winners, _ = resolve(tb, types[s], own.get(s, {}), entailed[s])
        for p, values in entailed[s].items():
            drop.update((s, p, v) for v in values if p in own.get(s, {}) or v != winners.get(p))
    return [tr for tr in inferred if tr not in drop]


def init_kb(path: str | None, ontology_files: Sequence[str] = (), progress: Progress | None = None,
            parents: bool = False, labs: Sequence[str] = ()) -> InitResult:
    """A new knowledge base: the metaontology, the labs (bundled names or paths; none given:
    $PMK_LAB, else none) and the ontology files."""
    target = backends.kb_path(path)
    if backends.exists(path):
        raise UsageError(f"{target} already exists", hint="add ontologies with `pmk assert --ontology FILE`, or choose another --kb")
    backends.prepare_new(target, parents)
    start = time.perf_counter()
    plan = plan_ontology(None, read_sources(ontology_files, labs or default_labs()))
    closure = closure_of(None, plan.changed, progress, plan.listing)
    listing = plan.listing
    with backends.create(target) as store:
        with store.transaction():
            write_ontology(store, closure, listing)
        count = store.count()
    return InitResult(str(target), [str(k["name"]) for k in listing], count, time.perf_counter() - start,
                      [{**f, "part": "ontology"} for f in closure.findings])
