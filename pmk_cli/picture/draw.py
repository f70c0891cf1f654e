"""Drawing a :class:`scene.Picture` with matplotlib (the optional `show` extra): the top view
(x forward up the page, y to the robot's left to the left of the page, as the robot sees its
table), the side view (x forward to the right, z up: from the robot's right) or the front
view (y to the left, z up: from behind the robot). Every individual is one element whose
SVG id is its name (matplotlib's gid), so other tools and web pages can address and style it.

matplotlib is imported here only, and only when a picture is drawn: its 0.4 s of import never
reaches another command.
"""

from __future__ import annotations

import io

from pmk_cli.errors import UsageError, install_hint
from pmk_cli.picture.scene import Picture, covered
from pmk_cli.situation.geometry import Vec3

FORMATS = ("svg", "png", "pdf")
VIEWS = ("top", "side", "front")
FURNITURE, OBJECT = "#d9c9a8", "#4c78a8"
FREE, OCCUPIED = "#59a14f", "#e15759"
ARM_COLOURS = ("#f28e2b", "#76b7b2", "#edc948", "#b07aa1", "#9c755f")
SENSOR, STEP, RELATION = "#7f3c8d", "#222222", "#3969ac"


def project(view: str, p: Vec3) -> tuple[float, float]:
    """World point -> the view's plot coordinates: top (y, x), side (x, z), front (y, z); y is
    drawn increasing to the left, as the robot sees it."""
    if view == "top":
        return (p[1], p[0])
    return (p[0], p[2]) if view == "side" else (p[1], p[2])


def render(picture: Picture, view: str, fmt: str, title: str) -> bytes:
    """The picture as SVG, PNG or PDF bytes; the same KB gives the same bytes."""
    if view not in VIEWS:
        raise UsageError(f"unknown view '{view}'", hint=f"choose one of {', '.join(VIEWS)}")
    if fmt not in FORMATS:
        raise UsageError(f"cannot write .{fmt} pictures", hint="name the file .svg, .png or .pdf")
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError:
        raise UsageError("pictures need matplotlib", hint=install_hint("show")) from None
    settings = {"svg.hashsalt": "pmk", "svg.fonttype": "none", "font.size": 8, "path.simplify": False}
    with matplotlib.rc_context(settings):  # ids, text as <text>, no random clip-path names
        fig = Figure(figsize=(10, 7), layout="constrained")
        ax = fig.add_subplot()
        _draw(ax, picture, view)
        (u0, u1), (v0, v1) = ax.get_xlim(), ax.get_ylim()
        fig.set_size_inches(10, max(4.0, min(9.0, 6.5 * abs(v1 - v0) / max(abs(u1 - u0), 1e-9) + 1.2)))
        ax.set_title(title)
        out = io.BytesIO()
        metadata = {"Date": None} if fmt in ("svg", "pdf") else {}
        # tight: a long step in the legend column widens the picture rather than being cut off
        fig.savefig(out, format=fmt, dpi=110, metadata=metadata, bbox_inches="tight", pad_inches=0.15)
    return out.getvalue()


def _draw(ax, picture: Picture, view: str) -> None:
    """Every label is drawn with in_layout=False: they sit inside the axes, and the layout's
    measuring of each one's extent was 1 s of a 1,000-object picture's 3.6 s (cProfile)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch, Polygon, Rectangle

    P = lambda p: project(view, p)  # noqa: E731
    arm_colour = {arm: ARM_COLOURS[k % len(ARM_COLOURS)] for k, arm in enumerate(sorted({a for r in picture.reaches for a in r.arms}))}
    labels = _Labels(ax)
    for k, (arm, reach_map) in enumerate(picture.maps):
        colour = arm_colour.get(arm, ARM_COLOURS[(len(arm_colour) + k) % len(ARM_COLOURS)])
        arm_colour.setdefault(arm, colour)
        cells = [Polygon([P(c) for c in quad], closed=True) for quad in map_cells(reach_map, view, picture.working_height)]
        if cells:
            ax.add_collection(PatchCollection(cells, facecolor=colour, edgecolor="none", alpha=0.12, gid=f"{arm}.reach", zorder=1))
            cut = f"cut at z = {picture.working_height:.2f} m" if view == "top" else "silhouette"
            top = max(cells, key=lambda c: c.get_xy()[:, 1].max()).get_xy()
            labels.add((float(top[:, 0].mean()), float(top[:, 1].max())), f"{arm} reach map ({cut})", f"{arm}.reach",
                       color="#555555", va="top", ha="center")
    for r in picture.reaches:
        (u0, v0), (u1, v1) = P(r.lo), P(r.hi)
        colour = arm_colour[r.arms[0]] if len(r.arms) == 1 else "#8c8c8c"
        ax.add_patch(Rectangle((min(u0, u1), min(v0, v1)), abs(u1 - u0), abs(v1 - v0), facecolor=colour, alpha=0.10,
                               edgecolor=colour, linewidth=0.8, linestyle="--", gid=r.id, zorder=3))
        labels.add(((u0 + u1) / 2, max(v0, v1)), f"{r.id} ({', '.join(r.arms)})", r.id, color="#555555", va="top", ha="center")
    # furniture under objects; in the top view the lower under the higher, in the side view the farther under the nearer
    depth = {"top": lambda s: max(c[2] for c in s.corners), "side": lambda s: -s.center[1], "front": lambda s: -s.center[0]}[view]
    limits = _limits(picture, view)
    shown = [s for s in picture.solids if _within(limits, [P(c) for c in s.corners])]
    picture.shown_solids = [s.id for s in shown]
    under = covered(shown) if view == "top" else {}  # seen from above only, and of what the frame shows
    named = sum(s.movable for s in shown) <= LABELLED
    if not named:
        picture.warnings.append(f"{sum(s.movable for s in shown):,} objects in the picture: their names are left out (more than "
                                f"{LABELLED} would cover one another); `pmk show --around NAME` draws a part of the scene with "
                                "names (in SVG every object's element has its name as id all the same)")
    for s in sorted(shown, key=lambda s: (s.movable, depth(s))):
        outline = _hull([P(c) for c in s.corners])
        # add_artist, not add_patch: the frame's limits are set from _limits, and add_patch's
        # updating of the data limits was 0.9 s of a 2,000-object picture's 5.6 s (cProfile)
        ax.add_artist(Polygon(outline, closed=True, facecolor=OBJECT if s.movable else FURNITURE,
                              alpha=0.75 if s.movable else 0.45, edgecolor="#333333", linewidth=0.7, gid=s.id,
                              zorder=4 if s.movable else 2))
        over = under.get(s.id)
        if over:  # hidden from above by what stands on it: its outline over everything, its name under the other's
            ax.add_patch(Polygon(outline, closed=True, fill=False, edgecolor="#0b2545", linewidth=0.9, linestyle=(0, (2, 2)),
                                 gid=f"{s.id}.under", zorder=6))
        if s.movable and named:
            # the name of one under another a line below the other's, which is at the centre
            ax.annotate(f"{s.id} (under {over})" if over else s.id, P(s.center), xytext=(0, -8 if over else 0),
                        textcoords="offset points", in_layout=False, ha="center", va="center", fontsize=6.5, zorder=7,
                        gid=f"{s.id}.label", color="#0b2545")
        elif not s.movable:  # inside the bottom edge: a table's centre is where what stands on it is
            outline = [P(c) for c in s.corners]
            labels.add((P(s.center)[0], min(v for _u, v in outline)), s.id, s.id, ha="center", va="bottom", color="#5a4a2a")
    for p in picture.places:
        colour = OCCUPIED if p.occupied_by else FREE
        if view == "top":
            (u0, v0), (u1, v1) = P((p.x[0], p.y[0], p.z)), P((p.x[1], p.y[1], p.z))
            box = Rectangle((min(u0, u1), min(v0, v1)), abs(u1 - u0), abs(v1 - v0))
            at = (max(u0, u1), max(v0, v1))
        else:  # seen edge-on: a thin bar at the surface's height
            (u0, v0), (u1, _v1) = P((p.x[0], p.y[0], p.z)), P((p.x[1], p.y[1], p.z))
            box = Rectangle((min(u0, u1), v0), abs(u1 - u0), 0.006)
            at = (max(u0, u1) if view == "front" else min(u0, u1), v0 + 0.008)
        box.set(facecolor=colour, alpha=0.4, edgecolor=colour, linewidth=1.2, gid=p.id, zorder=5)
        ax.add_patch(box)
        labels.add(at, p.id + (f" ({', '.join(p.occupied_by)})" if p.occupied_by else ""), p.id, color=colour, va="bottom", ha="left")
    for e in picture.eyes:
        u, v = P(e.position)
        ax.plot([u], [v], marker="s", color=SENSOR, markersize=7, gid=e.id, zorder=6, linestyle="")
        low, high = e.range or (None, None)
        if high:
            ax.add_patch(Circle((u, v), high, fill=False, edgecolor=SENSOR, linestyle=":", linewidth=0.8, gid=f"{e.id}.range", zorder=1))
        span = f"{low or 0:g}-{high:g} m" if high else "range unknown"
        ax.text(u, v, f"  {e.id} ({span})", in_layout=False, fontsize=6.5, color=SENSOR, va="center", zorder=7, gid=f"{e.id}.label")
    for name, at in picture.bases:
        u, v = P(at)
        ax.plot([u], [v], marker="^" if view == "top" else "s", color="#000000", markersize=9, gid=name, zorder=6, linestyle="")
        ax.text(u, v, f"\n{name} (base)", in_layout=False, fontsize=7, ha="center", va="top", zorder=7, gid=f"{name}.label")
    steps = []  # (id, label): numbered on the picture, written out in the legend's column
    for k, a in enumerate(picture.arrows):
        (u0, v0), (u1, v1) = P(a.start), P(a.end)
        colour = STEP if a.kind == "step" else RELATION
        bend = 0.2 if a.kind == "step" else 0.1 * (1 + k // 2) * (-1) ** k  # arrows to targets in one line part
        ax.annotate("", xy=(u1, v1), xytext=(u0, v0), zorder=8, gid=a.id, in_layout=False,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.1, "shrinkA": 3, "shrinkB": 3,
                                "connectionstyle": f"arc3,rad={bend}"})
        # on the arc, near the target for a relation (two relations' labels then sit apart)
        f = 0.5 if a.kind == "step" else 0.7
        middle = _on_arc((u0, v0), (u1, v1), bend, f, flipped=view != "side")
        if a.kind == "step":
            number, _, _rest = a.label.partition(" ")
            _badge(ax, middle, number, f"{a.id}.number")
            steps.append((a.id, a.label))
        else:
            ax.text(*middle, a.label, in_layout=False, fontsize=6, color=colour, zorder=9, gid=f"{a.id}.label", ha="center",
                    bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    for mark_id, at, label in picture.marks:
        u, v = P(at)
        ax.plot([u], [v], marker="o", markersize=4, color=STEP, zorder=8, gid=mark_id, linestyle="")
        _badge(ax, (u, v), label.partition(" ")[0], f"{mark_id}.number", offset=len(steps))
        steps.append((mark_id, label))
    _frame(ax, picture, view)
    handles = [Patch(facecolor=FURNITURE, alpha=0.45, edgecolor="#333333", label="furniture"),
               Patch(facecolor=OBJECT, alpha=0.75, edgecolor="#333333", label="object"),
               Patch(facecolor=FREE, alpha=0.4, edgecolor=FREE, label="free placement region"),
               Patch(facecolor=OCCUPIED, alpha=0.4, edgecolor=OCCUPIED, label="occupied region (by what)")]
    handles += [Patch(facecolor=c, alpha=0.15, edgecolor=c, linestyle="--", label=f"reach of {arm}") for arm, c in arm_colour.items()]
    if any(len(r.arms) > 1 for r in picture.reaches):
        handles.append(Patch(facecolor="#8c8c8c", alpha=0.15, edgecolor="#8c8c8c", linestyle="--", label="reach of several arms"))
    if picture.eyes:
        handles.append(Line2D([], [], color=SENSOR, marker="s", linestyle=":", label="fixed sensor (range)"))
    if picture.bases:
        handles.append(Line2D([], [], color="#000000", marker="^", linestyle="", label="robot base"))
    if any(a.kind == "relation" for a in picture.arrows):
        handles.append(Line2D([], [], color=RELATION, marker=">", label="spatial relation"))
    steps.sort(key=lambda s: int(s[1].partition(" ")[0]))
    if steps:
        handles.append(Line2D([], [], color=STEP, marker=">", label="plan step (arm):"))
        handles += [Line2D([], [], linestyle="", label=label) for _id, label in steps]
    legend = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    legend.set_gid("legend")
    texts = legend.get_texts()
    for (step_id, _label), text in zip(steps, texts[len(handles) - len(steps):]):
        text.set_gid(f"{step_id}.label")


def _on_arc(a: tuple[float, float], b: tuple[float, float], bend: float, f: float, flipped: bool) -> tuple[float, float]:
    """The point at ``f`` along matplotlib's arc3 curve from a to b (a quadratic Bezier whose
    control point is the midpoint moved by ``bend`` times the chord turned right, on screen;
    ``flipped``: the first axis grows to the left)."""
    s = -1.0 if flipped else 1.0
    (x0, y0), (x1, y1) = (s * a[0], a[1]), (s * b[0], b[1])
    cx, cy = (x0 + x1) / 2 + bend * (y1 - y0), (y0 + y1) / 2 - bend * (x1 - x0)
    x = (1 - f) ** 2 * x0 + 2 * f * (1 - f) * cx + f ** 2 * x1
    y = (1 - f) ** 2 * y0 + 2 * f * (1 - f) * cy + f ** 2 * y1
    return s * x, y


def _badge(ax, at: tuple[float, float], number: str, gid: str, offset: int | None = None) -> None:
    """A step's number in a circle, where the step happens; a pick's beside its mark, turned
    around it from one pick to the next (two picks at one place stay readable)."""
    shift = (0, 0) if offset is None else ((8, 8), (-8, 8), (8, -8), (-8, -8))[offset % 4]
    ax.annotate(number, at, xytext=shift, textcoords="offset points", fontsize=7, color="white", in_layout=False,
                ha="center", va="center", zorder=10, gid=gid,
                bbox={"boxstyle": "circle,pad=0.2", "facecolor": STEP, "edgecolor": "none"})


class _Labels:
    """Labels that would sit on one another (the side view's regions on one surface, areas
    that project to one rectangle) are written once, joined."""

    def __init__(self, ax) -> None:
        self.ax = ax
        self.texts: dict[tuple[float, float], object] = {}

    def add(self, at: tuple[float, float], text: str, gid: str, **style) -> None:
        key = (round(at[0], 3), round(at[1], 3))
        if key in self.texts:
            shown = self.texts[key]
            shown.set_text(f"{shown.get_text()}, {text}")  # type: ignore[attr-defined]
            return
        self.texts[key] = self.ax.text(*at, text, in_layout=False, fontsize=6, zorder=7, gid=f"{gid}.label", **style)


def map_cells(reach_map, view: str, height: float) -> list[tuple]:
    """A reach map as world rectangles (four corners each) for a view: the voxels cut at
    ``height`` seen from above; seen from the side or the front, every voxel along the line
    of sight (its silhouette). Runs of voxels are merged, so a map is tens of shapes, not
    thousands of squares."""
    import numpy as np

    grid, r, (ox, oy, oz) = reach_map.grid(), reach_map.resolution, reach_map.origin
    if view == "top":
        k = int(np.floor((height - oz) / r))
        plane = grid[:, :, k] if 0 <= k < grid.shape[2] else np.zeros(grid.shape[:2], bool)
        corner = lambda a, b: (ox + a * r, oy + b * r, height)  # noqa: E731
    elif view == "side":
        plane = grid.any(axis=1)
        corner = lambda a, b: (ox + a * r, oy, oz + b * r)  # noqa: E731
    else:
        plane = grid.any(axis=0)
        corner = lambda a, b: (ox, oy + a * r, oz + b * r)  # noqa: E731
    out = []
    for a in range(plane.shape[0]):
        row = np.concatenate([[False], plane[a], [False]]).astype(np.int8)
        edges = np.flatnonzero(np.diff(row))
        for b0, b1 in zip(edges[::2], edges[1::2]):
            out.append((corner(a, b0), corner(a + 1, b0), corner(a + 1, b1), corner(a, b1)))
    return out


LABELLED = 150  # objects named on the picture at most: more would write over one another


def _limits(picture: Picture, view: str) -> tuple[float, float, float, float] | None:
    """(u0, u1, v0, v1) of the frame: around the furniture, regions, areas, objects, bases and
    reach maps (a sensor's range circle may leave it), or, with ``picture.around``, around
    those individuals only, ``picture.margin`` about them."""
    wanted = set(picture.around)

    def asked(name: str) -> bool:
        return not wanted or name in wanted

    points = [project(view, c) for s in picture.solids if asked(s.id) for c in s.corners]
    points += [project(view, p) for r in picture.reaches if asked(r.id) for p in (r.lo, r.hi)]
    points += [project(view, (x, y, p.z)) for p in picture.places if asked(p.id) for x in p.x for y in p.y]
    points += [project(view, e.position) for e in picture.eyes if asked(e.id)] + [project(view, b) for n, b in picture.bases if asked(n)]
    points += [project(view, c) for a, m in picture.maps if asked(f"{a}.reach") for quad in map_cells(m, view, picture.working_height)
               for c in quad]
    if not points:
        return None
    us, vs = [p[0] for p in points], [p[1] for p in points]
    pad = picture.margin if wanted else 0.05
    return min(us) - pad, max(us) + pad, min(vs) - pad, max(vs) + pad


def _within(limits, points: list[tuple[float, float]]) -> bool:
    """Whether a shape with these corners shows in the frame (any part of it)."""
    if limits is None:
        return True
    u0, u1, v0, v1 = limits
    return max(u for u, _ in points) >= u0 and min(u for u, _ in points) <= u1 and \
        max(v for _, v in points) >= v0 and min(v for _, v in points) <= v1


def _frame(ax, picture: Picture, view: str) -> None:
    """Axes in metres, equal scales, the limits of :func:`_limits`."""
    limits = _limits(picture, view)
    if limits:
        u0, u1, v0, v1 = limits
        ax.set_xlim(u0, u1) if view == "side" else ax.set_xlim(u1, u0)
        ax.set_ylim(v0, v1)
    ax.set_aspect("equal")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.set_xlabel("x (m): forward" if view == "side" else "y (m): to the robot's left")
    ax.set_ylabel("x (m): forward" if view == "top" else "z (m): up")


def _top(s) -> float:
    return max(c[2] for c in s.corners)


def _hull(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The convex hull of a box's projected corners (the outline a rotated box casts), by
    Andrew's monotone chain: eight points need no library."""
    pts = sorted(set((round(u, 9), round(v, 9)) for u, v in points))
    if len(pts) <= 2:
        return pts

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]
