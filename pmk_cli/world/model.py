"""The robots, arms, grippers, areas, regions and objects of the knowledge base, as values.

Every planning family (reach, feasibility, placement, constraints, perception) asks about the
same few things; they are read here from the materialised graph, so a robot or a gripper
described in an ontology file is seen exactly like the YuMi. Nothing about the IOC-Lab is
written in code: what a YuMiArm's payload is, the KB says (a class default the reasoner gave
every arm of that class).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

from pmk_cli.errors import NotFoundError, UsageError
from pmk_cli.situation.geometry import Vec3, aabb
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import Reader

if TYPE_CHECKING:
    from pmk_cli.kinematics.reachmap import ReachMap

ROBOT, ARM = t.pmk("Robot"), t.pmk("Arm")
PLACEMENT_REGION = t.pmk("PlacementRegion")
WSUBJECT = t.pmk("WSubject")
REACH_MAP = "reach map"  # what Arm.reaches names its kinematic reach by
GRAVITY = 9.81  # m/s^2, for the force that slides an object: friction x mass x g
T = TypeVar("T")


@dataclass(frozen=True)
class Area:
    """A reachability area: an axis-aligned box of the world; edges belong to it."""

    id: str
    lo: Vec3
    hi: Vec3

    def contains(self, p: Vec3) -> bool:
        lo, hi = self.lo, self.hi  # spelt out, not all(...) over a generator: every reach answer asks it of every area
        return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1] and lo[2] <= p[2] <= hi[2]


@dataclass(frozen=True)
class Gripper:
    id: str
    min_aperture: float | None
    max_aperture: float | None
    max_push_force: float | None


@dataclass(frozen=True)
class Arm:
    id: str
    term: str
    robot: str
    payload: float | None
    gripper: Gripper | None
    areas: tuple[Area, ...]
    reach_map: ReachMap | None = None  # its reach from its kinematics (a URDF), where the lab gives one

    def reaches(self, p: Vec3) -> list[str]:
        """What of this arm's reach contains point p: the ids of its areas, and "reach map" when
        its kinematic reach map does. The one reach decision every answer uses."""
        found = [a.id for a in self.areas if a.contains(p)]
        if self.reach_map is not None and self.reach_map.contains(p):
            found.append(REACH_MAP)
        return found


@dataclass(frozen=True)
class Robot:
    id: str
    term: str
    arms: tuple[Arm, ...]

    def arm(self, name: str) -> Arm:
        for a in self.arms:
            if name in (a.id, a.term, t.lexical(a.term)):
                return a
        raise NotFoundError(f"unknown arm '{name}' of robot {self.id}",
                            hint=f"its arms are: {', '.join(a.id for a in self.arms) or 'none'}")


@dataclass(frozen=True)
class Region:
    """A placement region: a rectangle on the top of its surface."""

    id: str
    term: str
    surface: str | None
    min_x: float
    max_x: float
    min_y: float
    max_y: float
    z: float | None  # the surface's top, None when the surface has no pose and size

    @property
    def centre(self) -> Vec3 | None:
        if self.z is None:
            return None
        return ((self.min_x + self.max_x) / 2, (self.min_y + self.max_y) / 2, self.z)


class World:
    """Typed look-ups over one open knowledge base, remembered while it is open (in its
    Reader's memo, so the server's World lives as long as its Reader)."""

    def __init__(self, view: Reader) -> None:
        self.view = view
        self.store = view.store

    @staticmethod
    def of(reader: Reader) -> World:
        """The reader's world model, built once."""
        return reader.memo("world", lambda: World(reader))

    def memo(self, key: object, make: Callable[[], T]) -> T:
        return self.view.memo(("world", key), make)

    # ---- robots and arms -------------------------------------------------------------
    def robot_terms(self) -> list[str]:
        return sorted({s for _, s in self.view.store.subjects(t.TYPE, ROBOT)})

    def robot(self, name: str | None) -> Robot:
        """The robot named, or the only one; a clear error when there are several."""
        return self.memo(("robot", name), lambda: self._find_robot(name))

    def _find_robot(self, name: str | None) -> Robot:
        if name is None:
            terms = self.robot_terms()
            if not terms:
                raise NotFoundError("the knowledge base has no robot",
                                    hint="describe one in a lab file (robots: with its arms, docs/lab-format.md) and assert with "
                                         "--lab FILE; or name a bundled lab (--lab ioc-lab), or an OWL file (--ontology)")
            if len(terms) > 1:
                raise UsageError(f"the knowledge base has {len(terms)} robots: {', '.join(t.local_name(r) for r in terms)}",
                                 hint="choose one with --robot")
            term = terms[0]
        else:
            term = self.view.resolve(name, "robot")
            if ROBOT not in self.view.types(term):
                raise NotFoundError(f"'{name}' is not a robot", hint=f"robots: {', '.join(t.local_name(r) for r in self.robot_terms()) or 'none'}")
        return self._robot(term)

    def _robot(self, term: str) -> Robot:
        arms = tuple(self._arm(a, term) for a in self.view.values(term, t.pmk("hasArm")))
        return Robot(t.local_name(term), term, arms)

    def robots(self, name: str | None) -> list[Robot]:
        """The robot named, or every robot (for questions that are about all arms)."""
        if name:
            return [self.robot(name)]
        return self.memo("robots", lambda: [self._robot(r) for r in self.robot_terms()])

    def arm(self, name: str) -> Arm:
        term = self.view.resolve(name, "arm")
        if ARM not in self.view.types(term):
            raise NotFoundError(f"'{name}' is not an arm", hint="arms: " + ", ".join(a.id for r in self.robots(None) for a in r.arms))
        robot = self.view.value(term, t.pmk("armOf"))
        return self._arm(term, robot or "")

    def _arm(self, term: str, robot: str) -> Arm:
        v = self.view
        gripper = v.value(term, t.pmk("hasGripper"))
        mapped = v.value(term, t.pmk("reachMap"))
        if mapped:  # imported only for an arm that has one: reads of box-area labs stay as fast
            from pmk_cli.kinematics.reachmap import ReachMap
        return Arm(t.local_name(term), term, t.local_name(robot), v.number(term, t.pmk("payload")),
                   self._gripper(gripper) if gripper else None,
                   tuple(a for a in (self._area(x) for x in v.values(term, t.pmk("reaches"))) if a),
                   ReachMap.from_json(str(t.value(mapped))) if mapped else None)

    def _gripper(self, term: str) -> Gripper:
        v = self.view
        return Gripper(t.local_name(term), v.number(term, t.pmk("minAperture")), v.number(term, t.pmk("maxAperture")),
                       v.number(term, t.pmk("maxPushForce")))

    def _area(self, term: str) -> Area | None:
        nums = [self.view.number(term, t.pmk(k)) for k in ("minX", "minY", "minZ", "maxX", "maxY", "maxZ")]
        if any(n is None for n in nums):
            return None
        return Area(t.local_name(term), (nums[0], nums[1], nums[2]), (nums[3], nums[4], nums[5]))  # type: ignore[arg-type]

    # ---- objects and regions -----------------------------------------------------------
    def resolve(self, name: str, what: str = "object") -> str:
        return self.view.resolve(name, what)

    def object_term(self, name: str) -> str:
        """The term of a physical object (the WSubject branch: what scenes assert); a clear
        error naming what it is instead (a region, an arm...), since only objects are
        picked, pushed, placed or reached."""
        term = self.resolve(name)
        types = self.view.types(term)
        if WSUBJECT in types:
            return term
        kinds = [(PLACEMENT_REGION, "a placement region", "ask `pmk query placement OBJECT` or `pmk reach --arm ARM --placement` about regions"),
                 (ARM, "an arm", "ask `pmk reach --arm ARM --placement` about what it reaches"),
                 (ROBOT, "a robot", "choose it with --robot")]
        for cls, kind, hint in kinds:
            if cls in types:
                break
        else:
            kind, hint = "not a physical object", "objects are what scenes assert (the WSubject branch)"
        raise UsageError(f"'{name}' is {kind}, not an object: regions, arms, robots and sensors are ontology "
                         "knowledge, not things to manipulate", hint=hint)

    def centre(self, term: str) -> Vec3 | None:
        pose = self.view.pose(term)
        return pose[0] if pose else None

    def top(self, term: str) -> float | None:
        """The height of an object's top face (the max z of its world AABB)."""
        pose, size = self.view.pose(term), self.view.size(term)
        if not pose or not size:
            return None
        return aabb(pose[0], size, pose[1])[1][2]

    def region(self, term: str) -> Region | None:
        return self.memo(("region", term), lambda: self._region(term))

    def _region(self, term: str) -> Region | None:
        v = self.view
        nums = [v.number(term, t.pmk(k)) for k in ("minX", "maxX", "minY", "maxY")]
        if any(n is None for n in nums):
            return None
        surface = v.value(term, t.pmk("onSurface"))
        return Region(t.local_name(term), term, t.local_name(surface) if surface else None,
                      *nums, self.top(surface) if surface else None)  # type: ignore[arg-type]

    def regions(self) -> list[Region]:
        terms = self.memo("regions", lambda: sorted({s for _, s in self.view.store.subjects(t.TYPE, PLACEMENT_REGION)}))
        return [r for r in (self.region(x) for x in terms) if r]

    def tagged_regions(self, obj: str) -> list[Region]:
        return [r for r in (self.region(x) for x in self.view.values(obj, t.pmk("hasPlacementRegion"))) if r]


def metres(x: float) -> str:
    """A length as people write it: 0.10, 0.05, 0.006, -0.35 (two decimals unless it has more)."""
    if not math.isfinite(x):  # nan, inf, -inf
        return str(x)
    return f"{x:.2f}" if abs(x - round(x, 2)) < 1e-9 else f"{x:g}"


def fmt(x: float, unit: str) -> str:
    """A figure with its unit: lengths as :func:`metres`, others as few digits as they need."""
    return f"{metres(x) if unit == 'm' else f'{x:g}'} {unit}"
