"""What each goal object must end as (docs/goals.md): a goal's items, checked against the
knowledge base and turned into one :class:`Want` per object: a resting place (support, on or
inside, box centre and orientation) for a position, a region, or a support whose spot is
chosen when the object goes there. The search (:mod:`search`) and the PDDL problem
(:mod:`build`) both plan to these.

A target scene's positions float or sink by millimetres: each is snapped to the resting place
within its tolerance, lowest first, so a plate's position on another plate's goal rests on
that plate's goal box. A target scene's relations are read from those resting places, so they
are the relations the plan makes (a banana sunk 2 mm into the table is on it, not inside it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.errors import InputError, NotFoundError, PmkError, UsageError
from pmk_cli.errors import Problem as Trouble
from pmk_cli.planning.goals.matching import Stranger, match, renamed, stand_ins
from pmk_cli.planning.goals.orient import difference, level
from pmk_cli.planning.goals.places import Extent, resting_support
from pmk_cli.planning.goals.reading import DEFAULT_ANGLE, DEFAULT_TOLERANCE, Goal, Item
from pmk_cli.planning.goals.state import State, half_of
from pmk_cli.situation.geometry import Quat, Vec3
from pmk_cli.situation.layout import frame_pose
from pmk_cli.situation.relations import Box, relations
from pmk_cli.world.model import World


@dataclass
class Want:
    """Where one object must end."""

    obj: str
    items: list[Item] = field(default_factory=list)
    centre: Vec3 | None = None  # its box centre, resting (a position item's, snapped); None: chosen when it goes
    orientation: Quat | None = None  # the goal's; None: it keeps its own (turned about the vertical where needed)
    angle: float = DEFAULT_ANGLE
    tolerance: float = DEFAULT_TOLERANCE
    support: str | None = None  # what it rests on or in
    how: str = "on"  # "on" | "inside"
    region: str | None = None  # a placement region it must occupy

    def describe(self) -> str:
        return "; ".join(i.describe() for i in self.items)


@dataclass
class Wants:
    wants: dict[str, Want]
    read: list[object]  # the goal's items as read (a target scene's as made from it)
    matched: dict[str, str]  # goal name -> the interchangeable object that takes its place
    reasons: list[str]  # why some item cannot be met, found before searching


def initial(world: World) -> tuple[State, dict[str, Vec3], dict[str, str]]:
    """The boxes now, which are movable and which containers (by the KB's classes), each
    object's size and symmetry (its class's `symmetry:`, "box" by default)."""
    from pmk_cli.planning.pddl import MOVABLE
    from pmk_cli.situation.layout import boxes
    from pmk_cli.storage import terms as t

    everything = {b.id: b for b in boxes(world.store)}
    members = {cls: {s for _, s in world.store.subjects(t.TYPE, cls)} for cls in (MOVABLE, t.pmk("Container"))}  # one query each
    movable = {i for i in everything if world.resolve(i) in members[MOVABLE]}
    containers = {i for i in everything if world.resolve(i) in members[t.pmk("Container")]}
    return State(everything, movable, containers), {i: b.size for i, b in everything.items()}, Symmetries(world)


class Symmetries(dict):
    """Each object's symmetry (its class's `symmetry:`, "box" by default), read when asked:
    a KB with 1,000 bystanders asks for the few objects a goal moves (reading them all cost
    0.34 s of a 0.6 s command)."""

    def __init__(self, world: World) -> None:
        super().__init__()
        self.world = world

    def __missing__(self, obj: str) -> str:
        from pmk_cli.world.objects import target

        self[obj] = found = target(self.world, obj).symmetry or "box"
        return found

    def get(self, obj, default=None):  # type: ignore[override]
        return self[obj]


def check_names(world: World, goal: Goal, items: list[Item], containers: set[str]) -> None:
    """Every name the goal uses is known, and each is what the item needs (a region, an
    object, a container to be inside); every problem at once, with its line; exit 2."""
    problems: list[Trouble] = []

    def check(where: str, line: int | None, ask) -> None:
        try:
            ask()
        except PmkError as exc:
            problems.append(Trouble(goal.file, f"line {line}" if line else "", where, exc.message + (f" ({exc.hint})" if exc.hint else "")))

    def region(item: Item) -> None:
        if world.region(world.resolve(item.target, "region")) is None:  # type: ignore[arg-type]
            raise UsageError(f"'{item.target}' is not a placement region", hint="`pmk list regions` lists them")

    def container(item: Item) -> None:
        world.resolve(item.target, "object")  # type: ignore[arg-type]
        if item.target not in containers:
            raise UsageError(f"{item.target} is not a container: nothing goes inside it",
                             hint=f"put {item.object} on it instead, or give its class parent: Container in the lab")

    for item in items:
        check(item.where, item.line, lambda: world.object_term(item.object))
        if item.kind == "region":
            check(item.where, item.line, lambda: region(item))
        elif item.kind == "on":
            check(item.where, item.line, lambda: world.resolve(item.target, "object"))  # type: ignore[arg-type]
        elif item.kind == "inside":
            check(item.where, item.line, lambda: container(item))
    for k, ident in enumerate(goal.keep):
        check(f"keep[{k}]", (goal.keep_lines + [None] * len(goal.keep))[k], lambda: world.object_term(ident))
    if problems:
        raise InputError(problems, hint="names are the knowledge base's: `pmk list objects`, `pmk list regions`")


def snap(items: list[Item], state: State, sizes: dict[str, Vec3]) -> tuple[dict[str, tuple[str, str, Vec3]], list[str]]:
    """Each position item's resting place (support, "on"|"inside", centre), lowest first, so
    that a position on another goal position rests on that one's box there; and why an item has
    none. An object with a position goal supports nothing where it stands now."""
    halves = {i.object: half_of(sizes[i.object], i.orientation or state.boxes[i.object].orientation)
              for i in items if i.kind == "position" and i.object in state.boxes}
    positions = sorted((i for i in items if i.kind == "position" and i.object in halves),
                       key=lambda i: i.position[2] - halves[i.object][2])  # type: ignore[index]
    supports = {k: e for k, e in state.extents.items() if k not in halves}
    out, reasons = {}, []
    for item in positions:
        half = halves[item.object]
        rest = resting_support(item.position, half, supports, item.tolerance, state.containers)  # type: ignore[arg-type]
        if rest is None:
            x, y, z = item.position  # type: ignore[misc]
            near = resting_support(item.position, half, supports, 10.0, state.containers)  # type: ignore[arg-type]
            where = f"; the nearest resting place is on {near[0]} at z = {near[2][2]:.3f}, beyond the tolerance of {item.tolerance:g} m" \
                if near else "; nothing is under it"
            reasons.append(f"{item.describe()}: nothing to rest on there ({item.object}'s box would float at ({x:.2f}, {y:.2f}, {z:.2f}){where})")
            continue
        out[item.object] = rest
        supports[item.object] = Extent.at(rest[2], half)
    return out, reasons


def target_scene(world: World, goal: Goal, state: State, sizes: dict[str, Vec3], furniture: set[str]) \
        -> tuple[list[Item], dict[str, str], list[object]]:
    """A target scene's items: each object's box centre and orientation (in the world frame),
    with the interchangeable objects matched to them first; then the on and inside relations
    the resting places give."""
    from pmk_cli.situation.geometry import compose

    sc = goal.scene
    assert sc is not None
    pose = frame_pose(world.view, sc.frame)
    if pose is False:
        raise UsageError(f"unknown frame '{sc.frame}' in the target scene", hint="use 'world' or a sensor's id")
    items, names, strangers, problems = [], [], [], []
    for o, item in zip(sc.objects, goal.items):
        centre, q = compose(pose, (o.position, o.orientation)) if pose else (o.position, o.orientation)
        try:
            world.object_term(o.id)
        except NotFoundError as exc:
            if goal.match == "class" and o.cls:  # a simulator's name: one of the KB's objects of its class stands in
                strangers.append(Stranger(o.id, o.cls, centre, q, o.size, item.where))
                continue
            problems.append(Trouble(goal.file, item.where, "id", f"{exc.message}; a name the KB does not know needs `class:` "
                                                                   "to be matched to one of its objects (with --match class)"))
            continue
        items.append(Item("position", o.id, position=centre, tolerance=item.tolerance, orientation=level(q),
                          angle_tolerance=item.angle_tolerance, where=item.where))
        names.append(o.id)
    stand, troubles = stand_ins(world, strangers, set(names), state.boxes, goal.keep)
    for s in (s for s in strangers if s.name in stand):
        first = goal.items[0]
        items.append(Item("position", stand[s.name], position=s.centre, tolerance=first.tolerance, orientation=level(s.orientation),
                          angle_tolerance=first.angle_tolerance, where=s.where))
        names.append(s.name)
    problems += [Trouble(goal.file, where, "class", message) for where, message in troubles]
    if problems:
        raise InputError(problems, hint="the target scene's objects are the knowledge base's (`pmk list objects`), or of its classes")
    mapping = match(world, items, state.boxes, goal.keep, scene=True) if goal.match == "class" else {}
    read = [{**i.text(), "object": n} for i, n in zip(items, names)]  # type: ignore[dict-item]
    items = renamed(items, mapping)
    mapping = {n: i.object for n, i in zip(names, items) if n != i.object}  # the scene's name -> the object at its place
    rests, _ = snap(items, state, sizes)  # the reasons come again from wanted()
    # the relations the resting places give, as relations.md decides them on those boxes (a
    # plate wider than the bowl it covers rests on it, and is not `on` it)
    placed = {i.object: Box(i.object, rests[i.object][2], sizes[i.object], i.orientation or state.boxes[i.object].orientation)
              for i in items if i.object in rests}
    around = [b for i, b in state.boxes.items() if i not in placed]
    facts = {(f.subject, f.relation, f.object) for f in relations(list(placed.values()) + around) if f.subject in placed}
    for item in list(items):
        if item.object in rests:
            support, how, _centre = rests[item.object]
            if (item.object, how, support) in facts:
                items.append(Item(how, item.object, support, where="the target scene"))
    named = {o: n for n, o in mapping.items()}  # the relations as the scene names its objects
    read += [[named.get(i.object, i.object), i.kind, named.get(i.target, i.target)] for i in items if i.kind in ("on", "inside")]
    return items, mapping, read


def wanted(world: World, goal: Goal, state: State, sizes: dict[str, Vec3], symmetry: dict[str, str]) -> Wants:
    """One Want per goal object, from the goal's items (a target scene's, made here)."""
    furniture = set(state.furniture)
    check_names(world, goal, [] if goal.scene is not None else goal.items, state.containers)
    mapping: dict[str, str] = {}
    read = [i.text() for i in goal.items]
    if goal.scene is not None:
        goal.items, mapping, read = target_scene(world, goal, state, sizes, furniture)
    elif goal.match == "class":
        mapping = match(world, goal.items, state.boxes, goal.keep, scene=False)
        goal.items = renamed(goal.items, mapping)
    missing = sorted({i.object for i in goal.items} - set(state.boxes))
    if missing:
        raise NotFoundError(f"{', '.join(missing)} has no pose and size in the knowledge base: the goal cannot place it",
                            hint="assert a scene that puts it somewhere first")
    rests, reasons = snap(goal.items, state, sizes)
    wants: dict[str, Want] = {}
    for item in goal.items:
        w = wants.setdefault(item.object, Want(item.object))
        w.items.append(item)
        if item.kind == "position":
            w.tolerance, w.angle, w.orientation = item.tolerance, item.angle_tolerance, item.orientation
            if item.object in rests:
                w.support, w.how, w.centre = rests[item.object]
        elif item.kind == "region":
            w.region = item.target
        elif w.centre is None:
            w.support, w.how = item.target, item.kind
    reasons += _crowded(wants, state, sizes) + _too_wide(wants, state, sizes)
    for w in wants.values():  # a position's resting place and a relation must agree
        for item in w.items:
            if item.kind in ("on", "inside") and w.centre is not None and (w.support, w.how) != (item.target, item.kind) \
                    and item.where != "the target scene":
                reasons.append(f"{w.describe()}: the position rests {w.how} {w.support}, not {item.kind} {item.target}")
    return Wants(wants, read, mapping, reasons)


def _crowded(wants: dict[str, Want], state: State, sizes: dict[str, Vec3]) -> list[str]:
    """Goal positions whose boxes would overlap (by more than the relations' tolerance), the one
    neither resting on nor in the other: both cannot hold."""
    placed = {o: Extent.at(w.centre, half_of(sizes[o], w.orientation or state.boxes[o].orientation))
              for o, w in wants.items() if w.centre is not None}
    out = []
    names = sorted(placed)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if wants[a].support == b or wants[b].support == a or not placed[a].overlaps(placed[b]):
                continue
            depth = [min(placed[a].hi[k], placed[b].hi[k]) - max(placed[a].lo[k], placed[b].lo[k]) for k in range(3)]
            out.append(f"{wants[a].describe()} and {wants[b].describe()}: both cannot hold, their boxes there would overlap "
                       f"by {depth[0]:.3f} x {depth[1]:.3f} x {depth[2]:.3f} m (x, y, z)")
    return out


def _too_wide(wants: dict[str, Want], state: State, sizes: dict[str, Vec3]) -> list[str]:
    """`on X` items whose object's footprint cannot lie within X's top, turned as it may be
    (relations.md: `on` needs the footprint within): the item could never hold."""
    out = []
    for obj, w in wants.items():
        for item in w.items:
            if item.kind != "on" or item.where == "the target scene" or item.target not in state.extents:
                continue
            h = half_of(sizes[obj], w.orientation or state.boxes[obj].orientation)
            top = state.extents[item.target]
            mine, theirs = sorted((2 * h[0], 2 * h[1])), sorted((top.hi[0] - top.lo[0], top.hi[1] - top.lo[1]))
            if mine[0] > theirs[0] + 2 * 0.01 or mine[1] > theirs[1] + 2 * 0.01:
                out.append(f"{item.describe()}: {obj}'s footprint ({mine[1]:.3f} x {mine[0]:.3f} m) is larger than {item.target}'s top "
                           f"({theirs[1]:.3f} x {theirs[0]:.3f} m): on needs it within (docs/relations.md)")
    return out


def holds(w: Want, boxes: dict[str, Box], state: State, symmetry: str, regions) -> bool:
    """Whether every item about the object holds in these boxes."""
    box = boxes[w.obj]
    for item in w.items:
        if item.kind == "region":
            r = regions[item.target]
            e = Extent.of(box)
            if not (state.support(w.obj) or ("", ""))[0] == r.surface or not (
                    min(e.hi[0], r.max_x) - max(e.lo[0], r.min_x) > 0.01 and min(e.hi[1], r.max_y) - max(e.lo[1], r.min_y) > 0.01):
                return False
        elif item.kind == "position":
            goal = w.centre or item.position
            if max(abs(a - b) for a, b in zip(box.center, goal)) > item.tolerance + 1e-9:  # type: ignore[arg-type]
                return False
            if item.orientation is not None and difference(box.orientation, item.orientation, box.size, symmetry) > item.angle_tolerance:
                return False
        else:
            facts = {(f.subject, f.relation, f.object) for f in relations([box, boxes[item.target]])}  # type: ignore[index]
            if (w.obj, item.kind, item.target) not in facts:
                return False
    return True
