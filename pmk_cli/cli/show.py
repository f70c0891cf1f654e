"""`pmk show`: a picture of the scene, the situation and a plan (issue 18). Same shape as the
other commands: parse, call one core function (:func:`pmk_cli.picture.show.show`), return its
Result; opening the file in a viewer is the terminal's business, so it is done here."""

from enum import Enum
from typing import Annotated, Optional

import typer

from pmk_cli.cli.commands import app
from pmk_cli.cli.options import KbOpt, a_name, command, names


class View(str, Enum):
    top = "top"
    side = "side"
    front = "front"


@app.command()
@command
def show(
    out: Annotated[str, typer.Option("--out", "-O", metavar="FILE.svg|.png|.pdf", help="Where to draw the picture; the type follows the name.")],
    view: Annotated[View, typer.Option(help="top: x forward up the page, y to the robot's left; side: x forward, z up (from the robot's right); front: y to the left, z up (from behind the robot).")] = View.top,
    obj: Annotated[Optional[str], typer.Option("--object", metavar="OBJ", help="Draw this object's spatial relations as labelled arrows.",
                                               autocompletion=names("object"))] = None,
    plan: Annotated[Optional[tuple[str, str]], typer.Option("--plan", metavar="TASK OBJ", help="Draw the plan of TASK for OBJ (with --to), its steps numbered.")] = None,
    to: Annotated[Optional[str], typer.Option("--to", metavar="REGION", help="With --plan: where the object must end.", autocompletion=names("region"))] = None,
    goal: Annotated[Optional[str], typer.Option("--goal", metavar="FILE", help="Draw the plan to a goal (a goal file or a target scene, docs/goals.md).")] = None,
    robot: Annotated[Optional[str], typer.Option("--robot", help="Only this robot's arms and plan [default: every robot; the only one for a plan].",
                                                 autocompletion=names("robot"))] = None,
    around: Annotated[Optional[list[str]], typer.Option("--around", metavar="NAME", help="Draw the frame around this object, piece of furniture, region, area, sensor or robot only (a zoom); repeatable: around all of them.")] = None,
    margin: Annotated[float, typer.Option("--margin", metavar="M", help="With --around: metres of the scene shown about them.")] = 0.1,
    open_: Annotated[bool, typer.Option("--open", help="Hand the file to the desktop's viewer afterwards, where there is one.")] = False,
    kb: KbOpt = None,
):
    """Draw the scene: every object and piece of furniture as its box, the placement regions
    free or occupied (by what), each arm's reachability areas, fixed sensors and their
    range, the robot's base; in SVG each individual's element has its name as id.

    Needs the show extra (pip install "pmk-cli[show]", or ".[show]" in a clone). Exit 1 when --plan finds no plan (the
    picture is drawn all the same).

    Example: pmk show --out scene.svg; pmk show --plan serve wineglass01 --to PR5 --out plan.png; pmk show --goal tidy.yaml --out goal.png;
    pmk show --around partsBench --out bench.png (a zoom)
    """
    from pmk_cli.errors import UsageError
    from pmk_cli.picture.show import show as run

    if (plan is None) != (to is None):
        raise UsageError("--plan TASK OBJ and --to REGION go together",
                         hint=f"pmk show --plan {a_name(kb, 'task', 'TASK')} {a_name(kb, 'object', 'OBJ')} --to {a_name(kb, 'region', 'REGION')} --out plan.svg")
    if plan and goal:
        raise UsageError("draw a task's plan (--plan) or a goal's (--goal), not both")
    result = run(kb, out, view.value, obj, (plan[0], plan[1], to) if plan and to else None, robot, goal, around, margin)
    if open_:
        result.warnings.extend(_open(out))
    return result


def _open(path: str) -> list[str]:
    """Start the desktop's viewer on the file and return at once; a warning where there is none."""
    import shutil
    import subprocess
    import sys

    opener = "open" if sys.platform == "darwin" else "xdg-open"
    if shutil.which(opener) is None:
        return [f"no viewer found ({opener} is not installed); the picture is {path}"]
    subprocess.Popen([opener, path], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)
    return []
