"""Writing the knowledge base: ontologies, scene assertions, retractions.

Every write validates everything first, then changes the file in one SQLite transaction, so
bad input leaves the knowledge base byte for byte as it was. Reasoning happens here and only
here: the ontology's closure when its files change (owlrl, cached by content), the new
individuals' entailments on each assert (:mod:`individuals`), and the situation.
"""

from __future__ import annotations

import gc
import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.core import ontology as onto
from pmk_cli.core import scene as scenes
from pmk_cli.core import temporal
from pmk_cli.core import terms as t
from pmk_cli.core.classes import Classes, DetectorClasses
from pmk_cli.core.errors import InputError, NotFoundError, Problem, UsageError
from pmk_cli.core.geometry import compose
from pmk_cli.core.individuals import KBContext, reason
from pmk_cli.core.perceive import Interpreter, Options
from pmk_cli.core.resolve import resolve
from pmk_cli.core.situation import boxes, frame_pose, store_situation
from pmk_cli.core.store import SITUATION_SRC, G, KBAppeared, Store, kb_path
from pmk_cli.core.tbox import TBox
from pmk_cli.core.view import HAS_POSE, HAS_SIZE, View

Progress = Callable[[str], None]
Triple = tuple[str, str, str]
ONTOLOGY_SRC = "#ontology"
MASS, FILLED = t.pmk("mass"), t.pmk("filled")
REASONERS = ("incremental", "owlrl")


@dataclass
class AssertResult:
    asserted: list[str]
    kb: str
    facts: int = 0
    warnings: list[str] = field(default_factory=list)
    perception: dict[str, object] | None = None  # messages read, detections, skipped: for ROS input


@dataclass
class RetractResult:
    retracted: list[str]
    kb: str


@dataclass
class InitResult:
    kb: str
    ontologies: list[str]
    triples: int
    seconds: float


# ==========================================================================================
# ontology
# ==========================================================================================
def _plan_ontology(store: Store | None, files: Sequence[str]) -> tuple[list[onto.Source], list[dict[str, object]]]:
    """The ontology sources to (re)load and the knowledge base's new list of sources; no
    sources when nothing changed."""
    known = list(store.meta("ontologies", [])) if store else []
    # The bundled files too: a newer pmk with a changed ontology re-closes it on the next write.
    incoming = onto.bundled_sources() + [onto.read_source(f) for f in files]
    changed = [s for s in incoming if not any(k["name"] == s.name and k["sha256"] == s.sha256 for k in known)]
    if not changed:
        return [], known
    names = {s.name for s in changed}
    listing = [k for k in known if k["name"] not in names]
    listing += [{"name": s.name, "sha256": s.sha256, "bundled": s.bundled} for s in changed]
    return changed, listing


def _closure(store: Store | None, changed: list[onto.Source], progress: Progress | None) -> onto.Closure:
    triples: dict[str, list[Triple]] = defaultdict(list)
    if store:
        for s, p, o, src in store.graph_rows(G.ONTOLOGY):
            triples[src].append((s, p, o))
    for name in [s.name for s in changed]:
        triples.pop(name, None)
    triples.update(onto.parse_all(changed))
    return onto.materialise(dict(triples), progress)


def _write_ontology(store: Store, closure: onto.Closure, listing: list[dict[str, object]]) -> None:
    tb = closure.tbox
    store.clear(G.ONTOLOGY)
    store.clear(G.CLOSURE)
    for name, triples in closure.source.items():
        store.insert((int(G.ONTOLOGY), s, p, o, name) for s, p, o in triples)
    source = {tr for triples in closure.source.values() for tr in triples}
    store.insert((int(G.CLOSURE), s, p, o, "") for s, p, o in _resolve_closure(tb, source, closure.inferred))
    store.set_meta("ontologies", listing)
    store.set_meta("tbox", tb.to_json())
    store.set_meta("single_valued", tb.single_valued)
    store.set_meta("ontology_errors", closure.errors)
    store.set_meta("ontology_seconds", round(closure.seconds, 3))
    store.delete_names(ONTOLOGY_SRC)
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


def load_tbox(store: Store) -> TBox:
    return TBox.from_json(store.meta("tbox"))  # type: ignore[arg-type]


def init_kb(path: str | None, ontology_files: Sequence[str] = (), progress: Progress | None = None) -> InitResult:
    target = kb_path(path)
    if target.exists():
        raise UsageError(f"{target} already exists", hint="add ontologies with `pmk assert --ontology FILE`, or choose another --kb")
    start = time.perf_counter()
    changed, listing = _plan_ontology(None, ontology_files)
    closure = _closure(None, changed, progress)
    with Store.create(target) as store:
        with store.transaction():
            _write_ontology(store, closure, listing)
        count = store.count()
    return InitResult(str(target), [str(k["name"]) for k in listing], count, time.perf_counter() - start)


# ==========================================================================================
# scenes
# ==========================================================================================
def _kind(tb: TBox, types: set[str]) -> str | None:
    """The PMK branch an individual belongs to, or None for the WSubject branch."""
    if t.pmk("WSubject") in types:
        return None
    for root in ("Actor", "Sensor", "Workspace", "Action", "Feature", "ContextReasoning"):
        if t.pmk(root) in types:
            return f"{'an' if root[0] in 'AEIOU' else 'a'} {root}"
    return "something outside the WSubject branch"


def _default_size(tb: TBox, types: Iterable[str]) -> bool:
    return any(tb.has_value.get(r, [None])[0] == HAS_SIZE for c in types for r in tb.superclasses(c))


def _object_triples(x: str, obj: scenes.SceneObject, cls: str | None, stamp: float | None,
                    pose) -> list[Triple]:
    lid = t.local_name(x)
    position, orientation = obj.position, obj.orientation
    if pose:
        position, orientation = compose(pose, (position, orientation))
    pose_node, size_node = t.kb(f"{lid}.pose"), t.kb(f"{lid}.size")
    out: list[Triple] = []
    if cls:
        out.append((x, t.TYPE, cls))
    out += [(x, HAS_POSE, pose_node), (pose_node, t.TYPE, t.pmk("Pose"))]
    out += [(pose_node, t.pmk(k), t.double(v)) for k, v in zip(("x", "y", "z"), position)]
    out += [(pose_node, t.pmk(k), t.double(v)) for k, v in zip(("qx", "qy", "qz", "qw"), orientation)]
    if obj.size:
        out += [(x, HAS_SIZE, size_node), (size_node, t.TYPE, t.pmk("Size"))]
        out += [(size_node, t.pmk(k), t.double(v)) for k, v in zip(("dx", "dy", "dz"), obj.size)]
    if obj.mass is not None:
        out.append((x, MASS, t.double(obj.mass)))
    if obj.filled is not None:
        out.append((x, FILLED, t.boolean(obj.filled)))
    if obj.tag is not None:
        out.append((x, t.pmk("tagId"), t.integer(obj.tag)))
    if stamp is not None:
        out.append((x, t.pmk("stamp"), t.double(stamp)))
    src = obj.source
    if src:  # provenance, on the pose it is about
        if src.sensor:
            out.append((pose_node, t.pmk("observedBy"), src.sensor))
        if src.process:
            out.append((pose_node, t.pmk("observedWith"), src.process))
        if src.stamp is not None:
            out.append((pose_node, t.pmk("stamp"), t.double(src.stamp)))
        out.append((pose_node, t.pmk("origin"), t.string(src.origin)))
    return out


def _plan_scene(view: View, tb: TBox, sc: scenes.Scene, problems: list[Problem]) -> dict[str, list[Triple]]:
    classes = Classes(tb)
    plan: dict[str, list[Triple]] = {}
    pose = frame_pose(view, sc.frame)
    if pose is False:
        problems.append(Problem(sc.file, "", "frame", f"unknown frame '{sc.frame}': the knowledge base knows no pose for it; "
                                "use 'world' or the id of a sensor or object with a pose"))
        return plan
    names = view.store.lookup_many([obj.id for obj in sc.objects])  # one query per 500, not one per object
    sized: dict[frozenset[str], bool] = {}  # types -> a class of them gives a default size
    for obj in sc.objects:
        where = f"object '{obj.id}'"
        known = names.get(obj.id, [])
        x = known[0] if known else t.kb(obj.id)
        old_types = view.types(x) if known else set()
        if known:
            kind = _kind(tb, old_types)
            if kind:
                problems.append(Problem(sc.file, where, "id", f"'{obj.id}' already names {kind} "
                                        f"({', '.join(sorted(t.local_name(c) for c in view.asserted_types(x)))}); choose another id"))
                continue
        cls = None
        if obj.cls:
            cls, why = classes.find(obj.cls)
            if why:
                problems.append(Problem(sc.file, where, "class", why))
                continue
            assert cls is not None
            if t.pmk("WSubject") not in tb.superclasses(cls):
                problems.append(Problem(sc.file, where, "class", f"'{obj.cls}' is not in the WSubject branch "
                                        "(artifacts, their components, collections): robots, sensors and regions are ontology knowledge, not scene objects"))
                continue
        elif not known:
            problems.append(Problem(sc.file, where, "class", f"missing, and '{obj.id}' is not known to the knowledge base; say what it is"))
            continue
        else:
            previous = [o for g, o in view.rows(x, t.TYPE) if g == G.ASSERTED]
            cls = previous[0] if previous else None
        if obj.size is None:
            types = frozenset(({cls} if cls else set()) | old_types)
            has_own = bool(known) and any(g == G.ONTOLOGY for g, _ in view.store.objects(x, HAS_SIZE))
            if types not in sized:
                sized[types] = _default_size(tb, types)
            if not has_own and not sized[types]:
                problems.append(Problem(sc.file, where, "size", f"missing, and class '{t.local_name(cls) if cls else '?'}' has no default size; "
                                        "give size: [x, y, z] in metres"))
                continue
        plan[x] = _object_triples(x, obj, cls, sc.stamp, pose or None)
    return plan


KEEP = object()  # keep the knowledge base's situation settings as they are


def _update_situation(store: Store, tb: TBox, changed: set[str] | None = None, max_distance: object = KEEP) -> int:
    """``changed``: the individuals whose boxes may differ (None: the ontology changed, all may).
    ``max_distance`` (metres, or None for no limit) changes the KB's setting for the stored
    situation; it stays for later writes."""
    settings = dict(store.meta("settings", {}) or {})  # type: ignore[call-overload]
    if max_distance is not KEEP and max_distance != settings.get("max_distance"):
        settings["max_distance"] = max_distance
        store.set_meta("settings", settings)
        changed = None  # every pair may be in or out now
    return store_situation(store, tb, KBContext(store, {SITUATION_SRC}, tb), changed=changed,
                           max_distance=settings.get("max_distance"))


def assert_files(path: str | None, files: Sequence[str], ontology_files: Sequence[str] = (),
                 max_bytes: int = scenes.DEFAULT_MAX_BYTES, progress: Progress | None = None,
                 engine: str = "incremental", fmt: str = "auto", topics: Sequence[str] = (),
                 perception: Options | None = None, max_distance: object = KEEP) -> AssertResult:
    """Assert scene files, ROS echo dumps and bags (see :mod:`inputs`)."""
    from pmk_cli.core import inputs

    if engine not in REASONERS:
        raise UsageError(f"unknown reasoner '{engine}'; choose one of {', '.join(REASONERS)}")
    read = inputs.read(list(files), fmt, list(topics) or None, max_bytes)
    if progress and sum(len(m) for _, m in read.messages) > 1000:
        progress(f"interpreting {sum(len(m) for _, m in read.messages)} messages...")
    return assert_data(path, read.scenes, ontology_files, progress, engine, read.messages, perception or Options(), max_distance)


def assert_data(path: str | None, sources: Sequence[tuple[str, bytes]], ontology_files: Sequence[str] = (),
                progress: Progress | None = None, engine: str = "incremental",
                messages: Sequence[tuple[str, list]] = (), perception: Options | None = None,
                max_distance: object = KEEP) -> AssertResult:
    """Assert scene documents given as (name, YAML or JSON bytes), and perceived messages."""
    with _collector_paused():
        return _assert_data(path, sources, ontology_files, progress, engine, messages, perception, max_distance)


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cycle collector off for the duration: an assert allocates hundreds of thousands
    of tuples and none of them cyclic, and the collector's passes over them were 10% of a
    1,000-object assert (measured: median 540 -> 480 ms). Back on afterwards, for `pmk serve`."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _assert_data(path: str | None, sources: Sequence[tuple[str, bytes]], ontology_files: Sequence[str],
                 progress: Progress | None, engine: str, messages: Sequence[tuple[str, list]],
                 perception: Options | None, max_distance: object) -> AssertResult:
    problems: list[Problem] = []
    parsed: list[scenes.Scene] = []
    for name, data in sources:
        try:
            parsed.append(scenes.parse_scene(name, data))
        except InputError as exc:
            problems.extend(exc.problems)
    if problems:
        raise InputError(problems, hint="fix the listed fields; see the scene format in the README")
    if max_distance is not KEEP and max_distance is not None and not (0 <= max_distance < float("inf")):  # type: ignore[operator]
        raise UsageError(f"--max-distance must be a finite number >= 0 or 'none', got {max_distance}")
    job = _Job(parsed, list(messages), perception or Options(), ontology_files, progress, engine, max_distance)
    target = kb_path(path)
    if not target.exists():
        try:
            with Store.create(target) as store:
                return _assert_into(store, job, creating=True, target=target)
        except KBAppeared:  # two first asserts at once: this one goes into what the other made
            pass
    store = Store.open_write(target)
    try:
        return _assert_into(store, job, creating=False)
    finally:
        store.close()


@dataclass
class _Job:
    scenes: list[scenes.Scene]
    messages: list[tuple[str, list]]  # (name, [ros.messages.Message]): interpreted once the ontology is loaded
    perception: Options
    ontology_files: Sequence[str]
    progress: Progress | None
    engine: str
    max_distance: object = KEEP


def _perceive(view: View, tb: TBox, job: _Job, problems: list[Problem], warnings: list[str]):
    """The messages as scenes, with the timeline of what moved, and the perception report."""
    timeline, reports = [], []
    perceived: list[scenes.Scene] = []
    view = View(view.store, cache=True)  # nothing is written while messages are interpreted
    interpreter = Interpreter(view, DetectorClasses(view, tb), job.perception)
    for name, messages in job.messages:
        seen = interpreter.read(messages, name, problems)
        if seen.scene:
            perceived.append(seen.scene)
        timeline.extend(seen.timeline)
        reports.append(seen.report)
        for skip in seen.report.skipped:
            warnings.append(f"{skip['source']}: message {skip['message']}, {skip['field']}: {skip['reason']}; not asserted")
        if seen.report.low_score:
            warnings.append(f"{name}: {seen.report.low_score} detections under --min-score {job.perception.min_score} skipped")
    merged = {"messages": sum(r.messages for r in reports), "detections": sum(r.detections for r in reports),
              "asserted": sum(r.asserted for r in reports), "low_score": sum(r.low_score for r in reports),
              "skipped": [s for r in reports for s in r.skipped]}
    return timeline, merged, perceived


def _assert_into(store: Store, job: _Job, creating: bool, target: Path | None = None) -> AssertResult:
    changed, listing = _plan_ontology(None if creating else store, job.ontology_files)
    closure = _closure(None if creating else store, changed, job.progress) if changed else None
    warnings: list[str] = []
    perception = None
    with store.transaction():
        if closure:
            _write_ontology(store, closure, listing)
        tb = load_tbox(store)
        view = View(store)
        problems: list[Problem] = []
        timeline: list = []
        all_scenes = list(job.scenes)  # the job may be retried: it is not changed
        if job.messages:
            timeline, perception, perceived = _perceive(view, tb, job, problems, warnings)
            all_scenes += perceived
        plan: dict[str, list[Triple]] = {}
        for sc in all_scenes:
            plan.update(_plan_scene(view, tb, sc, problems))
        if problems:
            raise InputError(problems, hint="fix the listed fields; nothing was written")
        if closure and not creating:  # the TBox changed: re-reason what was asserted before
            for src in store.sources(G.ASSERTED):
                for iri in store.lookup(src):
                    if iri not in plan:
                        plan[iri] = [(s, p, o) for g, s, p, o in store.rows_for_subjects([iri, t.kb(f"{src}.pose"), t.kb(f"{src}.size")])
                                     if g == G.ASSERTED]
        stamped = [sc for sc in job.scenes if sc.stamp is not None]  # the perceived ones are in the timeline
        before_iris: dict[str, str] = {}
        before = boxes(store, before_iris) if timeline or stamped else []
        sources = sorted({t.local_name(x) for x in plan})
        store.delete_src(G.ASSERTED, sources)
        store.delete_src(G.INFERRED, sources)
        if job.progress and len(plan) > 200:
            job.progress(f"reasoning over {len(plan)} individuals ({job.engine})...")
        rows = reason(store, tb, plan, job.engine, warnings)
        if job.progress and len(plan) > 200:
            job.progress(f"writing {len(rows) + sum(len(v) for v in plan.values())} rows, then the situation...")
        store.insert((int(G.ASSERTED), s, p, o, src) for x, triples in plan.items() for src in (t.local_name(x),) for s, p, o in triples)
        store.delete_names_of(sources)
        store.add_names([(t.local_name(x), x, t.local_name(x)) for x in plan])
        store.insert(rows)
        facts = _update_situation(store, tb, None if closure else set(plan), job.max_distance)
        if timeline or stamped:
            warnings.extend(_record_episodes(store, plan, stamped, timeline, before, before_iris))
    kb_file = str(target if target else store.path)
    named = {o.id for sc in all_scenes for o in sc.objects}
    asserted = sorted({t.local_name(x) for x in plan} & named)
    return AssertResult(asserted, kb_file, facts, warnings, perception)


def _record_episodes(store: Store, plan: dict[str, list[Triple]], stamped: list[scenes.Scene], timeline: list,
                     before: list, before_iris: dict[str, str]) -> list[str]:
    """Advance the episodes by this assertion's stamped steps: the perceived timeline, and each
    stamped scene file with its objects where they are now."""
    iris = dict(before_iris)
    after = boxes(store, iris)
    by_name = {b.id: b for b in after}
    steps = list(timeline)
    for sc in stamped:
        in_scene = {o.id for o in sc.objects}
        boxes_now = [by_name[t.local_name(x)] for x in plan if t.local_name(x) in in_scene and t.local_name(x) in by_name]
        steps.append((sc.stamp, {iris[b.id]: (b.center, b.orientation) for b in boxes_now}))
    return temporal.record(store, before, after, iris, steps)


def retract(path: str | None, ids: Sequence[str]) -> RetractResult:
    target = kb_path(path)
    store = Store.open_write(target)
    try:
        asserted = set(store.sources(G.ASSERTED))
        missing = [i for i in ids if i not in asserted]
        if missing:
            raise NotFoundError(f"not asserted: {', '.join(missing)}",
                                hint="only individuals asserted by a scene can be retracted; ontology knowledge stays")
        with store.transaction():
            gone = {iri for i in ids for iri in store.lookup(i)}
            store.delete_src(G.ASSERTED, list(ids))
            store.delete_src(G.INFERRED, list(ids))
            for i in ids:
                store.delete_names(i)
            _update_situation(store, load_tbox(store), gone)
    finally:
        store.close()
    return RetractResult(sorted(set(ids)), str(target))
