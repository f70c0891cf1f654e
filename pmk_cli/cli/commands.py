"""The commands. Each parses its options, calls one core function and returns its Result;
:func:`options.command` renders it. Core modules are imported inside the commands so that a
read never pays for the write path's imports."""

from enum import Enum
from typing import Annotated, Optional

import typer

from pmk_cli.cli.options import (
    IriOpt,
    KbOpt,
    LabOpt,
    MinProbOpt,
    OntologyOpt,
    PackagePathOpt,
    ParentsOpt,
    ProbOpt,
    SamplesOpt,
    SeedOpt,
    chance,
    command,
    names,
    use_package_path,
)
from pmk_cli.cli.render import progress, warn

HELP = ("pmk: perception and manipulation knowledge for robot manipulation planning.\n\n"
        "Assert what perception saw, then ask: `pmk assert scenes/serve-wineglass.yaml && pmk query spatial`. "
        "Names (objects, regions, arms...) are listed by `pmk list`; docs/ in the repository explains the formats.")
EPILOG = ("Exit codes: 0 success; 1 a yes/no answer that is no (infeasible --action, ASK false, no plan, an inconsistent "
          "ontology or KB in `ontology check`, a damaged or inconsistent KB in `kb check`); 2 bad input, usage or environment, the KB unchanged; 3 a bug in pmk; "
          "130 interrupted.\n\n"
          "Environment: PMK_KB (the knowledge base, as --kb), PMK_LAB (the lab of a new KB: ioc-lab, or a file), PMK_PACKAGE_PATH (package:// for URDFs), PMK_LOCK_TIMEOUT (seconds a writer waits, 30), "
          "PMK_KB_USER / PMK_KB_PASSWORD, PMK_UPDATE_URL, PMK_KB_TIMEOUT, PMK_KB_LEASE, PMK_KB_INLINE, PMK_KB_REPLICA (a server KB: docs/shared-kb.md), "
          "XDG_CACHE_HOME (the closure cache's parent), NO_COLOR.")
SETTINGS = {"help_option_names": ["-h", "--help"]}
app = typer.Typer(help=HELP, epilog=EPILOG, no_args_is_help=True, pretty_exceptions_enable=False, context_settings=SETTINGS)


def _version(value: bool) -> None:
    if value:
        import pmk_cli

        typer.echo(f"pmk {pmk_cli.__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", "-V", callback=_version, is_eager=True,
                                                help="Print pmk's version and exit.")] = False) -> None:
    pass


query_app = typer.Typer(help="Ask the knowledge base: spatial facts, features, placement, constraints, perception, tasks, SPARQL.", no_args_is_help=True)
ontology_app = typer.Typer(help="Inspect the loaded ontologies.", no_args_is_help=True)
kb_app = typer.Typer(help="Manage the knowledge base: create, check, repair, export, import.", no_args_is_help=True)
app.add_typer(query_app, name="query")
app.add_typer(ontology_app, name="ontology")
app.add_typer(kb_app, name="kb")


class Relation(str, Enum):
    above = "above"
    behind = "behind"
    below = "below"
    contains = "contains"
    in_front_of = "in_front_of"
    inside = "inside"
    left = "left"
    on = "on"
    right = "right"


class Reasoner(str, Enum):
    incremental = "incremental"
    owlrl = "owlrl"


class InputFormat(str, Enum):
    auto = "auto"
    scene = "scene"
    bag = "bag"
    alvar = "alvar"
    apriltag = "apriltag"
    detection3d = "detection3d"
    tf = "tf"


@app.command("assert")
@command
def assert_(
    files: Annotated[Optional[list[str]], typer.Argument(metavar="[FILE]...", help="Scene files (YAML or JSON), ROS echo dumps or bags; '-' reads standard input. None: only --lab / --ontology.")] = None,
    lab: LabOpt = None,
    ontology: OntologyOpt = None,
    package_path: PackagePathOpt = None,
    kb: KbOpt = None,
    fmt: Annotated[InputFormat, typer.Option("--format", help="What the files are [default: detected].")] = InputFormat.auto,
    topic: Annotated[Optional[list[str]], typer.Option("--topic", help="Bags: read only this topic. Repeatable.")] = None,
    sensor: Annotated[Optional[str], typer.Option(help="Detections: the sensor (id or frame_id) they come from, whatever their frame_id says.")] = None,
    min_score: Annotated[Optional[float], typer.Option(help="Detections: skip those scored below this.")] = None,
    strict: Annotated[bool, typer.Option("--strict", help="Detections: an unknown tag or class is an error, not a skip.")] = False,
    force: Annotated[bool, typer.Option("--force", help="Detections: assert those outside the sensor's range or observed region.")] = False,
    mount_pose: Annotated[Optional[str], typer.Option(metavar="X,Y,Z[,QX,QY,QZ,QW]", help="Detections of a mounted sensor: the world pose of the part it is on.")] = None,
    max_distance: Annotated[Optional[str], typer.Option("--max-distance", metavar="D|none", help="Store only spatial facts between boxes at most D m apart (big scenes); kept for later asserts; 'none' lifts it.")] = None,
    max_bytes: Annotated[int, typer.Option("--max-bytes", min=1, help="Largest scene file accepted.")] = 64 * 1024 * 1024,
    reasoner: Annotated[Reasoner, typer.Option(help="incremental: pmk's OWL 2 RL engine (each new individual alone when none can interact, else the whole ABox); "
                                                    "owlrl: owlrl's full closure of the whole KB (the slow reference).")] = Reasoner.incremental,
    parents: ParentsOpt = False,
    refuse_inconsistent: Annotated[bool, typer.Option("--refuse-inconsistent", help="Exit 2 and change nothing when the KB would be inconsistent after the assert (its ontology or its scenes: disjoint classes, an irreflexive property on itself...); without it they are warnings.")] = False,
    refuse_doubtful: Annotated[bool, typer.Option("--refuse-doubtful", help="Exit 2 and change nothing for likely mistakes the format accepts (a scene in millimetres: positions far from all furniture, sizes above it; rpy in degrees; two solid boxes in one place); without it they are warnings.")] = False,
    follow: Annotated[Optional[str], typer.Option("--follow", metavar="FILE|-", help="A stream: scenes or echo documents separated by '---' lines, or one JSON object per line; one write per document until the stream ends or Ctrl-C. A refused document is reported and skipped (exit 1 at the end).")] = None,
    tail: Annotated[bool, typer.Option("--tail", help="With --follow FILE: read the file on as it grows (tail -F: a log being written), until Ctrl-C; without it the stream ends at the file's end.")] = False,
    rate: Annotated[Optional[float], typer.Option("--rate", metavar="HZ", help="With --follow: at most HZ writes per second; the documents that arrive meanwhile are written together.")] = None,
):
    """Assert what perception saw: scene files, ROS message dumps or bags; all or nothing.

    ROS input: rostopic / ros2 topic echo dumps of AlvarMarkers, AprilTagDetectionArray,
    Detection3DArray and TFMessage, and ROS 1 / ROS 2 bags. Everything is validated first.

    The scene's `lab:` (or --lab) says which lab it is of; a new knowledge base holds the
    metaontology and the labs it is given, nothing else.

    --follow FILE|- writes a stream of documents, one write per document, each all or
    nothing, every reader seeing the last one (rostopic echo /tags | pmk assert --follow -);
    --tail reads a log file on as it grows (pmk assert --follow detections.log --tail).

    Example: pmk assert scenes/serve-wineglass.yaml --json; pmk assert --lab my-lab.yaml scene.yaml
    """
    import os

    from pmk_cli.assertion.scenes import assert_files
    from pmk_cli.perception.detections import Options
    from pmk_cli.results import Result, Table

    use_package_path(package_path)
    if follow is not None or rate is not None or tail:
        return _follow(follow, files, kb, lab, ontology, fmt.value, reasoner.value, max_distance, refuse_inconsistent, parents, rate,
                       Options(sensor=sensor, min_score=min_score, strict=strict, force=force, mount_pose=_pose_option(mount_pose)),
                       refuse_doubtful, tail)
    if not files and not lab and not ontology:
        from pmk_cli.errors import UsageError

        raise UsageError("give a scene (FILE...), or a lab (--lab) or ontology (--ontology) to load",
                         hint="pmk assert scenes/serve-wineglass.yaml; pmk assert --lab my-lab.yaml")
    if min_score is not None and not -1e9 < min_score < 1e9:  # NaN too
        from pmk_cli.errors import UsageError

        raise UsageError(f"--min-score takes a detector's score (a finite number), got {min_score}")
    opts = Options(sensor=sensor, min_score=min_score, strict=strict, force=force, mount_pose=_pose_option(mount_pose))
    from pmk_cli.situation.stored import KEEP

    limit = KEEP if max_distance is None else None if max_distance.lower() == "none" else _distance_option(max_distance)
    done = assert_files(kb, files or [], ontology or [], max_bytes, progress, reasoner.value, fmt.value, topic or [], opts, limit,
                        refuse_inconsistent, parents, lab or [], refuse_doubtful)
    if done.created and not kb and not os.environ.get("PMK_KB"):  # a new ./pmk.kb here: perhaps not the one meant
        warn(f"created {done.kb} in {os.getcwd()} (a new knowledge base; "
             "--kb or PMK_KB=/path/to/lab.kb keeps one KB whatever the directory)")
    data = {"asserted": done.asserted, "kb": done.kb, "facts": done.facts, "inconsistencies": done.inconsistencies}
    if done.perception is not None:
        data["perception"] = done.perception
    ids = done.asserted
    brief = None if len(ids) <= 10 else [[f"{len(ids):,} individuals ({', '.join(ids[:3])}, ...)", done.kb, done.facts]]
    table = Table(["asserted", "kb", "spatial facts"], [[ids, done.kb, done.facts]], brief=brief)
    return Result(data, [table], warnings=done.warnings)


def _distance_option(text: str) -> float:
    from pmk_cli.bounds import RANGE, check
    from pmk_cli.errors import UsageError

    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"--max-distance takes metres (a number >= 0) or 'none', got '{text}'") from None
    if check(value, RANGE):
        raise UsageError(f"--max-distance: {check(value, RANGE)}")
    return value


def _follow(stream: Optional[str], files: Optional[list[str]], kb: Optional[str], lab: Optional[list[str]], ontology: Optional[list[str]],
            fmt: str, reasoner: str, max_distance: Optional[str], refuse: bool, parents: bool, rate: Optional[float], opts,
            refuse_doubtful: bool = False, tail: bool = False):
    """assert --follow: the stream's writes, a line on stderr per write at a terminal, the tally as the answer."""
    from pmk_cli.assertion.follow import follow_stream
    from pmk_cli.errors import UsageError
    from pmk_cli.results import Result, Table
    from pmk_cli.situation.stored import KEEP

    if stream is None:
        raise UsageError(f"{'--tail' if tail else '--rate'} goes with --follow",
                         hint="pmk assert --follow detections.log --tail" if tail else "pmk assert --follow - --rate 10 < detections.yaml")
    if files:
        raise UsageError("give the stream (--follow FILE|-) or files to assert, not both",
                         hint="assert the files first, then follow: pmk assert scene.yaml && tail -f log.yaml | pmk assert --follow -")
    limit = KEEP if max_distance is None else None if max_distance.lower() == "none" else _distance_option(max_distance)

    def report(written) -> None:
        if written.error:  # a problem of the document names it ("detections.log document 3: object 'c1', ..."); others are prefixed
            named = " document " in written.error.split(":", 1)[0]
            warn(f"{'' if named else 'document ' + ', '.join(map(str, written.documents)) + ': '}{written.error}; nothing written, following on")
        else:
            progress(f"document {written.documents[-1]}: {len(written.asserted)} asserted, {written.facts:,} spatial facts")
            for w in written.warnings:
                warn(w)

    done = follow_stream(stream, kb, report, rate=rate, ontology=ontology or [], labs=lab or [], fmt=fmt, engine=reasoner,
                         perception=opts, max_distance=limit, refuse_inconsistent=refuse, parents=parents, refuse_doubtful=refuse_doubtful,
                         tail=tail)
    data = {"documents": done.documents, "writes": done.writes, "refused": done.refused, "kb": done.kb,
            "interrupted": done.interrupted}
    if done.interrupted and done.unfinished:
        warn("the last document had begun but not ended (no '---' line after it yet): it was not written")
    if done.interrupted:
        warn(f"stopped by Ctrl-C after {done.writes} write{'s' if done.writes != 1 else ''}"
             + (f"; the write in progress was {done.in_flight}" if done.in_flight else "") + f"; {done.kb} holds every write above")
    table = Table(["documents", "writes", "refused", "kb"], [[done.documents, done.writes, len(done.refused), done.kb]])
    return Result(data, [table], answer=False if done.refused else None)


def _pose_option(text: Optional[str]):
    if text is None:
        return None
    from pmk_cli.bounds import POSITION, QUATERNION, check
    from pmk_cli.errors import UsageError

    try:
        nums = [float(v) for v in text.split(",")]
    except ValueError:
        nums = []
    if len(nums) not in (3, 7):
        raise UsageError(f"--mount-pose takes x,y,z or x,y,z,qx,qy,qz,qw (metres), got '{text}'")
    why = next((w for k, v in enumerate(nums) if (w := check(v, POSITION if k < 3 else QUATERNION))), None)
    if why:
        raise UsageError(f"--mount-pose: {why}")
    return (tuple(nums[:3]), tuple(nums[3:]) if len(nums) == 7 else (0.0, 0.0, 0.0, 1.0))


@app.command()
@command
def retract(
    ids: Annotated[list[str], typer.Argument(metavar="ID...", help="Ids of asserted individuals.")],
    kb: KbOpt = None,
):
    """Remove what scenes asserted about individuals (ontology knowledge stays).

    Example: pmk retract can01
    """
    from pmk_cli.assertion.retract import retract as do_retract
    from pmk_cli.results import Result, Table

    done = do_retract(kb, ids)
    return Result({"retracted": done.retracted}, [Table(["retracted"], [[i] for i in done.retracted])])


class Kind(str, Enum):
    objects = "objects"
    regions = "regions"
    arms = "arms"
    robots = "robots"
    sensors = "sensors"
    tasks = "tasks"


@app.command("list")
@command
def list_(kind: Annotated[Kind, typer.Argument(help="What to list.")], kb: KbOpt = None):
    """The names the knowledge base knows, of one kind, with what each is.

    Every OBJ, REGION, --arm, --robot, --without and TASK argument takes one of these names
    (in any letter case).

    Example: pmk list regions; pmk list objects --json
    """
    from pmk_cli.world.catalog import list_kind

    return list_kind(kb, kind.value)


@query_app.command("spatial")
@command
def query_spatial(
    subject: Annotated[Optional[str], typer.Option(help="Only facts about this subject.")] = None,
    relation: Annotated[Optional[Relation], typer.Option(help="Only this relation.")] = None,
    object_: Annotated[Optional[str], typer.Option("--object", help="Only facts with this object.")] = None,
    eps: Annotated[Optional[float], typer.Option(help="Tolerance in metres [default: 0.01].")] = None,
    frame: Annotated[Optional[str], typer.Option(help="Reference frame: world or a sensor/object id.")] = None,
    max_distance: Annotated[Optional[float], typer.Option(help="Only pairs whose boxes are at most this far apart (m).")] = None,
    prob: ProbOpt = False,
    min_prob: MinProbOpt = None,
    samples: SamplesOpt = 1000,
    seed: SeedOpt = 0,
    iri: IriOpt = False,
    kb: KbOpt = None,
):
    """Spatial relations between objects (on, inside, left, right, above, below, behind,
    in_front_of, contains), computed from their bounding boxes.

    With --prob, each with its probability given the poses' uncertainty (docs/uncertainty.md).

    Example: pmk query spatial --relation inside --json; pmk query spatial --prob --min-prob 0.5
    """
    from pmk_cli.situation.query import query_spatial as run

    return run(kb, subject, relation.value if relation else None, object_, eps, frame, max_distance, iri,
               chance(prob, min_prob, samples, seed))


@query_app.command("features")
@command
def query_features(
    obj: Annotated[str, typer.Argument(metavar="OBJ", help="Object id (`pmk list objects`), e.g. the case study's wineglass01.", autocompletion=names("object"))],
    why: Annotated[bool, typer.Option("--why", help="Also say where each class and value comes from: its rule and its leaves' files and lines (`pmk why` shows a whole derivation).")] = False,
    iri: IriOpt = False,
    kb: KbOpt = None,
):
    """Everything known and inferred about an object: classes, pose, size, mass, material...

    Example: pmk query features wineglass01 --json; pmk query features wineglass01 --why
    """
    if why:
        from pmk_cli.explain.answer import features_why

        return features_why(kb, obj, iri)
    from pmk_cli.world.features import query_features as run

    return run(kb, obj, iri)


@app.command("why")
@command
def why(
    fact: Annotated[list[str], typer.Argument(metavar="FACT...", help="Subject, predicate, object: `beaker01 a Fragile`, `wineglass01 inside box01`, `can01 mass 0.55` (or one quoted argument).")],
    not_: Annotated[bool, typer.Option("--not", help="Say why the fact does not hold: the rules that would give it and what each misses, or the spatial condition that fails and by how much. Exit 0 when it indeed does not hold.")] = False,
    all_: Annotated[bool, typer.Option("--all", help="Every derivation pmk finds (up to --max), the smallest first.")] = False,
    most: Annotated[int, typer.Option("--max", min=1, max=100, metavar="N", help="With --all, at most N derivations.")] = 10,
    kb: KbOpt = None,
):
    """Why a fact holds: one derivation, down to what was asserted, with each leaf's file and line.

    Rules are OWL 2 RL's by their W3C names (cax-sco, cls-hv1, prp-inv1...) and pmk's own
    (pmk:on, pmk:inside... with the boxes' figures against the tolerance; pmk:occupies;
    pmk:filled-mass). Exit 0 when the fact holds, 1 when it does not (then what is missing);
    with --not, the other way round. docs/reasoning.md shows it on the case study.

    Example: pmk why wineglass01 a MovableObject; pmk why wineglass01 inside box01 --json; pmk why --not can01 on smallTable
    """
    from pmk_cli.explain.answer import why as run

    return run(kb, fact, not_, all_, most)


@query_app.command("sparql")
@command
def query_sparql(
    query: Annotated[Optional[str], typer.Argument(metavar="[QUERY]", help="A SPARQL SELECT or ASK query; '-' reads it from standard input.")] = None,
    file: Annotated[Optional[str], typer.Option("--file", "-f", metavar="FILE", help="Read the query from this file ('-': standard input).")] = None,
    iri: IriOpt = False,
    kb: KbOpt = None,
):
    """Run SPARQL over the knowledge base (ASK exits 1 when false).

    The prefixes pmk:, ioc:, kb:, graph:, rdf:, rdfs:, owl:, xsd: and IEEE 1872's sumo:,
    cora:, corax:, rparts:, pos: are declared for you. Tables show IRIs as prefix:name
    (--iri: in full); JSON always has them in full. docs/cli.md lists the graphs.

    Example: pmk query sparql 'SELECT ?a ?b WHERE { ?a pmk:on ?b }'; pmk query sparql --file q.rq --json
    """
    from pmk_cli.errors import UsageError
    from pmk_cli.storage.sparql import query_sparql as run

    if (query is None) == (file is None):
        raise UsageError("give the query as QUERY or --file FILE (one of them)",
                         hint="pmk query sparql 'SELECT ?a ?b WHERE { ?a pmk:on ?b }'")
    return run(kb, _read_text(file if file is not None else query, literal=file is None), iri)


def _read_text(source: str, literal: bool) -> str:
    """A query given as text, '-' (standard input) or, with ``literal`` False, a file name."""
    import sys

    from pmk_cli.errors import UsageError

    if source == "-":
        return sys.stdin.read()
    if literal:
        return source
    try:
        with open(source, encoding="utf-8") as f:
            return f.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"cannot read the query file {source}: {getattr(exc, 'strerror', None) or exc}") from None


@ontology_app.command("check")
@command
def ontology_check(ontology: OntologyOpt = None, kb: KbOpt = None):
    """Counts, owlrl's consistency (and the asserted scenes'), the IEEE 1872 alignment, unknown pmk: terms (exit 1 if inconsistent or unknown).

    Example: pmk ontology check; pmk ontology check -o examples/kitchen.ttl
    """
    from pmk_cli.reasoning.ontology_check import check_ontology

    return check_ontology(kb, ontology or [], progress)


@kb_app.command("init")
@command
def kb_init(lab: LabOpt = None, ontology: OntologyOpt = None, kb: KbOpt = None, parents: ParentsOpt = False,
            package_path: PackagePathOpt = None):
    """Create a knowledge base: the metaontology, the --lab labs ($PMK_LAB's when none) and --ontology files.

    Example: pmk kb init --kb lab.kb --lab ioc-lab
    """
    from pmk_cli.assertion.ontologies import init_kb
    from pmk_cli.results import Result, Table

    use_package_path(package_path)
    done = init_kb(kb, ontology or [], progress, parents, lab or [])
    data = {"kb": done.kb, "ontologies": done.ontologies, "triples": done.triples, "inconsistencies": done.inconsistencies}
    return Result(data, [Table(["kb", "ontologies", "triples"], [[done.kb, ", ".join(done.ontologies), done.triples]])],
                  warnings=[f"the ontology is inconsistent: {f['message']}" for f in done.inconsistencies])


@kb_app.command("check")
@command
def kb_check(kb: KbOpt = None):
    """Verify the knowledge base: SQLite integrity, schema, asserted individuals, packed situation and what the boxes give, inconsistencies (exit 1 if damaged or inconsistent).

    Example: pmk kb check --kb lab.kb
    """
    from pmk_cli.situation.stored import differences
    from pmk_cli.storage.integrity import check_kb

    return check_kb(kb, situation=differences)


@kb_app.command("repair")
@command
def kb_repair(kb: KbOpt = None):
    """Put back what pmk wrote that a server KB lost: parts of its state (from this machine's copy), facts other clients deleted.

    A part of pmk's state is sent only when this machine's copy holds it exactly as committed
    (the last writer's copy does); facts another client added are left as they are (pmk never
    deletes them). `pmk kb check` names what is lost or foreign.

    Example: pmk kb repair --kb http://127.0.0.1:7878/query
    """
    from pmk_cli.storage.integrity import repair_kb

    return repair_kb(kb)


@kb_app.command("export")
@command
def kb_export(
    out: Annotated[Optional[str], typer.Option("--out", "-O", metavar="FILE", help="Write here (atomically) instead of stdout.")] = None,
    fmt: Annotated[str, typer.Option("--format", help="nquads or trig (both restorable by `pmk kb import`), or turtle (the graphs merged, for other tools).")] = "nquads",
    kb: KbOpt = None,
):
    """Back the knowledge base up as N-Quads (or TriG): ontology, closure, asserted, inferred, episodes.

    Without --out the data goes to stdout (with --json, as the document's "data").

    Example: pmk kb export --out lab.nq; pmk kb export --format trig | gzip > lab.trig.gz
    """
    from pmk_cli.storage.backup import export_kb

    return export_kb(kb, out, fmt)


@kb_app.command("import")
@command
def kb_import(
    source: Annotated[str, typer.Argument(metavar="FILE", help="A file written by `pmk kb export` (N-Quads or TriG); '-' reads standard input.")],
    kb: KbOpt = None,
    parents: ParentsOpt = False,
):
    """Restore a backup into a new knowledge base (--kb must not exist); the situation is recomputed.

    Example: pmk kb import lab.nq --kb restored.kb; gunzip -c lab.trig.gz | pmk kb import - --kb restored.kb
    """
    from pmk_cli.assertion.restore import import_kb

    return import_kb(kb, source, parents)
