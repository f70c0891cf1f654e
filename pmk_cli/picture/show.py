"""`pmk show`: gather the picture, draw it, write it (atomically, as every file pmk writes)."""

from __future__ import annotations

from pathlib import Path

from pmk_cli.errors import UsageError
from pmk_cli.picture.draw import FORMATS, render
from pmk_cli.picture.scene import gather
from pmk_cli.results import Result, Table
from pmk_cli.storage.backends import kb_path
from pmk_cli.storage.backup import write_atomically
from pmk_cli.storage.reader import KB, Reader


def picture_bytes(path: KB, view: str = "top", fmt: str = "svg", obj: str | None = None,
                  plan: tuple[str, str, str] | None = None, robot: str | None = None, goal: str | bytes | None = None,
                  around: list[str] | None = None, margin: float = 0.1):
    """(the drawn bytes, the Picture): what `pmk show` writes and `pmk serve` answers with;
    ``around``: the frame drawn about those individuals only, ``margin`` metres about them."""
    picture = gather(path, obj, plan, robot, goal)
    if around:
        known = picture.ids()
        lowered = {k.lower(): k for k in known}
        unknown = [a for a in around if a.lower() not in lowered]
        if unknown:
            import difflib

            close = difflib.get_close_matches(unknown[0], known, n=3)
            raise UsageError(f"--around: '{unknown[0]}' is not drawn in this picture" + (f" (did you mean {' or '.join(close)}?)" if close else ""),
                             hint="name an object, a piece of furniture, a region, an area, a sensor or a robot (`pmk list objects`, `pmk list regions`)")
        if not 0 <= margin <= 100:
            raise UsageError(f"--margin takes metres between 0 and 100, got {margin}", hint="--margin 0.1 (the default)")
        picture.around, picture.margin = [lowered[a.lower()] for a in around], margin
    name = "knowledge base" if isinstance(path, Reader) else Path(str(kb_path(path))).name
    title = f"{name}: {view} view" + (f", relations of {obj}" if obj else "") + \
        (f", plan {plan[0]} {plan[1]} to {plan[2]}" if plan else "") + (f", plan to {Path(goal).name if isinstance(goal, str) else 'the goal'}" if goal else "")
    return render(picture, view, fmt, title), picture


def show(path: KB, out: str, view: str = "top", obj: str | None = None, plan: tuple[str, str, str] | None = None,
         robot: str | None = None, goal: str | bytes | None = None, around: list[str] | None = None, margin: float = 0.1) -> Result:
    target = Path(out)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise UsageError(f"cannot write '{out}': pmk draws .svg, .png and .pdf files", hint="pmk show --out scene.svg")
    data, picture = picture_bytes(path, view, fmt, obj, plan, robot, goal, around, margin)
    write_atomically(target, data)
    ids = picture.drawn
    result: dict[str, object] = {"file": str(target), "view": view, "format": fmt, "bytes": len(data), "elements": ids}
    rows = [["file", str(target)], ["view", view], ["drawn", f"{len(ids)} individuals"]]
    if picture.plan is not None:
        steps = picture.plan.get("plan", [])
        result["plan"] = steps
        rows.append(["plan steps", len(steps)])  # type: ignore[arg-type]
        if "note" in picture.plan:  # the goal already holds
            result["note"] = picture.plan["note"]
            rows.append(["plan", picture.plan["note"]])
    return Result(result, [Table(["picture", "value"], rows)], answer=picture.answer, warnings=picture.warnings)
