"""An arm's reach from its kinematics: the voxels of the world its tool point can be at.

Built by forward kinematics sampled within the joint limits (uniformly, then again near the
frontier of what was found, which is where uniform joint samples are sparse), in the world
frame (the robot's pose applied), at a documented resolution (RESOLUTION: 5 cm cubes), position
only: the approach direction is not asked, and self-collision is not checked (a point inside
the robot's own base counts as reached). A voxel is reached when a sampled tool point fell in
it, or when all six of its neighbours are (a pinhole in a sampled interior).

A map is a few kilobytes (a bit per voxel, compressed), so it is stored in the knowledge base
with the arm: every command reads it there, with or without the URDF file. Building takes
seconds; the map is kept in the user's cache by the URDF's content, the chain, the robot's
pose and the resolution, so a second knowledge base of the same lab reuses it.
"""

from __future__ import annotations

import base64
import hashlib
import json
import math
import os
import tempfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.kinematics.urdf import Description, fixed_transform, forward, limits, moving

RESOLUTION = 0.05  # metres: a voxel's edge
VERSION = 2  # of the building procedure: kept maps of another version are rebuilt (2: half-size cells on the frontier)
FIRST, ROUNDS, PER_ROUND = 200_000, 6, 100_000  # uniform samples, frontier rounds, samples per round (at 5 cm)


@dataclass(frozen=True)
class ReachMap:
    origin: tuple[float, float, float]  # the world position of voxel (0, 0, 0)'s lower corner
    resolution: float
    shape: tuple[int, int, int]
    cells: bytes  # one bit per voxel, x-major (numpy.packbits of the flattened boolean grid)
    base: tuple[float, float, float]  # the chain's base link in the world (its "shoulder", for messages)
    source: str  # the URDF file and chain it came from, for messages
    edges: dict[int, int] = field(default_factory=dict)  # a frontier voxel's flat index -> which of its 8 half-size cells are reached

    def contains(self, p) -> bool:
        at = [(p[i] - self.origin[i]) / self.resolution for i in range(3)]
        k = [math.floor(a) for a in at]
        if not all(0 <= k[i] < self.shape[i] for i in range(3)):
            return False
        flat = (k[0] * self.shape[1] + k[1]) * self.shape[2] + k[2]
        if not self.cells[flat >> 3] & (0x80 >> (flat & 7)):
            return False
        mask = self.edges.get(flat)
        if mask is None:  # an interior voxel: all of it
            return True
        half = [int(2 * (a - f) >= 1) for a, f in zip(at, k)]
        return bool(mask & (1 << (half[0] * 4 + half[1] * 2 + half[2])))

    def distance(self, p) -> float:
        return math.dist(p, self.base)

    def count(self) -> int:
        return sum(bin(b).count("1") for b in self.cells)

    def grid(self):
        """The boolean (nx, ny, nz) grid (numpy), for pictures."""
        import numpy as np

        n = self.shape[0] * self.shape[1] * self.shape[2]
        return np.unpackbits(np.frombuffer(self.cells, dtype=np.uint8))[:n].reshape(self.shape).astype(bool)

    def to_json(self) -> str:
        edges = b"".join(k.to_bytes(4, "little") + bytes([m]) for k, m in sorted(self.edges.items()))
        return json.dumps({"version": VERSION, "origin": self.origin, "resolution": self.resolution, "shape": self.shape,
                           "base": self.base, "source": self.source,
                           "cells": base64.b64encode(zlib.compress(self.cells, 9)).decode(),
                           "edges": base64.b64encode(zlib.compress(edges, 9)).decode()}, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> ReachMap:
        d = json.loads(text)
        raw = zlib.decompress(base64.b64decode(d.get("edges", ""))) if d.get("edges") else b""
        edges = {int.from_bytes(raw[i:i + 4], "little"): raw[i + 4] for i in range(0, len(raw), 5)}
        return cls(tuple(d["origin"]), float(d["resolution"]), tuple(d["shape"]), zlib.decompress(base64.b64decode(d["cells"])),  # type: ignore[arg-type]
                   tuple(d["base"]), str(d["source"]), edges)  # type: ignore[arg-type]


def world_start(description: Description, base: str, pose):
    """Where the chain's base link is in the world: the robot's pose (its URDF's root link in
    the world, a 4x4) times the fixed path from the root down to the base link."""
    return pose @ fixed_transform(description.path_from_root(base))


def build(description: Description, base: str, tip: str, pose, resolution: float = RESOLUTION, seed: int = 1872) -> ReachMap:
    import numpy as np

    chain = description.chain(base, tip)
    if not moving(chain):
        from pmk_cli.errors import InputError, Problem

        raise InputError([Problem(description.file, "", "tip_link", f"no moving joint between {base} and {tip}: that chain reaches one point")])
    start = world_start(description, base, pose)
    lo, hi = limits(chain)
    rng = np.random.default_rng(seed)
    # samples per voxel face: a coarser map needs as many per voxel, so fewer in all
    scale = min(1.0, (RESOLUTION / resolution) ** 2)
    first, per_round = int(FIRST * scale), int(PER_ROUND * scale)
    q = rng.uniform(lo, hi, size=(first, len(lo)))
    points = forward(chain, q, start)
    origin = np.floor((points.min(0) - 0.6) / resolution) * resolution  # room for what the frontier rounds find
    extent = np.ceil((points.max(0) + 0.6 - origin) / resolution).astype(int)
    grid = np.zeros(tuple(extent), dtype=bool)

    def mark(pts, qs):
        idx = np.floor((pts - origin) / resolution).astype(int)
        keep = np.all((idx >= 0) & (idx < extent), axis=1)
        idx, qs = idx[keep], qs[keep]
        grid[idx[:, 0], idx[:, 1], idx[:, 2]] = True
        return idx, qs

    idx, q = mark(points, q)
    tips = [points]
    span = hi - lo
    for _ in range(ROUNDS):
        frontier = _frontier(grid)
        at_frontier = frontier[idx[:, 0], idx[:, 1], idx[:, 2]]
        seeds = q[at_frontier]
        if len(seeds) == 0:
            break
        picked = seeds[rng.integers(0, len(seeds), per_round)]
        fresh = np.clip(picked + rng.normal(0.0, 0.04, picked.shape) * span, lo, hi)
        before = int(grid.sum())
        new_points = forward(chain, fresh, start)
        tips.append(new_points)
        new_idx, new_q = mark(new_points, fresh)
        idx, q = np.concatenate([idx, new_idx]), np.concatenate([q, new_q])
        if int(grid.sum()) - before < 0.002 * before:
            break
    grid |= _pinholes(grid)
    edges = _half_cells(grid, np.concatenate(tips), origin, resolution)
    base_point = tuple(float(v) for v in start[:3, 3])
    return ReachMap(tuple(float(v) for v in origin), resolution, tuple(int(v) for v in grid.shape),  # type: ignore[arg-type]
                    np.packbits(grid.ravel()).tobytes(), base_point, f"{Path(description.file).name}: {base} -> {tip}", edges)  # type: ignore[arg-type]


def _half_cells(grid, points, origin, resolution) -> dict[int, int]:
    """For each frontier voxel, which of its eight half-size cells a sample fell in: a voxel
    at the edge of the reach is mostly partly reached, and saying yes for all of it was the
    map's one kind of error against inverse kinematics (bench/reach_map.py)."""
    import numpy as np

    frontier = _frontier(grid)
    at = (points - origin) / resolution
    k = np.floor(at).astype(int)
    keep = np.all((k >= 0) & (k < grid.shape), axis=1)
    at, k = at[keep], k[keep]
    on_edge = frontier[k[:, 0], k[:, 1], k[:, 2]]
    at, k = at[on_edge], k[on_edge]
    half = (2 * (at - k) >= 1).astype(int)
    flat = (k[:, 0] * grid.shape[1] + k[:, 1]) * grid.shape[2] + k[:, 2]
    bit = 1 << (half[:, 0] * 4 + half[:, 1] * 2 + half[:, 2])
    masks: dict[int, int] = {}
    for f, b in zip(flat.tolist(), bit.tolist()):
        masks[f] = masks.get(f, 0) | b
    return masks


def _neighbours(grid):
    import numpy as np

    padded = np.pad(grid, 1)
    return [padded[2:, 1:-1, 1:-1], padded[:-2, 1:-1, 1:-1], padded[1:-1, 2:, 1:-1], padded[1:-1, :-2, 1:-1],
            padded[1:-1, 1:-1, 2:], padded[1:-1, 1:-1, :-2]]


def _frontier(grid):
    """Reached voxels with an unreached neighbour."""
    import numpy as np

    return grid & ~np.logical_and.reduce(_neighbours(grid))


def _pinholes(grid):
    import numpy as np

    return ~grid & np.logical_and.reduce(_neighbours(grid))


def key(urdf: bytes, base: str, tip: str, pose, resolution: float) -> str:
    digest = hashlib.sha256(f"pmk-reach {VERSION} {base} {tip} {resolution!r}\n".encode())
    digest.update(repr([round(float(v), 9) for v in pose.ravel()]).encode())
    digest.update(urdf)
    return digest.hexdigest()


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pmk" / "reach"


def kept_build(urdf: bytes, description: Description, base: str, tip: str, pose, resolution: float = RESOLUTION) -> tuple[ReachMap, bool]:
    """The map, from the cache when this URDF, chain, pose and resolution were built before;
    (map, whether it was kept). A cache that cannot be read or written only costs the build."""
    name = key(urdf, base, tip, pose, resolution)
    place = cache_dir() / f"{name}.json"
    try:
        return ReachMap.from_json(place.read_text()), True
    except (OSError, ValueError, KeyError, zlib.error):
        pass
    built = build(description, base, tip, pose, resolution)
    try:
        place.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=place.parent, suffix=".tmp", delete=False) as out:
            out.write(built.to_json())
        os.replace(out.name, place)
    except OSError:
        pass
    return built, False
