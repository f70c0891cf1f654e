"""Interchangeable objects (docs/goals.md, "Which mug goes where"): a goal that puts two
identical mugs at two positions does not care which mug ends where, and a target scene from
perception or simulation rarely names them as the knowledge base does. Objects of the same
classes and size (within SIZE_TOLERANCE per side) that no placement region is tagged for, that
the goal does not keep and (in a goal file) names in no relation or region item, are matched
to the group's goal positions by the least total distance: an object already at a goal
position keeps it, and no object crosses another's way for nothing."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

from pmk_cli.planning.goals.reading import Item
from pmk_cli.situation.geometry import Quat, Vec3
from pmk_cli.situation.relations import Box
from pmk_cli.storage import terms as t
from pmk_cli.world.model import World

SIZE_TOLERANCE = 0.005  # m: two boxes of one product measured by perception differ by millimetres
EXACT_UP_TO = 7  # objects per group matched by trying every assignment (7! = 5,040); greedy above


def interchangeable(world: World, objects: list[str], everything: dict[str, Box], fixed: set[str]) -> list[list[str]]:
    """The groups (two or more objects each) that may trade goal positions."""
    groups: list[tuple[frozenset[str], tuple[float, ...], list[str]]] = []
    for obj in objects:
        term = world.object_term(obj)
        if obj in fixed or obj not in everything or world.tagged_regions(term):
            continue
        classes, size = frozenset(world.view.types(term)), tuple(sorted(everything[obj].size))
        for g_classes, g_size, members in groups:
            if g_classes == classes and max(abs(a - b) for a, b in zip(g_size, size)) <= SIZE_TOLERANCE:
                members.append(obj)
                break
        else:
            groups.append((classes, size, [obj]))
    return [members for _, _, members in groups if len(members) > 1]


@dataclass(frozen=True)
class Stranger:
    """An object of a target scene under a name the knowledge base does not know (a
    simulator's `mug_3`), with its class: one of the KB's objects of that class takes its place."""

    name: str
    cls: str
    centre: Vec3
    orientation: Quat
    size: Vec3 | None
    where: str


def stand_ins(world: World, strangers: list[Stranger], listed: set[str], everything: dict[str, Box], keep: list[str]) \
        -> tuple[dict[str, str], list[tuple[str, str]]]:
    """The scene's name -> the KB object that stands in for it: for each class, among the KB's
    objects of that class (or a subclass) that the scene does not list by name, that the goal
    does not keep and that no placement region is tagged for, the assignment of least total
    distance; and (where, message) for the classes that have too few."""
    out: dict[str, str] = {}
    problems: list[tuple[str, str]] = []
    by_class: dict[str, list[Stranger]] = {}
    for s in strangers:
        by_class.setdefault(s.cls, []).append(s)
    for cls, group in sorted(by_class.items()):
        of_class = sorted(i for i in everything if i not in listed and i not in out.values()
                          and cls.lower() in {t.local_name(c).lower() for c in world.view.types(world.resolve(i))})
        tagged = [i for i in of_class if world.tagged_regions(world.resolve(i))]
        kept = [i for i in of_class if i in keep and i not in tagged]
        candidates = [i for i in of_class if i not in tagged and i not in kept]
        if len(candidates) < len(group):
            ruled = []
            if tagged:
                ruled.append(f"{_names(tagged)} {'is' if len(tagged) == 1 else 'are'} of that class but placement regions are tagged "
                             f"for {'it' if len(tagged) == 1 else 'them'} (the class's `placement:` in the lab, or the object's "
                             "`regions:`): a tagged object goes to its regions, not to a target scene's position")
            if kept:
                ruled.append(f"the goal keeps {_names(kept)}")
            problems.append((group[0].where, f"the target scene has {len(group)} {cls} object{'s' if len(group) > 1 else ''} "
                                             f"the knowledge base does not name ({', '.join(s.name for s in group)}), and the KB "
                                             f"{len(candidates)} that may take their places{': ' + ', '.join(candidates) if candidates else ''}"
                                             + (f"; {'; '.join(ruled)}" if ruled else "")))
            continue
        chosen = assign(candidates, [s.centre for s in group], {i: everything[i].center for i in candidates})
        out.update({s.name: obj for s, obj in zip(group, chosen)})
    return out, problems


def _names(items: list[str], shown: int = 5) -> str:
    return ", ".join(items[:shown]) + (f" and {len(items) - shown} more" if len(items) > shown else "")


def assign(objects: list[str], goals: list[tuple[float, float, float]], at: dict[str, tuple[float, float, float]]) -> list[str]:
    """Which object takes each goal position (as many objects as positions, or more): the
    assignment of least total distance (every one tried up to EXACT_UP_TO objects, else the
    nearest pair first)."""

    def d(obj: str, p: tuple[float, float, float]) -> float:
        return sum((a - b) ** 2 for a, b in zip(at[obj], p)) ** 0.5

    if len(objects) <= EXACT_UP_TO:
        best = min(permutations(objects, len(goals)), key=lambda order: (round(sum(d(o, p) for o, p in zip(order, goals)), 9), order))
        return list(best)
    out: list[str | None] = [None] * len(goals)
    free = set(objects)
    for _, o, k in sorted((d(o, p), o, k) for o in objects for k, p in enumerate(goals)):
        if o in free and out[k] is None:
            out[k], free = o, free - {o}
    return [o for o in out if o is not None]


def match(world: World, items: list[Item], everything: dict[str, Box], keep: list[str], scene: bool) -> dict[str, str]:
    """goal name -> the object that will stand there, for every name whose object changes. An
    object that stands at one of its group's positions already (within the item's tolerance)
    keeps it, whatever millimetres another assignment would save: it need not move at all."""
    positions = {i.object: i for i in items if i.kind == "position"}
    fixed = set(keep) if scene else set(keep) | {n for i in items if i.kind != "position" for n in (i.object, i.target) if n}
    mapping: dict[str, str] = {}
    for group in interchangeable(world, sorted(positions), everything, fixed):
        there: dict[str, str] = {}  # goal name -> the object already at its position
        for name, obj in sorted(((n, o) for n in group for o in group), key=lambda no: _off(everything[no[1]].center, positions[no[0]])):
            if name not in there and obj not in there.values() and _off(everything[obj].center, positions[name]) <= positions[name].tolerance:
                there[name] = obj
        names = [n for n in group if n not in there]
        rest = [o for o in group if o not in there.values()]
        chosen = dict(zip(names, assign(rest, [positions[n].position for n in names], {o: everything[o].center for o in rest}))) \
            if names else {}  # type: ignore[misc]
        mapping.update({name: obj for name, obj in {**there, **chosen}.items() if name != obj})
    return mapping


def _off(centre, item: Item) -> float:
    """How far a box centre is from an item's position, on the worst axis (the tolerance's measure)."""
    return max(abs(a - b) for a, b in zip(centre, item.position))  # type: ignore[arg-type]


def renamed(items: list[Item], mapping: dict[str, str]) -> list[Item]:
    """The goal's items with each matched name replaced by its object."""
    from dataclasses import replace

    return [replace(i, object=mapping.get(i.object, i.object), target=mapping.get(i.target, i.target) if i.target else i.target)
            for i in items]
