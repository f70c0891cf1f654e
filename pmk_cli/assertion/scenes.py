"""`pmk assert`: what perception saw (scene files, ROS dumps and bags) into the knowledge base.

Every write validates everything first, then changes the knowledge base in one transaction, so
bad input leaves it byte for byte as it was. The steps, in order: read the input
(:mod:`pmk_cli.perception.inputs`), load changed ontologies (:mod:`ontologies`), interpret
detections, plan each individual's triples, reason over them
(:mod:`pmk_cli.reasoning.individuals`), store, update the situation and the episodes.
"""

from __future__ import annotations

import gc
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.assertion.closure import close, refusal
from pmk_cli.assertion.doubts import doubts
from pmk_cli.assertion.ontologies import closure_of, default_labs, plan_ontology, read_sources, unknown_terms, write_ontology
from pmk_cli.bounds import POSITION, check
from pmk_cli.errors import InputError, Problem, UsageError
from pmk_cli.lab.files import bundled_classes
from pmk_cli.perception import scene as scenes
from pmk_cli.perception.detections import Interpreter, Options
from pmk_cli.reasoning.classes import Classes, DetectorClasses
from pmk_cli.reasoning.ontology import Source
from pmk_cli.reasoning.rules import Inconsistency
from pmk_cli.reasoning.tbox import TBox, load_tbox
from pmk_cli.results import Progress, Step
from pmk_cli.situation import temporal
from pmk_cli.situation.geometry import compose
from pmk_cli.situation.layout import boxes, frame_pose
from pmk_cli.situation.stored import KEEP
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.integrity import inconsistencies
from pmk_cli.storage.protocol import Backend, G, KBAppeared
from pmk_cli.storage.reader import ASSERTED_IN, HAS_POSE, HAS_SIZE, Reader

Triple = tuple[str, str, str]
MASS, FILLED = t.pmk("mass"), t.pmk("filled")
REASONERS = ("incremental", "owlrl")


@dataclass
class AssertResult:
    asserted: list[str]
    kb: str
    facts: int = 0
    warnings: list[str] = field(default_factory=list)
    perception: dict[str, object] | None = None  # messages read, detections, skipped: for ROS input
    created: bool = False  # this write made the knowledge base
    # the KB's inconsistencies after the write (storage.integrity): {"rule", "message", "nodes", "part"}
    inconsistencies: list[dict[str, object]] = field(default_factory=list)


# pmk's branches besides WSubject (the metaontology's top classes, docs/ontology.md), as a
# refusal names them: a scene object may not be one of these, whatever else it is
OTHER_KINDS = {"Actor": "a robot or a part of one", "Sensor": "a sensor", "Workspace": "a region",
               "Action": "a task or an action", "Feature": "a feature (a quantity or an attribute)",
               "ContextReasoning": "a context of the situation"}


def _kind(tb: TBox, types: frozenset[str] | set[str]) -> tuple[str, list[str]] | None:
    """What keeps an individual out of a scene: the kind of pmk knowledge it is and its most
    specific classes of that kind ("a sensor", [Camera]); None for a WSubject, and for one only
    a user's classes type, of no pmk branch (ex:Gadget, or a type through a domain or range):
    a scene may make that a physical object (a class disjoint with the scene's is an
    inconsistency then, reported as any other)."""
    if t.pmk("WSubject") in types:
        return None
    for root, phrase in OTHER_KINDS.items():
        if t.pmk(root) in types:
            under = {c for c in types if t.is_iri(c) and t.pmk(root) in tb.superclasses(c)}
            specific = sorted(c for c in under if not any(d != c and c in tb.superclasses(d) for d in under))
            return phrase, [t.local_name(c) for c in specific]
    return None


def _default_size(tb: TBox, types: Iterable[str]) -> bool:
    return any(tb.has_value.get(r, [None])[0] == HAS_SIZE for c in types for r in tb.superclasses(c))


def scene_origin(file: str) -> str:
    """What pmk:assertedIn records of a scene file: its absolute path (`pmk why` reads the lines
    there, from any directory), or the name it was given (standard input, a server request)."""
    path = Path(file)
    return str(path.resolve()) if file not in ("-", "<stdin>") and path.is_file() else file


def _object_triples(x: str, obj: scenes.SceneObject, cls: str | None, stamp: float | None,
                    pose, file: str | None = None) -> list[Triple]:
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
    if obj.covariance is not None:  # uncertainty.md: kept in the world frame, as the pose is
        from pmk_cli.situation.uncertain import COVARIANCE, encode, rotated

        cov = rotated(obj.covariance, pose[1]) if pose else obj.covariance
        out.append((pose_node, COVARIANCE, t.string(encode(cov))))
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
    elif file:  # which file and entry said it: `pmk why` finds the lines there
        out.append((x, ASSERTED_IN, t.string(f"{file}#{obj.index}")))
    return out


def _plan_scene(view: Reader, tb: TBox, sc: scenes.Scene, problems: list[Problem]) -> dict[str, list[Triple]]:
    classes = Classes(tb)
    plan: dict[str, list[Triple]] = {}
    pose = frame_pose(view, sc.frame)
    if pose is False:
        problems.append(Problem(sc.file, "", "frame", f"unknown frame '{sc.frame}': the knowledge base knows no pose for it; "
                                "use 'world' or the id of a sensor or object with a pose"))
        return plan
    names = view.store.lookup_many([obj.id for obj in sc.objects])  # one query per 500, not one per object
    origin = scene_origin(sc.file)
    # what the knowledge base says of the known ones, read at once (a re-asserted 10,000-object
    # scene: two queries per 500 objects, not three per object)
    known_iris = [found[0] for found in names.values() if found]
    type_rows = view.store.objects_many(known_iris, t.TYPE)
    size_rows = view.store.objects_many(known_iris, HAS_SIZE)
    closed: dict[frozenset[str], frozenset[str]] = {}  # stored types -> with their superclasses (Reader.types)
    sized: dict[frozenset[str], bool] = {}  # types -> a class of them gives a default size
    for obj in sc.objects:
        where = f"object '{obj.id}'"
        known = names.get(obj.id, [])
        x = known[0] if known else t.kb(obj.id)
        direct = frozenset(o for _g, o in type_rows.get(x, ()))
        if direct not in closed:
            closed[direct] = frozenset(direct | view.store.supers(direct)) if direct else direct
        old_types = closed[direct] if known else frozenset()
        if known:
            kind = _kind(tb, old_types)
            if kind:
                problems.append(Problem(sc.file, where, "id", f"'{obj.id}' already names {kind[0]} ({', '.join(kind[1])}), "
                                        "which is ontology knowledge, not a scene object; choose another id"))
                continue
        cls = None
        if obj.cls:
            cls, why = classes.find(obj.cls)
            if why and obj.cls in bundled_classes():
                lab = bundled_classes()[obj.cls]
                why += (f"; the bundled lab {lab} defines it: add `lab: {lab}` to the scene (or pmk assert --lab {lab}, "
                        f"or PMK_LAB={lab} for new knowledge bases)")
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
        elif t.pmk("WSubject") not in old_types:  # known only as a user's class makes it (ex:Gadget)
            named = sorted(t.local_name(c) for c in view.asserted_types(x)) or sorted(
                t.local_name(c) for c in old_types if t.is_iri(c) and c != t.THING)
            problems.append(Problem(sc.file, where, "class", f"missing, and '{obj.id}' is known to the knowledge base as "
                                    f"{', '.join(named) or 'an individual of no class'}, not as an object of the WSubject branch; "
                                    "say what it is (class: Cup, say)"))
            continue
        else:
            previous = [o for g, o in type_rows.get(x, ()) if g == G.ASSERTED]
            cls = previous[0] if previous else None
        if obj.size is None:
            types = frozenset(({cls} if cls else set()) | old_types)
            has_own = bool(known) and any(g == G.ONTOLOGY for g, _ in size_rows.get(x, ()))
            if types not in sized:
                sized[types] = _default_size(tb, types)
            if not has_own and not sized[types]:
                problems.append(Problem(sc.file, where, "size", f"missing, and class '{t.local_name(cls) if cls else '?'}' has no default size; "
                                        "give size: [x, y, z] in metres"))
                continue
        world = compose(pose, (obj.position, obj.orientation))[0] if pose else obj.position
        far = next((why for why in (check(v, POSITION) for v in world) if why), None)
        if far:  # a detection far from its sensor, or a scene in a frame far from the world's origin
            problems.append(Problem(sc.file, where, "pose.position", f"in the world frame, {far}"))
            continue
        plan[x] = _object_triples(x, obj, cls, sc.stamp, pose or None, origin)
    return plan


SHOWN_DOUBTS = 5  # warnings about likely mistakes shown one by one; the rest are counted


def told_doubts(doubtful: list[Problem]) -> list[str]:
    """Likely mistakes as warnings: the first few each on a line, then how many more."""
    out = [f"{d}; --refuse-doubtful makes this an error" if k == 0 else str(d) for k, d in enumerate(doubtful[:SHOWN_DOUBTS])]
    if len(doubtful) > SHOWN_DOUBTS:
        out.append(f"and {len(doubtful) - SHOWN_DOUBTS} more likely mistakes of the same kinds (--refuse-doubtful lists them all)")
    return out


SCENE_HINT = "fix the listed fields; nothing was written (the scene format is docs/scene-format.md in pmk's repository)"
BIG_INPUT = 1 << 18  # bytes of scene input worth a progress display (about 2,500 objects as JSON)
BIG_PLAN = 200  # individuals


def assert_files(path: str | None, files: Sequence[str], ontology_files: Sequence[str] = (),
                 max_bytes: int = scenes.DEFAULT_MAX_BYTES, progress: Progress | None = None,
                 engine: str = "incremental", fmt: str = "auto", topics: Sequence[str] = (),
                 perception: Options | None = None, max_distance: object = KEEP,
                 refuse_inconsistent: bool = False, parents: bool = False, labs: Sequence[str] = (),
                 refuse_doubtful: bool = False) -> AssertResult:
    """Assert scene files, ROS echo dumps and bags (see :mod:`inputs`); ``parents``: create the
    missing directories of a new file KB (else they are refused, :func:`backends.prepare_new`)."""
    from pmk_cli.perception import inputs

    if engine not in REASONERS:
        raise UsageError(f"unknown reasoner '{engine}'; choose one of {', '.join(REASONERS)}")
    backends.prepare_new(path, parents)
    read = inputs.read(list(files), fmt, list(topics) or None, max_bytes)
    if progress and sum(len(m) for _, m in read.messages) > 1000:
        progress(f"interpreting {sum(len(m) for _, m in read.messages)} messages...")
    return assert_data(path, read.scenes, ontology_files, progress, engine, read.messages, perception or Options(), max_distance,
                       refuse_inconsistent, labs=labs, refuse_doubtful=refuse_doubtful)


def assert_data(path: str | None, sources: Sequence[tuple[str, bytes]], ontology_files: Sequence[str] = (),
                progress: Progress | None = None, engine: str = "incremental",
                messages: Sequence[tuple[str, list]] = (), perception: Options | None = None,
                max_distance: object = KEEP, refuse_inconsistent: bool = False, parents: bool = False,
                labs: Sequence[str] = (), refuse_doubtful: bool = False) -> AssertResult:
    """Assert scene documents given as (name, YAML or JSON bytes), and perceived messages;
    ``labs`` (bundled names or paths) and the scenes' own `lab:` join the knowledge base."""
    backends.prepare_new(path, parents)
    with _collector_paused():
        return _assert_data(path, sources, ontology_files, progress, engine, messages, perception, max_distance, refuse_inconsistent,
                            labs, refuse_doubtful)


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
                 perception: Options | None, max_distance: object, refuse_inconsistent: bool = False,
                 labs: Sequence[str] = (), refuse_doubtful: bool = False) -> AssertResult:
    problems: list[Problem] = []
    parsed: list[scenes.Scene] = []
    size = sum(len(data) for _, data in sources)
    if progress and size > BIG_INPUT:
        progress(Step("parsing", 1, 4, len(sources), "files" if len(sources) != 1 else "file"))
    for name, data in sources:
        sc = scenes.parse_scene(name, data, problems)
        if sc is not None:
            parsed.append(sc)
    if problems and not any(sc.objects for sc in parsed):  # nothing the knowledge base could add to
        raise InputError(problems, hint=SCENE_HINT)
    if max_distance is not KEEP and max_distance is not None and not (0 <= max_distance < float("inf")):  # type: ignore[operator]
        raise UsageError(f"--max-distance must be a finite number >= 0 or 'none', got {max_distance}")
    given = read_sources(ontology_files, labs)
    for sc in parsed:  # a scene's lab, relative to the scene file
        if sc.lab and not any(s.name == sc.lab for s in given):
            where = Path(sc.file).parent if sc.file not in ("<stdin>", "-", "<request>") else None
            given += [s for s in read_sources(labs=[sc.lab], base=where) if s.name not in {g.name for g in given}]
    job = _Job(parsed, list(messages), perception or Options(), given, progress, engine, max_distance, refuse_inconsistent, problems,
               refuse_doubtful)
    target = kb_path(path)

    def attempt() -> AssertResult:
        if not backends.exists(target):
            try:
                with backends.create(target) as store:
                    return _assert_into(store, job, creating=True, target=target)
            except KBAppeared:  # two first asserts at once: this one goes into what the other made
                pass
        store = backends.open_write(target)
        try:
            return _assert_into(store, job, creating=False)
        finally:
            store.close()

    return backends.retrying(attempt)


@dataclass
class _Job:
    scenes: list[scenes.Scene]
    messages: list[tuple[str, list]]  # (name, [ros.messages.Message]): interpreted once the ontology is loaded
    perception: Options
    given: list[Source]  # ontology files and labs this write brings
    progress: Progress | None
    engine: str
    max_distance: object = KEEP
    refuse_inconsistent: bool = False
    problems: list[Problem] = field(default_factory=list)  # the scene files' own, told with the KB's (one refusal)
    refuse_doubtful: bool = False  # likely mistakes (assertion.doubts) are problems, not warnings


def _perceive(view: Reader, tb: TBox, job: _Job, problems: list[Problem], warnings: list[str]):
    """The messages as scenes, with the timeline of what moved, and the perception report."""
    timeline, reports = [], []
    perceived: list[scenes.Scene] = []
    view = Reader(view.store, cache=True)  # nothing is written while messages are interpreted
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


def _assert_into(store: Backend, job: _Job, creating: bool, target: object = None) -> AssertResult:
    given = list(job.given)
    if creating and not any(s.kind == "lab" for s in given):  # nothing named a lab: $PMK_LAB's, if any
        given += read_sources(labs=default_labs())
    plan = plan_ontology(None if creating else store, given)
    changed, listing = plan.changed, plan.listing
    closure = closure_of(None if creating else store, changed, job.progress, listing) if changed else None
    warnings: list[str] = list(plan.warnings)
    if closure:
        warnings += unknown_terms(closure.source, {s.name for s in changed if s.kind == "ontology" and not s.bundled})
        # the ontology's own inconsistencies, told by the write that loads it (the scenes' are told by the reasoner)
        warnings += [f"the ontology is inconsistent: {f['message']}" for f in closure.findings]
    perception = None
    with store.transaction():
        if closure:
            write_ontology(store, closure, listing)
        tb = load_tbox(store)
        view = Reader(store)
        problems: list[Problem] = list(job.problems)
        timeline: list = []
        all_scenes = list(job.scenes)  # the job may be retried: it is not changed
        if job.messages:
            timeline, perception, perceived = _perceive(view, tb, job, problems, warnings)
            all_scenes += perceived
        plan: dict[str, list[Triple]] = {}
        for sc in all_scenes:
            plan.update(_plan_scene(view, tb, sc, problems))
        if problems:
            for sc in reversed(job.scenes):  # each file's problems in its order: a class typo where the object is
                problems = sc.in_order(problems)
            raise InputError(problems, hint=SCENE_HINT if job.problems else "fix the listed fields; nothing was written")
        if closure and not creating:  # the TBox changed: re-reason what was asserted before
            for src in store.sources(G.ASSERTED):
                for iri in store.lookup(src):
                    if iri not in plan:
                        plan[iri] = [(s, p, o) for g, s, p, o in store.rows_for_subjects([iri, t.kb(f"{src}.pose"), t.kb(f"{src}.size")])
                                     if g == G.ASSERTED]
        stamped = [sc for sc in job.scenes if sc.stamp is not None]  # the perceived ones are in the timeline
        before_iris: dict[str, str] = {}
        before = boxes(store, before_iris) if timeline or stamped else []
        scene_plan = plan
        if not closure and not creating and job.engine == (store.meta("reasoning", {}) or {}).get("engine"):  # type: ignore[union-attr]
            plan = _changed_only(store, plan)
        shown = job.progress if job.progress and len(plan) > BIG_PLAN else None
        errors: list[Inconsistency] = []
        if plan or not _settings_kept(store, job.max_distance):
            sources = sorted({t.local_name(x) for x in plan})
            store.delete_src(G.ASSERTED, sources)
            store.delete_src(G.INFERRED, sources)
            store.insert([(int(G.ASSERTED), s, p, o, src) for x, triples in plan.items() for src in (t.local_name(x),) for s, p, o in triples])
            store.delete_names(sources)
            store.add_names([(t.local_name(x), x, t.local_name(x)) for x in plan])
            if shown:
                shown(Step("reasoning", 2, 4, len(plan), "individuals"))
            facts = close(store, tb, plan, job.engine, warnings, None if closure else set(plan), job.max_distance,
                          (lambda n: shown(Step("situation", 3, 4, n, "objects"))) if shown else None, errors)
        else:  # the scene says what the knowledge base holds already: its closure and situation stand
            facts = int((store.meta("situation", {}) or {}).get("facts", 0))  # type: ignore[union-attr]
        iri_of = {t.local_name(x): x for x in plan}  # what this write changed: an unchanged re-assert is not doubted again
        order = {(sc.file, f"object '{o.id}'"): k for sc in all_scenes for k, o in enumerate(sc.objects)}
        doubtful = sorted([d for sc in all_scenes for d in sc.doubts] + doubts(store, {
            iri_of[o.id]: (sc.file, o.id) for sc in all_scenes for o in sc.objects if o.id in iri_of}),
            key=lambda d: order.get((d.file, d.where), -1))  # each file's in its order (sorted is stable)
        if doubtful and job.refuse_doubtful:  # raised inside the transaction: nothing of the write stays
            raise InputError(doubtful, hint="fix them, or assert without --refuse-doubtful to take the scene as it is")
        warnings += told_doubts(doubtful)
        found = inconsistencies(store)  # the KB's after this write: the ontology's and every asserted individual's
        if found and job.refuse_inconsistent:  # raised inside the transaction: nothing of the write stays
            raise refusal(found)
        told = {e.message for e in errors} | ({str(f["message"]) for f in closure.findings} if closure else set())
        earlier = [f for f in found if f["message"] not in told]
        if earlier:  # not this write's doing, and not to be forgotten
            warnings.append(f"the knowledge base holds {len(earlier)} more inconsistenc{'ies' if len(earlier) != 1 else 'y'} "
                            f"found by earlier writes ({earlier[0]['message']}{', ...' if len(earlier) > 1 else ''}); "
                            "`pmk kb check` lists them")
        if timeline or stamped:
            warnings.extend(_record_episodes(store, scene_plan, stamped, timeline, before, before_iris))
        if shown:
            shown(Step("writing", 4, 4, facts, "spatial facts"))
    kb_file = str(target if target else store.path)
    named = {o.id for sc in all_scenes for o in sc.objects}
    asserted = sorted({t.local_name(x) for x in scene_plan} & named)
    return AssertResult(asserted, kb_file, facts, warnings, perception, creating, found)


def _changed_only(store: Backend, plan: dict[str, list[Triple]]) -> dict[str, list[Triple]]:
    """The individuals of ``plan`` whose asserted triples (their own, their pose's and size's)
    are not exactly those the knowledge base holds for them. The others need no write: with the
    ontology and the reasoner as they were, their entailments and boxes are what is stored
    (the closure is kept exact by every write), so a perception loop that re-asserts a whole
    scene pays for what moved, and an unchanged 10,000-object scene for its reading only."""
    held = store.rows_of_sources(G.ASSERTED, [t.local_name(x) for x in plan])
    return {x: triples for x, triples in plan.items() if set(triples) != held.get(t.local_name(x), set())}


def _settings_kept(store: Backend, max_distance: object) -> bool:
    """Whether the write leaves the situation's settings as the knowledge base has them."""
    return max_distance is KEEP or max_distance == (store.meta("settings", {}) or {}).get("max_distance")  # type: ignore[union-attr]


def _record_episodes(store: Backend, plan: dict[str, list[Triple]], stamped: list[scenes.Scene], timeline: list,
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


