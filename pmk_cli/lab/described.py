"""An arm from its robot's description (docs/lab-format.md, "An arm from its URDF"): the URDF
(and SRDF) named in the lab file, found beside it or on a package path, its chain checked,
its reach map built (or kept: pmk_cli.kinematics.reachmap), its gripper's opening read off the
finger joints. Every problem is the lab's, with its key path."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from pmk_cli import bounds
from pmk_cli.errors import InputError
from pmk_cli.lab.document import Document, name, number, text
from pmk_cli.lab.model import Pose

URDF_KEYS = ("urdf", "base_link", "tip_link", "srdf", "group", "resolution", "reach_map")


@dataclass
class Described:
    reach_map: str  # the map's JSON, stored with the arm (pmk:reachMap)
    opening: tuple[float, float] | None  # (min, max) from the finger joints, None without them
    depends: list[tuple[str, str]]  # (file, sha256) the lab's answers depend on


def package_paths(extra: list[str] | tuple[str, ...] = ()) -> list[Path]:
    """Where `package://NAME/...` is looked for: --package-path, $PMK_PACKAGE_PATH and
    $ROS_PACKAGE_PATH (colon-separated), in that order."""
    out = [Path(p) for p in extra]
    for var in ("PMK_PACKAGE_PATH", "ROS_PACKAGE_PATH"):
        out += [Path(p) for p in os.environ.get(var, "").split(os.pathsep) if p]
    return out


def resolve(ref: str, beside: Path, extra: list[str] | tuple[str, ...] = ()) -> Path | None:
    """A file named in a lab file: a path relative to it, or `package://NAME/rest`, NAME being
    a folder on the package paths (or one of them), or beside the lab file or above it."""
    if not ref.startswith("package://"):
        path = Path(ref)
        path = path if path.is_absolute() else beside / path
        return path if path.is_file() else None
    package, _, rest = ref[len("package://"):].partition("/")
    places = [*package_paths(extra), beside, *beside.parents]
    for place in places:  # a folder named NAME in it, or the place itself when it is that folder
        for root in [place / package] + ([place] if place.name == package else []):
            if (root / rest).is_file():
                return root / rest
    return None


def _package_hint(ref: str) -> str:
    """How to make `package://NAME/...` found: the folder that holds NAME, given with
    --package-path or $PMK_PACKAGE_PATH; pip-installed description packages (example-robot-data)
    keep theirs under site-packages' cmeel.prefix/share, which is named when it holds the file."""
    import site
    import sys

    package, _, rest = ref[len("package://"):].partition("/")
    roots = [*site.getsitepackages(), site.getusersitepackages(), *sys.path]
    found = next((share for root in roots if root for share in (Path(root) / "cmeel.prefix" / "share",)
                  if (share / package / rest).is_file()), None)
    if found is not None:
        return f"; it is installed in {found}: give --package-path {found} (or PMK_PACKAGE_PATH={found})"
    return (f"; give the folder that holds the package folder '{package}' with --package-path DIR or PMK_PACKAGE_PATH=DIR "
            "(ROS_PACKAGE_PATH is read too; a pip-installed package keeps it under site-packages/cmeel.prefix/share)")


def matrix(pose: Pose):
    import numpy as np

    x, y, z, w = pose.orientation
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    m[:3, 3] = pose.position
    return m


def described_arm(doc: Document, path: tuple, body: dict, robot_pose: Pose, package_path: tuple[str, ...] = ()) -> Described | None:
    """The arm's reach and gripper opening from the URDF ``body`` names; None (and the
    document's problems) when something is wrong."""
    from pmk_cli.kinematics import reachmap, urdf

    if "reach_map" in body:  # as `pmk lab export` writes it: no URDF needed
        try:
            reachmap.ReachMap.from_json(str(body["reach_map"]))
        except (ValueError, KeyError, TypeError):
            doc.bad((*path, "reach_map"), "is not a reach map as `pmk lab export` writes it")
            return None
        return Described(str(body["reach_map"]), None, [])
    beside = Path(doc.file).parent
    ref = text(doc, (*path, "urdf"), body.get("urdf"))
    if ref is None:
        return None
    file = resolve(ref, beside, package_path)
    if file is None:
        where = f"beside {beside}" if not ref.startswith("package://") else \
            f"on the package paths ({', '.join(map(str, package_paths(package_path))) or 'none given'})"
        doc.bad((*path, "urdf"), f"no file '{ref}' {where}" + (_package_hint(ref) if ref.startswith("package://") else ""))
        return None
    data = file.read_bytes()
    depends = [(str(file.resolve()), hashlib.sha256(data).hexdigest())]
    try:
        description = urdf.parse(str(file), data)
    except InputError as exc:
        for p in exc.problems:
            where = f"{p.where}, " if p.where else ""
            doc.bad((*path, "urdf"), f"{file.name}: {where}{p.message}" + (f"; {exc.hint}" if exc.hint else ""))
        return None
    base, tip = body.get("base_link"), body.get("tip_link")
    if "srdf" in body and (base is None or tip is None):
        srdf_file = resolve(str(body["srdf"]), beside, package_path)
        if srdf_file is None:
            doc.bad((*path, "srdf"), f"no file '{body['srdf']}' beside {beside} or on the package paths")
            return None
        srdf_data = srdf_file.read_bytes()
        depends.append((str(srdf_file.resolve()), hashlib.sha256(srdf_data).hexdigest()))
        try:
            base, tip = urdf.srdf_chain(str(srdf_file), srdf_data, body.get("group"))
        except InputError as exc:
            doc.bad((*path, "srdf"), str(exc.problems[0]))
            return None
    for key, link in (("base_link", base), ("tip_link", tip)):
        if link is None:
            doc.bad(path, f"missing: {key}, the chain's {'first' if key == 'base_link' else 'last'} link in {file.name} "
                          "(or srdf: with a group's chain)")
        elif name(doc, (*path, key), link) is None:
            return None
    if base is None or tip is None:
        return None
    resolution = number(doc, (*path, "resolution"), body["resolution"], bounds.Bound("a reach map's resolution", "m", 0.01, 0.5)) \
        if "resolution" in body else reachmap.RESOLUTION
    if resolution is None:
        return None
    try:
        description.chain(base, tip)
        built, _kept = reachmap.kept_build(data, description, base, tip, matrix(robot_pose), resolution)
    except InputError as exc:
        for p in exc.problems:
            doc.bad((*path, p.field or "urdf"), p.message)
        return None
    return Described(built.to_json(), urdf.gripper_opening(description, tip), depends)
