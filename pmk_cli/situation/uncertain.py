"""Uncertain poses (uncertainty.md): a pose's 6x6 covariance (x, y, z, then rotation about x, y,
z: ROS's PoseWithCovariance, row-major), checked, turned with a frame, stored on the pose node,
and sampled, so that an answer that depends on the pose says how likely it is.

A probability is the share of poses drawn from each object's distribution (a Gaussian about the
observed pose; a rotation drawn as a small rotation vector, applied in the world frame) for
which the answer holds, decided by the very function that decides it at the mean (the relations
of docs/relations.md, an arm's reach). The draws come from a seeded generator: the same
knowledge base and options give the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pmk_cli.bounds import SIGMA, SIGMA_ANGLE, check
from pmk_cli.situation.geometry import Quat
from pmk_cli.storage import terms as t

Cov = tuple[float, ...]  # 36 numbers, row-major
COVARIANCE = t.pmk("poseCovariance")  # on the pose node, in the world frame (encode)
DEFAULT_SAMPLES = 1000
DEFAULT_SEED = 0
DEFAULT_MIN_PROB = 0.05


def from_sigma(sigma: Sequence[float], sigma_yaw: float = 0.0) -> Cov:
    """The covariance of independent position errors (per axis) and a yaw error."""
    diag = [sigma[0] ** 2, sigma[1] ** 2, sigma[2] ** 2, 0.0, 0.0, sigma_yaw ** 2]
    return tuple(diag[i] if i == j else 0.0 for i in range(6) for j in range(6))


def problem(cov: Sequence[float]) -> str | None:
    """Why ``cov`` is not a pose covariance pmk takes (symmetric, positive semi-definite, its
    standard deviations within bounds), or None."""
    import numpy as np

    m = np.asarray(cov, dtype=float).reshape(6, 6)
    scale = max(1e-12, float(np.abs(m).max()))
    if not np.allclose(m, m.T, rtol=1e-9, atol=1e-12 * scale):
        i, j = max(((i, j) for i in range(6) for j in range(6)), key=lambda ij: abs(m[ij] - m[ij[::-1]]))
        return f"is not symmetric: element [{i}][{j}] is {m[i, j]:g}, [{j}][{i}] is {m[j, i]:g}"
    low = float(np.linalg.eigvalsh(m).min())
    if low < -1e-9 * scale:
        return f"is not positive semi-definite (an eigenvalue is {low:.3g}): no distribution has it"
    for k in range(6):
        if m[k, k] < 0:
            return f"has a negative variance at [{k}][{k}]"
        why = check(math.sqrt(m[k, k]), SIGMA if k < 3 else SIGMA_ANGLE)
        if why:
            return f"standard deviation of {'x y z rx ry rz'.split()[k]}: {why}"
    return None


def _matrix(q: Quat):
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def rotated(cov: Cov, q: Quat) -> Cov:
    """The covariance in a frame turned by ``q`` from the one it was given in (a scene's frame,
    a camera's): J cov J^T with J = diag(R, R)."""
    r = _matrix(q)
    j = [[0.0] * 6 for _ in range(6)]
    for a in range(3):
        for b in range(3):
            j[a][b] = j[a + 3][b + 3] = r[a][b]  # the position's block and the rotation's
    m = [list(cov[6 * i:6 * i + 6]) for i in range(6)]
    jm = [[sum(j[i][k] * m[k][c] for k in range(6)) for c in range(6)] for i in range(6)]
    out = [[sum(jm[i][k] * j[c][k] for k in range(6)) for c in range(6)] for i in range(6)]
    return tuple(0.5 * (out[i][c] + out[c][i]) for i in range(6) for c in range(6))  # exactly symmetric


def encode(cov: Cov) -> str:
    """The stored form: 36 numbers, space-separated (a string literal on the pose node)."""
    return " ".join(repr(float(v)) for v in cov)


def decode(text: str) -> Cov | None:
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        return None
    return values if len(values) == 36 else None


def draws(center, quat, cov: Cov, n: int, rng):
    """``n`` poses about (center, quat): positions (n, 3) and quaternions (n, 4), numpy."""
    import numpy as np

    m = np.asarray(cov, dtype=float).reshape(6, 6)
    w, v = np.linalg.eigh(m)
    e = rng.standard_normal((n, 6)) @ (v * np.sqrt(np.clip(w, 0.0, None))).T
    positions = np.asarray(center, dtype=float) + e[:, :3]
    angle = np.linalg.norm(e[:, 3:], axis=1)
    axis = np.divide(e[:, 3:], angle[:, None], out=np.zeros_like(e[:, 3:]), where=angle[:, None] > 0)
    half = angle / 2
    dq = np.concatenate([axis * np.sin(half)[:, None], np.cos(half)[:, None]], axis=1)
    return positions, _mul(dq, np.tile(np.asarray(quat, dtype=float), (n, 1)))


def _mul(a, b):
    import numpy as np

    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz], axis=1)


def generator(seed: int | None):
    import numpy as np

    return np.random.default_rng(DEFAULT_SEED if seed is None else seed)
