"""The planning commands (issue: reasoning for planning): feasible, reach, and the query
subcommands placement, constraints, perception and task. Same shape as :mod:`commands`:
parse, call one core function, return its Result."""

from enum import Enum
from typing import Annotated, Optional

import typer

from pmk_cli.cli.commands import app, query_app
from pmk_cli.cli.options import KbOpt, MinProbOpt, ProbOpt, SamplesOpt, SeedOpt, a_name, chance, command, missing, names

RobotOpt = Annotated[Optional[str], typer.Option("--robot", help="The robot [default: the only one in the knowledge base].", autocompletion=names("robot"))]
ObjArg = Annotated[str, typer.Argument(metavar="OBJ", help="Object id (`pmk list objects`), e.g. the case study's can01.", autocompletion=names("object"))]


class Action(str, Enum):
    pick = "pick"
    push = "push"
    place = "place"


@app.command()
@command
def feasible(
    obj: ObjArg,
    action: Annotated[Optional[Action], typer.Option(help="Ask about one action: exit 1 when it is infeasible.")] = None,
    robot: RobotOpt = None,
    arm: Annotated[Optional[str], typer.Option(help="Only this arm.", autocompletion=names("arm"))] = None,
    prob: ProbOpt = False,
    min_prob: MinProbOpt = None,
    samples: SamplesOpt = 1000,
    seed: SeedOpt = 0,
    kb: KbOpt = None,
):
    """Which actions (pick, push, place) the robot can do on an object, and why not.

    Per arm; every failed condition is a reason with its figures. With --prob, each arm's
    chance given the object's pose uncertainty; feasible means at --min-prob or above.

    Example: pmk feasible can01 --action pick || pmk feasible can01 --action push; pmk feasible mug01 --prob
    """
    from pmk_cli.planning.feasibility import feasible as run

    return run(kb, obj, action.value if action else None, robot, arm, chance(prob, min_prob, samples, seed))


@app.command()
@command
def reach(
    obj: Annotated[Optional[str], typer.Argument(metavar="[OBJ]", help="Object id: which arms reach it.", autocompletion=names("object"))] = None,
    arm: Annotated[Optional[str], typer.Option(help="With --placement: the arm whose placement regions to list.", autocompletion=names("arm"))] = None,
    placement: Annotated[bool, typer.Option("--placement", help="List the placement regions --arm reaches.")] = False,
    robot: Annotated[Optional[str], typer.Option("--robot", help="Only this robot's arms [default: every robot].")] = None,
    prob: ProbOpt = False,
    min_prob: MinProbOpt = None,
    samples: SamplesOpt = 1000,
    seed: SeedOpt = 0,
    kb: KbOpt = None,
):
    """Arm reachability: the arms that reach an object, or the placement regions an arm reaches.

    With --prob, each arm's chance of reaching the object given its pose's uncertainty; the arms
    listed as reaching it are those at --min-prob or above (docs/uncertainty.md).

    Example: pmk reach wineglass01 --json; pmk reach --arm yumi_left_arm --placement; pmk reach mug01 --prob --min-prob 0.9
    """
    from pmk_cli.errors import UsageError
    from pmk_cli.planning.reach import reach_object, reach_placement

    if placement:
        if not arm or obj:
            raise UsageError("--placement needs --arm ARM and no OBJ",
                             hint=f"pmk reach --arm {a_name(kb, 'arm', 'ARM')} --placement (`pmk list arms` names them)")
        return reach_placement(kb, arm)
    if not obj:
        raise UsageError("give an object id, or --arm ARM --placement",
                         hint=f"pmk reach {a_name(kb, 'object', 'OBJ')} (`pmk list objects` names them)")
    if arm:
        raise UsageError("--arm goes with --placement; to ask whether one arm can act on an object, use `pmk feasible OBJ --arm ARM`")
    return reach_object(kb, obj, robot, chance(prob, min_prob, samples, seed))


@query_app.command("placement")
@command
def query_placement(obj: ObjArg, robot: RobotOpt = None, prob: ProbOpt = False, min_prob: MinProbOpt = None,
                    samples: SamplesOpt = 1000, seed: SeedOpt = 0, kb: KbOpt = None):
    """An object's tagged placement regions: what occupies each, whether it is free, which arms reach it.

    With --prob, each region's chance of being free given the poses' uncertainty (docs/uncertainty.md).

    Example: pmk query placement wineglass01 --json
    """
    from pmk_cli.planning.placement import query_placement as run

    return run(kb, obj, robot, chance(prob, min_prob, samples, seed))


@query_app.command("constraints")
@command
def query_constraints(obj: ObjArg, kb: KbOpt = None):
    """Manipulation constraints: material, mass, friction, grasp parts, push regions.

    What a physics-based motion planner needs; damping and restitution where the KB has them.

    Example: pmk query constraints cup01 --json
    """
    from pmk_cli.planning.constraints import query_constraints as run

    return run(kb, obj)


@query_app.command("perception")
@command
def query_perception(
    robot: RobotOpt = None,
    obj: Annotated[Optional[str], typer.Option("--object", help="Only the sensors that can observe this object.")] = None,
    without: Annotated[Optional[list[str]], typer.Option("--without", metavar="SENSOR", help="Leave this sensor out (it failed). Repeatable.", autocompletion=names("sensor"))] = None,
    kb: KbOpt = None,
):
    """The sensors the robot has or can use: algorithm, feature of interest, observed properties, range, region.

    Example: pmk query perception --object wineglass01 --without fixedCam
    """
    from pmk_cli.perception.sensors import query_perception as run

    return run(kb, robot, obj, without or [])


@query_app.command("task")
@command
def query_task(
    task: Annotated[str, typer.Argument(metavar="TASK", help="Task id, e.g. serveWine.", autocompletion=names("task"))],
    kb: KbOpt = None,
):
    """A task's sub-tasks in order, with their atomic functions, preconditions and effects.

    Example: pmk query task serveWine --json
    """
    from pmk_cli.planning.tasks import query_task as run

    return run(kb, task)


class Match(str, Enum):
    identity = "identity"
    cls = "class"


class Planner(str, Enum):
    pyperplan = "pyperplan"
    fd = "fd"


@app.command()
@command
def plan(
    ctx: typer.Context,
    task: Annotated[Optional[str], typer.Argument(metavar="[TASK]", help="A task individual or its class (`pmk list tasks`), e.g. the case study's serveWine or serve.", autocompletion=names("task"))] = None,
    obj: Annotated[Optional[str], typer.Argument(metavar="[OBJ]", help="The object to move.", autocompletion=names("object"))] = None,
    to: Annotated[Optional[str], typer.Option("--to", metavar="REGION", help="The placement region the object must end on.", autocompletion=names("region"))] = None,
    goal: Annotated[Optional[str], typer.Option("--goal", metavar="FILE", help="Plan to a goal: a goal file or a target scene (docs/goals.md); '-' reads standard input.")] = None,
    tolerance: Annotated[Optional[float], typer.Option(help="A target scene's tolerance on each box centre, m [default: 0.03].")] = None,
    match: Annotated[Optional[Match], typer.Option(help="class: interchangeable objects (same classes and size, no tagged region) trade goal positions; identity: each name its own object [default: a goal file's match:, else identity; a target scene: class].")] = None,
    robot: RobotOpt = None,
    planner: Annotated[Optional[Planner], typer.Option(help="A task plan's planner: pyperplan (built in) or fd (Fast Downward: pip install \"pmk-cli[fd]\") [default: pyperplan]. A goal is planned by pmk's own search.")] = None,
    angle_tolerance: Annotated[Optional[float], typer.Option("--angle-tolerance", metavar="RAD", help="A target scene's tolerance on each box's orientation, up to its symmetries [default: 0.2].")] = None,
    timeout: Annotated[float, typer.Option(metavar="SECONDS", help="A search (a goal's, or a task planner's) that runs longer is cut off: exit 1, saying so.")] = 60.0,
    min_prob: Annotated[Optional[float], typer.Option("--min-prob", metavar="P", help="A task plan reaches an object only where an arm reaches it with probability at least P, given its pose's uncertainty (docs/uncertainty.md); no plan names the figure.")] = None,
    samples: SamplesOpt = 1000,
    seed: SeedOpt = 0,
    kb: KbOpt = None,
):
    """Plan from the current situation with a real planner (exit 1: no plan, and why): a task
    (TASK OBJ --to REGION), or a goal (--goal FILE: relations, regions, positions, or a target scene).

    Each step says which arm, from where to where, and how (grasp part, push; a goal's places: the position).

    Example: pmk plan serve wineglass01 --to PR5; pmk plan --goal tidy.yaml; pmk plan --goal target-scene.yaml --angle-tolerance 0.3
    """
    from pmk_cli.errors import UsageError

    if goal is not None:
        if task or obj or to:
            raise UsageError("--goal FILE plans to the goal alone: leave out TASK, OBJ and --to")
        if min_prob is not None:
            raise UsageError("--min-prob gates a task plan (TASK OBJ --to REGION); a goal's plan answers from the mean poses",
                             hint=f"pmk plan {a_name(kb, 'task', 'TASK')} {a_name(kb, 'object', 'OBJ')} --to {a_name(kb, 'region', 'REGION')} --min-prob 0.9")
        from pmk_cli.planning.plan import plan_goal

        return plan_goal(kb, goal, robot, planner.value if planner else None, tolerance, match.value if match else None,
                         angle_tolerance, timeout)
    if tolerance is not None or match is not None or angle_tolerance is not None:
        raise UsageError("--tolerance, --angle-tolerance and --match are a goal's: use them with --goal FILE",
                         hint="pmk plan --goal target.yaml --match class")
    if not task or not obj or not to:
        raise missing(ctx, "missing argument 'TASK'" if not task else "missing argument 'OBJ'" if not obj else
                      "missing option '--to' (or plan to a goal: --goal FILE)")
    from pmk_cli.planning.plan import plan as run

    return run(kb, task, obj, to, robot, planner.value if planner else "pyperplan", timeout, chance(False, min_prob, samples, seed))


pddl_app = typer.Typer(help="PDDL for external planners: the domain, and the problem of the current situation.", no_args_is_help=True)
app.add_typer(pddl_app, name="pddl")


@pddl_app.command("domain")
@command
def pddl_domain(kb: KbOpt = None):
    """The PDDL domain: one action per operator of the ontology (pick, place, push, place-on, pick-off, put-in...).

    Example: pmk pddl domain > domain.pddl
    """
    from pmk_cli.planning.pddl import pddl_domain as run

    return run(kb)


@pddl_app.command("problem")
@command
def pddl_problem(
    ctx: typer.Context,
    task: Annotated[Optional[str], typer.Option("--task", help="A task individual or its class (`pmk list tasks`), e.g. serve.")] = None,
    obj: Annotated[Optional[str], typer.Option("--object", metavar="OBJ", help="The object to move.")] = None,
    to: Annotated[Optional[str], typer.Option("--to", metavar="REGION", help="Where it must end.", autocompletion=names("region"))] = None,
    goal: Annotated[Optional[str], typer.Option("--goal", metavar="FILE", help="The problem of a goal file or a target scene (docs/goals.md) instead of a task.")] = None,
    tolerance: Annotated[Optional[float], typer.Option(help="A target scene's tolerance on each box centre, m [default: 0.03].")] = None,
    match: Annotated[Optional[Match], typer.Option(help="As for `pmk plan --goal`: class or identity.")] = None,
    robot: RobotOpt = None,
    min_prob: Annotated[Optional[float], typer.Option("--min-prob", metavar="P", help="A task's problem states (reaches ARM OBJ) only where the arm reaches the object with probability at least P (docs/uncertainty.md).")] = None,
    samples: SamplesOpt = 1000,
    seed: SeedOpt = 0,
    kb: KbOpt = None,
):
    """The PDDL problem of the current situation: a task's (--task --object --to) or a goal's (--goal FILE).

    Arms, locations, reach, occupancy, what each arm can grasp or push, tagged regions; a goal's
    --json also says where each location is.

    Example: pmk pddl problem --task serve --object wineglass01 --to PR5 > problem.pddl; pmk pddl problem --goal tidy.yaml
    """
    from pmk_cli.errors import UsageError

    if goal is not None:
        if task or obj or to:
            raise UsageError("--goal FILE is the problem of the goal alone: leave out --task, --object and --to")
        if min_prob is not None:
            raise UsageError("--min-prob gates a task's problem (--task --object --to); a goal's answers from the mean poses")
        from pmk_cli.planning.plan import goal_problem

        return goal_problem(kb, goal, robot, tolerance, match.value if match else None)
    if not task or not obj or not to:
        raise missing(ctx, f"missing option '{'--task' if not task else '--object' if not obj else '--to'}' (or a goal's problem: --goal FILE)")
    from pmk_cli.planning.pddl import pddl_problem as run

    return run(kb, task, obj, to, robot, chance(False, min_prob, samples, seed))


@app.command()
def serve(
    kb: KbOpt = None,
    http: Annotated[Optional[int], typer.Option("--http", metavar="PORT", help="Serve HTTP on 127.0.0.1:PORT instead of stdin (0: any free port).")] = None,
):
    """Answer JSON-lines requests on stdin, one response line each, the KB loaded once.

    A request: {"id": 1, "query": "reach", "args": {"object": "wineglass01"}}; queries are the
    CLI's (list, spatial, features, sparql, feasible, reach, reach_placement, placement,
    constraints, perception, task, plan, pddl_domain, pddl_problem, show, why, assert, retract,
    ping). With --http, GET /show?view=top (or ?task=serve&plan=wineglass01&to=PR5) answers
    with the picture's SVG, for a browser.

    Example: echo '{"id": 1, "query": "reach", "args": {"object": "wineglass01"}}' | pmk serve
    """
    import sys

    from pmk_cli.cli.render import progress
    from pmk_cli.errors import PmkError
    from pmk_cli.service.server import serve_http, serve_lines

    try:
        if http is not None:
            serve_http(kb, http, ready=lambda port: sys.stderr.write(f"pmk: serving http://127.0.0.1:{port}/ (POST JSON lines)\n") or sys.stderr.flush())
        else:
            progress("serving JSON lines on stdin; end of input (Ctrl-D) stops")
            serve_lines(kb, sys.stdin, sys.stdout)
    except PmkError as exc:
        sys.stderr.write(f"pmk: error: {exc}\n")
        raise typer.Exit(exc.exit_code) from None
    except KeyboardInterrupt:
        raise typer.Exit(0) from None


@query_app.command("temporal")
@command
def query_temporal(
    at: Annotated[Optional[float], typer.Option("--at", metavar="T", help="The facts that held at time T (seconds).")] = None,
    allen: Annotated[Optional[tuple[str, str]], typer.Option("--allen", metavar="E1 E2", help="The Allen relation between two episodes.")] = None,
    kb: KbOpt = None,
):
    """Episodes of the spatial facts over stamped assertions, the facts at a time, Allen relations.

    An episode is an interval (start, end) over which one fact held; --allen gives before,
    meets, overlaps, during, ... between two of them.

    Example: pmk query temporal --at 12.5 --json
    """
    from pmk_cli.situation.temporal import query_temporal as run

    return run(kb, at, allen)
