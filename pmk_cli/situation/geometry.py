"""Poses and boxes: quaternions (ROS order x, y, z, w), rpy, and the world AABB of an oriented box."""

from __future__ import annotations

import math
from collections.abc import Sequence

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)


def quat_from_rpy(roll: float, pitch: float, yaw: float) -> Quat:
    """ROS convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def rpy_of(q: Quat) -> Vec3:
    """The roll, pitch, yaw of a quaternion, ROS's convention (quat_from_rpy's inverse). At a
    pitch of +-90 degrees roll and yaw turn about one axis (gimbal lock): roll is then 0 and
    yaw all of the turn, not the (pi, pi/2, pi) rounding would make of a plain quarter pitch."""
    x, y, z, w = q
    sin_pitch = 2 * (w * y - z * x) / (x * x + y * y + z * z + w * w)
    if abs(sin_pitch) > 1 - 1e-7:  # within 0.03 degrees of it: what is left of roll and yaw is noise
        return (0.0, math.copysign(math.pi / 2, sin_pitch), math.atan2(-2 * (x * y - z * w), 1 - 2 * (x * x + z * z)))
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), math.asin(sin_pitch),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def quat_mul(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def rotation_matrix(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    x, y, z, w = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))


def rotate(q: Quat, v: Sequence[float]) -> Vec3:
    m = rotation_matrix(q)
    return tuple(sum(m[i][j] * v[j] for j in range(3)) for i in range(3))  # type: ignore[return-value]


def compose(parent: tuple[Vec3, Quat], child: tuple[Vec3, Quat]) -> tuple[Vec3, Quat]:
    """The pose ``child`` (given in ``parent``'s frame) expressed in ``parent``'s reference."""
    (pp, pq), (cp, cq) = parent, child
    r = rotate(pq, cp)
    return (pp[0] + r[0], pp[1] + r[1], pp[2] + r[2]), quat_mul(pq, cq)


def inverse(pose: tuple[Vec3, Quat]) -> tuple[Vec3, Quat]:
    (p, (x, y, z, w)) = pose
    qi = (-x, -y, -z, w)
    r = rotate(qi, p)
    return (-r[0], -r[1], -r[2]), qi


def aabb(center: Sequence[float], size: Sequence[float], q: Quat) -> tuple[Vec3, Vec3]:
    """Min and max corner of the axis-aligned box around an oriented box: the half extent
    along world axis i is sum_j |R_ij| * size_j / 2, which equals the extremes of the 8 corners."""
    m = rotation_matrix(q)
    half = [sum(abs(m[i][j]) * size[j] / 2 for j in range(3)) for i in range(3)]
    lo = tuple(center[i] - half[i] for i in range(3))
    hi = tuple(center[i] + half[i] for i in range(3))
    return lo, hi  # type: ignore[return-value]
