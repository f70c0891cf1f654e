"""What a picture shows, as plain values in world coordinates: nothing here draws.

Every value comes from the function the commands answer with: the boxes the situation is
computed from (situation.layout), the occupancy `pmk query placement` reports, the arms' areas
of `pmk reach`, the sensors of `pmk query perception`, the stored relations of `pmk query
spatial` and the steps of `pmk plan`. So a picture never disagrees with an answer.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.perception.sensors import SENSOR, describe
from pmk_cli.planning.plan import plan as make_plan
from pmk_cli.situation.geometry import Vec3, rotate, rpy_of
from pmk_cli.situation.layout import boxes
from pmk_cli.situation.query import stored_facts
from pmk_cli.situation.relations import RELATIONS
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import KB, opened
from pmk_cli.world.model import World
from pmk_cli.world.objects import occupants

MOVABLE = t.pmk("MovableObject")


@dataclass(frozen=True)
class Solid:
    """An object or a piece of furniture: its box's eight corners in the world."""

    id: str
    cls: str
    movable: bool
    center: Vec3
    corners: tuple[Vec3, ...]


@dataclass(frozen=True)
class Place:
    """A placement region: its rectangle, the height of its surface, what occupies it."""

    id: str
    surface: str | None
    x: tuple[float, float]
    y: tuple[float, float]
    z: float
    occupied_by: tuple[str, ...]


@dataclass(frozen=True)
class Reach:
    """A reachability area (a box of the world) and the arms that reach into it."""

    id: str
    lo: Vec3
    hi: Vec3
    arms: tuple[str, ...]


@dataclass(frozen=True)
class Eye:
    """A fixed sensor: where it is and how far it sees."""

    id: str
    position: Vec3
    range: tuple[float | None, float | None] | None


@dataclass(frozen=True)
class Arrow:
    """From one point to another with a label: a spatial relation, or a plan's step."""

    id: str
    start: Vec3
    end: Vec3
    label: str
    kind: str  # "relation" or "step"


@dataclass
class Picture:
    solids: list[Solid] = field(default_factory=list)
    places: list[Place] = field(default_factory=list)
    reaches: list[Reach] = field(default_factory=list)
    eyes: list[Eye] = field(default_factory=list)
    bases: list[tuple[str, Vec3]] = field(default_factory=list)  # each robot's base (its pose, else the world origin)
    maps: list[tuple[str, object]] = field(default_factory=list)  # (arm, its ReachMap): drawn cut at working_height / as a silhouette
    working_height: float = 0.0  # where the top view cuts the reach maps: the placement regions' surfaces
    arrows: list[Arrow] = field(default_factory=list)
    marks: list[tuple[str, Vec3, str]] = field(default_factory=list)  # (id, where, label): a plan's picks
    around: list[str] = field(default_factory=list)  # the individuals the frame is drawn around (`pmk show --around`), none: all
    margin: float = 0.1  # m about them
    shown_solids: list[str] | None = None  # the solids drawn in the frame, once drawn
    plan: dict[str, object] | None = None  # `pmk plan`'s answer, when one was asked for
    planned: bool | None = None  # whether `pmk plan` found one (an empty plan, when the goal holds, is one)
    warnings: list[str] = field(default_factory=list)

    @property
    def answer(self) -> bool | None:
        """None without a plan asked for; else whether there is one (exit 1 when not)."""
        return None if self.plan is None else self.planned

    @property
    def drawn(self) -> list[str]:
        """The individuals the picture shows: all of :meth:`ids`, but with ``around`` only those
        drawn in its frame (draw.py fills ``shown_solids`` when it draws)."""
        if self.shown_solids is None:
            return self.ids()
        hidden = {s.id for s in self.solids} - set(self.shown_solids)
        return [i for i in self.ids() if i not in hidden]

    def ids(self) -> list[str]:
        """Every drawn individual's name (an arm's reach map is `ARM.reach`)."""
        return sorted({*(s.id for s in self.solids), *(p.id for p in self.places), *(r.id for r in self.reaches),
                       *(e.id for e in self.eyes), *(b for b, _ in self.bases), *(f"{a}.reach" for a, _ in self.maps)})


def gather(path: KB, obj: str | None = None, plan: tuple[str, str, str] | None = None, robot: str | None = None,
           goal: str | bytes | None = None) -> Picture:
    """The picture of the knowledge base now; with ``obj``, its spatial relations as arrows;
    with ``plan`` (task, object, region), the plan's steps."""
    with opened(path) as reader:
        world = World.of(reader)
        picture = Picture()
        picture.solids = [_solid(world, b) for b in boxes(reader.store)]
        occupied = occupants(world)
        picture.places = [Place(r.id, r.surface, (r.min_x, r.max_x), (r.min_y, r.max_y), r.z if r.z is not None else 0.0,
                                tuple(occupied.get(r.id, []))) for r in world.regions()]
        picture.reaches = _reaches(world, robot)
        picture.maps = [(arm.id, arm.reach_map) for r in world.robots(robot) for arm in r.arms if arm.reach_map is not None]
        heights = sorted(p.z for p in picture.places)
        picture.working_height = heights[len(heights) // 2] if heights else 0.0
        picture.eyes = _eyes(world)
        picture.bases = [(r.id, _base(world, r.term)) for r in world.robots(robot)]
        if obj:
            picture.arrows = _relations(world, world.object_term(obj), picture)
        if plan:
            _steps(world, picture, *plan, robot)
        elif goal:
            goal_steps(world, picture, goal, robot)
    return picture


def covered(solids: list[Solid], share: float = 0.5) -> dict[str, str]:
    """Each movable object over which another stands, covering more than ``share`` of its
    footprint (a box stacked on an equal box): seen from above it would be hidden, so the top
    view outlines it and names both. The lowest of those over it is named."""
    import numpy as np

    movable = [s for s in solids if s.movable]
    if len(movable) < 2:
        return {}
    c = np.array([s.corners for s in movable], dtype=float)  # (n, 8, 3)
    lo, hi = c.min(axis=1), c.max(axis=1)
    area = np.prod(hi[:, :2] - lo[:, :2], axis=1)
    out: dict[str, str] = {}
    at = {m.id: k for k, m in enumerate(movable)}
    for start in range(0, len(movable), 256):  # bounded memory: 256 x n
        a = slice(start, start + 256)
        common = np.prod(np.clip(np.minimum(hi[a, None, :2], hi[None, :, :2]) - np.maximum(lo[a, None, :2], lo[None, :, :2]), 0, None), axis=2)
        over = (common > share * area[a, None]) & (lo[None, :, 2] >= hi[a, None, 2] - 0.01)  # (below, above) pairs
        for i, j in zip(*np.nonzero(over)):
            k = start + int(i)
            best = out.get(movable[k].id)
            if best is None or lo[int(j), 2] < lo[at[best], 2]:
                out[movable[k].id] = movable[int(j)].id
    return out


def _solid(world: World, box) -> Solid:
    term = world.resolve(box.id)
    classes = world.view.asserted_types(term)
    half = [s / 2 for s in box.size]
    corners = tuple(tuple(c + d for c, d in zip(box.center, rotate(box.orientation, (sx * half[0], sy * half[1], sz * half[2]))))
                    for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1))
    return Solid(box.id, t.local_name(classes[0]) if classes else "", MOVABLE in world.view.types(term), box.center,
                 corners)  # type: ignore[arg-type]


def _reaches(world: World, robot: str | None) -> list[Reach]:
    arms: dict[str, list[str]] = {}
    found = {}
    for r in world.robots(robot):
        for arm in r.arms:
            for area in arm.areas:
                found[area.id] = area
                arms.setdefault(area.id, []).append(arm.id)
    return [Reach(a.id, a.lo, a.hi, tuple(sorted(arms[a.id]))) for a in sorted(found.values(), key=lambda a: a.id)]


def _eyes(world: World) -> list[Eye]:
    out = []
    for s in sorted({s for _, s in world.store.subjects(t.TYPE, SENSOR)}):
        pose = world.view.pose(s)
        if pose and world.view.value(s, t.pmk("mountedOn")) is None:  # a mounted one moves with its arm
            desc = describe(world, s)
            out.append(Eye(t.local_name(s), pose[0], tuple(desc["range"]) if desc["range"] else None))  # type: ignore[arg-type]
    return out


def _base(world: World, term: str) -> Vec3:
    """A robot's base: its pose, else the world's origin (a lab's world is its robot's base
    frame, as the IOC-Lab's is the YuMi's)."""
    pose = world.view.pose(term)
    return pose[0] if pose else (0.0, 0.0, 0.0)


def _relations(world: World, term: str, picture: Picture) -> list[Arrow]:
    """The object's stored relations to the others, one arrow per other object (its labels
    joined: "left, above")."""
    centres = {s.id: s.center for s in picture.solids}
    name = t.local_name(term)
    by_other: dict[str, list[str]] = {}
    for _s, p, o in stored_facts(world.store, {t.pmk(r) for r in RELATIONS}, subject=term):
        by_other.setdefault(t.local_name(o), []).append(t.local_name(p))
    return [Arrow(f"{name}-{other}", centres[name], centres[other], ", ".join(sorted(rels)), "relation")
            for other, rels in sorted(by_other.items()) if other in centres and name in centres]


def _steps(world: World, picture: Picture, task: str, obj: str, to: str, robot: str | None) -> None:
    """The plan `pmk plan` gives, as numbered marks (picks) and arrows (places and pushes)
    from where the object is at that step to the region it ends on."""
    answer = make_plan(world.view, task, obj, to, robot)
    _draw_plan(picture, answer, f"{task} {obj} to {to}")


def goal_steps(world: World, picture: Picture, goal: str | bytes, robot: str | None) -> None:
    """The plan `pmk plan --goal` gives, drawn as a task's is: each place and push an arrow to
    the position the object ends at."""
    from pmk_cli.planning.plan import plan_goal

    _draw_plan(picture, plan_goal(world.view, goal, robot), f"the goal {goal if isinstance(goal, str) else ''}".rstrip())


def _draw_plan(picture: Picture, answer, what: str) -> None:
    picture.plan = answer.data  # type: ignore[assignment]
    picture.planned = answer.answer is not False
    if answer.answer is False:
        picture.warnings.append(f"no plan for {what}: " + "; ".join(answer.data.get("reasons", [])))  # type: ignore[union-attr]
        return
    where = {s.id: s.center for s in picture.solids}
    turned: dict[str, list[float]] = {}  # object -> the orientation its last step left it in
    regions = {p.id: p for p in picture.places}
    for k, step in enumerate(answer.data["plan"], 1):  # type: ignore[index]
        thing, arm, goal = step["object"], step["arm"], step.get("to")
        if thing not in where:
            continue
        if step["action"] in ("pick", "pick-off") or (goal not in regions and "position" not in step):
            picture.marks.append((f"step{k}", where[thing], f"{k} {step['action']} {thing} ({arm})"))
            continue
        if "position" in step:
            end = tuple(step["position"])
        else:
            region = regions[goal]
            end = ((region.x[0] + region.x[1]) / 2, (region.y[0] + region.y[1]) / 2, region.z)
        label = f"{k} {step['action']} {thing} {step.get('from') or ''} -> {goal} ({arm})".replace("  ", " ")
        q = step.get("orientation")
        if q is not None and turned.get(thing, [0.0, 0.0, 0.0, 1.0]) != q and abs(q[3]) < 0.9999:  # a goal's turn, said
            roll, pitch, yaw = rpy_of(q)
            label += f", turned to rpy ({roll:.2f}, {pitch:.2f}, {yaw:.2f})"
        if q is not None:
            turned[thing] = q
        picture.arrows.append(Arrow(f"step{k}", where[thing], end, label, "step"))
        where[thing] = end
