"""Orientations of a box, and turning it with a parallel gripper (docs/goals.md, "Orientation").

A box is the same box under its own symmetries: a half-turn about any of its axes, any
rotation that maps its extents onto themselves (a cube's quarter-turns), and for a class with
``symmetry: cylinder`` any turn about its own z. Two orientations are the same box within a
tolerance when each of the box's axes, as the one orientation points it, has an axis of the
same extent in the other within that angle.

A parallel gripper closes along one of the object's own axes (:func:`closing_axes`). Held, the
object can turn about that axis (the wrist rolls) and about the vertical (the arm turns it), and
nothing else: so the closing axis keeps its elevation from the pick to the place. A turn no
grasp can make in one go is made in two, through a resting pose put down on a free spot (a
regrasp, :func:`turn`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import permutations, product

from pmk_cli.situation.geometry import Quat, Vec3, quat_mul, rotation_matrix

AXES = "xyz"
ELEVATION_TOLERANCE = 0.05  # |vertical component| of the closing axis, kept within this from pick to place
SAME_SIDE = 0.002  # m: a grasp part this close to a box extent spans the object across it
CYLINDER_STEPS = 72  # turns about a cylinder's own z tried (5 degrees apart)


def matrix(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    return rotation_matrix(q)


def axis(q: Quat, k: int) -> Vec3:
    """Where the box's own axis k points in the world."""
    m = rotation_matrix(q)
    return (m[0][k], m[1][k], m[2][k])


def from_matrix(m) -> Quat:
    """The unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = math.sqrt(trace + 1.0) * 2
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    n = math.sqrt(sum(v * v for v in q))
    q = tuple(v / n for v in q)
    return q if q[3] >= 0 else tuple(-v for v in q)  # type: ignore[return-value]


def about(vector: Vec3, angle: float) -> Quat:
    n = math.sqrt(sum(v * v for v in vector)) or 1.0
    s = math.sin(angle / 2) / n
    return (vector[0] * s, vector[1] * s, vector[2] * s, math.cos(angle / 2))


def yaw(angle: float) -> Quat:
    return about((0.0, 0.0, 1.0), angle)


def _self_maps(size: Vec3) -> list[tuple[tuple[int, int, int], tuple[int, int, int]]]:
    """The rotations that map the box onto itself, as (permutation, signs) of its own axes:
    the half-turns always, a cube's quarter-turns too (extents equal within 2 mm)."""
    out = []
    for perm in permutations(range(3)):
        if any(abs(size[perm[k]] - size[k]) > SAME_SIDE for k in range(3)):
            continue
        for signs in product((1, -1), repeat=3):
            m = [[0.0] * 3 for _ in range(3)]
            for k in range(3):
                m[perm[k]][k] = float(signs[k])
            if _det(m) > 0:
                out.append((perm, signs))
    return out


def equivalents(q: Quat, size: Vec3, symmetry: str = "box") -> list[Quat]:
    """The orientations that give the same box as ``q`` (finitely many: a cylinder's turns
    about its z are sampled every 5 degrees)."""
    out = []
    turns = [yaw(2 * math.pi * k / CYLINDER_STEPS) for k in range(CYLINDER_STEPS)] if symmetry == "cylinder" else [(0.0, 0.0, 0.0, 1.0)]
    for perm, signs in _self_maps(size):
        m = [[0.0] * 3 for _ in range(3)]
        for k in range(3):
            m[perm[k]][k] = float(signs[k])
        s = from_matrix(m)
        for turn in turns:
            out.append(quat_mul(quat_mul(q, s), turn))
    return out


def difference(a: Quat, b: Quat, size: Vec3, symmetry: str = "box") -> float:
    """The angle (radians) between two orientations of a box, up to its symmetries: the
    largest angle between an axis of one and the matching axis of the other, for the
    symmetric copy of ``b`` closest to ``a``."""
    best = math.pi
    ma = rotation_matrix(a)
    for e in equivalents(b, size, symmetry):
        mb = rotation_matrix(e)
        if symmetry == "cylinder":  # only its own z matters
            dot = sum(ma[i][2] * mb[i][2] for i in range(3))
            worst = math.acos(max(-1.0, min(1.0, dot)))
        else:
            worst = max(math.acos(max(-1.0, min(1.0, sum(ma[i][k] * mb[i][k] for i in range(3))))) for k in range(3))
        best = min(best, worst)
    return best


@dataclass(frozen=True)
class Grip:
    """A grasp as a step uses it: the part, the object's axis the fingers close along."""

    part: str
    axis: int
    width: float | None
    approach: str | None
    declared: bool = False  # the lab says the axis (`axis:`), so it may close vertically (a plate's rim)

    def as_json(self) -> dict[str, object]:
        return {"part": self.part, "axis": AXES[self.axis], "width": self.width, "approach": self.approach}


def closing_axes(width: float | None, size: Vec3, given: str | None = None) -> list[int]:
    """The object's own axes a grasp part closes along: the lab's ``axis:`` where it says; else
    a part as wide as one of the box's extents (within 2 mm) spans the object across it; a
    narrower part (a handle, a rim, a neck) closes along the object's x or y."""
    if given is not None and given in AXES:
        return [AXES.index(given)]
    if width is not None:
        spans = [k for k in range(3) if abs(size[k] - width) <= SAME_SIDE]
        if spans:
            return spans
    return [0, 1]


def grips(parts, size: Vec3, aperture: float | None, low: float = 0.0) -> list[Grip]:
    """Every (part, closing axis) the gripper can take: the part no wider than the aperture."""
    out = []
    for p in parts:
        if p.width is None or aperture is None or p.width > aperture or p.width < low:
            continue
        given = getattr(p, "axis", None)
        for k in closing_axes(p.width, size, given):
            out.append(Grip(p.label, k, p.width, p.approach, declared=given is not None))
    return out


LEVEL = 0.7  # |vertical component| of a closing axis above which the fingers would be above and below the object


def usable(grip: Grip, q: Quat) -> bool:
    """Whether the fingers can close along the grip's axis with the object in orientation q: a
    closing axis that points up would put a finger under the object, into what it rests on,
    unless the lab says the part is held so (`axis:`, a plate's rim, lifted by its foot)."""
    return grip.declared or abs(axis(q, grip.axis)[2]) <= LEVEL


def keeps(a: Quat, b: Quat, k: int) -> bool:
    """Whether a grasp closing along the object's axis k can take it from orientation a to b:
    the axis keeps its elevation (the object turns about it and about the vertical only)."""
    return abs(abs(axis(a, k)[2]) - abs(axis(b, k)[2])) <= ELEVATION_TOLERANCE


def takes(grip: Grip, a: Quat, b: Quat) -> bool:
    """The grip can pick the object up in orientation a and put it down in b."""
    return usable(grip, a) and keeps(a, b, grip.axis)


def resting(q: Quat) -> list[Quat]:
    """The poses the box can rest in on a flat top, each with one of its axes vertical (up or
    down), turned about the vertical to the object's heading now (candidates for a regrasp)."""
    out = []
    m = rotation_matrix(q)
    heading = math.atan2(m[1][0], m[0][0])
    for k in range(3):
        a, b = [j for j in range(3) if j != k]
        for sign in (1.0, -1.0):
            up = [[0.0] * 3 for _ in range(3)]  # columns: where each own axis points
            up[2][k], up[0][a], up[1][b] = sign, 1.0, 1.0
            if _det(up) < 0:
                up[1][b] = -1.0
            out.append(quat_mul(yaw(heading), from_matrix(up)))
    return out


LEVELLED = 0.05  # rad: a target's tilt this small is a simulator's noise, levelled away


def level(q: Quat, within: float = LEVELLED) -> Quat:
    """``q`` with its most vertical own axis turned exactly vertical, when it is within
    ``within`` of it (the smallest turn: the heading is kept); else ``q`` itself. A box tilted
    by a simulator's milliradians cannot rest on a flat top as it is."""
    m = rotation_matrix(q)
    k = max(range(3), key=lambda j: abs(m[2][j]))
    u = (m[0][k], m[1][k], m[2][k])
    up = 1.0 if u[2] >= 0 else -1.0
    tilt = math.acos(max(-1.0, min(1.0, abs(u[2]))))
    if tilt < 1e-12 or tilt > within:
        return q
    turn = about((u[1] * up, -u[0] * up, 0.0), tilt)  # u x (0, 0, up): the axis that takes u to the vertical
    return quat_mul(turn, q)


def _det(m) -> float:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def turn(now: Quat, goals: list[Quat], options: list[Grip]) -> list[tuple[Grip, Quat]] | None:
    """How to bring the box from ``now`` to one of ``goals`` (a goal's symmetric copies): one
    grasp [(grip, goal)] if some grip keeps its axis's elevation, else a regrasp through a
    resting pose [(grip1, rest), (grip2, goal)]; None if neither exists."""
    for g in goals:
        for grip in options:
            if takes(grip, now, g):
                return [(grip, g)]
    for rest in resting(now):
        first = next((grip for grip in options if takes(grip, now, rest)), None)
        if first is None:
            continue
        for g in goals:
            second = next((grip for grip in options if takes(grip, rest, g)), None)
            if second is not None:
                return [(first, rest), (second, g)]
    return None


def upright_poses(q: Quat) -> list[Quat]:
    """The box standing on each of its faces, its heading kept: for packing a container."""
    return resting(q)
