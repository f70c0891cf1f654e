"""Scene files (scene-format.md, version 1): reading and structural validation.

Everything that can be checked without the knowledge base is checked here, and every problem
is collected, so one run tells the user all that is wrong. Checks that need the ontology
(is the class known, does it have a default size) are in :mod:`pmk_cli.assertion.scenes`.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import sys
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from pathlib import Path

from pmk_cli.bounds import ANGLE, MASS, POSITION, SIGMA, SIGMA_ANGLE, SIZE, STAMP, TAG, Bound, check
from pmk_cli.errors import InputError, Problem
from pmk_cli.perception.documents import kind
from pmk_cli.situation.geometry import IDENTITY, Quat, Vec3, quat_from_rpy

DEFAULT_MAX_BYTES = 64 * 1024 * 1024
ID_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")
_TOP_KEYS = ("pmk", "scene", "lab", "frame", "stamp", "objects")
_OBJECT_KEYS = ("id", "class", "pose", "size", "mass", "filled", "tag")
_POSE_KEYS = ("position", "orientation", "rpy", "sigma", "sigma_yaw", "covariance")


@dataclass(frozen=True)
class Provenance:
    """Where a perceived pose came from: recorded on the pose node (pmk:observedBy ...)."""

    sensor: str | None  # IRI terms
    process: str | None
    stamp: float | None
    origin: str  # file, topic and message index


@dataclass(frozen=True)
class SceneObject:
    id: str
    cls: str | None
    position: Vec3
    orientation: Quat
    size: Vec3 | None
    mass: float | None
    filled: bool | None
    tag: int | None
    index: int
    source: Provenance | None = None
    covariance: tuple[float, ...] | None = None  # 6x6 row-major, in the scene's frame (uncertainty.md)


@dataclass(frozen=True)
class Scene:
    file: str
    name: str | None
    frame: str
    stamp: float | None
    objects: tuple[SceneObject, ...]
    lab: str | None = None  # the lab this scene is of: a bundled lab's name or a path relative to the file
    doubts: tuple[Problem, ...] = ()  # likely mistakes the format accepts (rpy in degrees): assertion.doubts
    order: tuple[str, ...] = ()  # each object's place in a problem ("object 'c1'", "objects[3]"), in the file's order

    def in_order(self, problems: list[Problem]) -> list[Problem]:
        """This file's problems in the file's order (the whole file's first), others after."""
        rank = {where: k for k, where in enumerate(self.order)}
        return sorted(problems, key=lambda p: (p.file != self.file, rank.get(p.where, -1) if p.file == self.file else 0))


def read_bytes(path: str, max_bytes: int = DEFAULT_MAX_BYTES) -> bytes:
    """The file's bytes (``-`` is standard input), refusing anything over ``max_bytes``."""
    name = "<stdin>" if path == "-" else path
    too_big = Problem(name, "", "", f"larger than the {max_bytes}-byte limit",)
    if path == "-":
        data = sys.stdin.buffer.read(max_bytes + 1)
    else:
        file = Path(path)
        try:
            if file.stat().st_size > max_bytes:
                raise InputError([too_big], hint="raise the limit with --max-bytes if the file is genuine")
            data = file.read_bytes()
        except OSError as exc:
            raise InputError([Problem(name, "", "", f"cannot read the file ({exc.strerror or exc})")]) from None
    if len(data) > max_bytes:
        raise InputError([too_big], hint="raise the limit with --max-bytes if the file is genuine")
    return data


def parse_scene(name: str, data: bytes, problems: list[Problem] | None = None) -> Scene | None:
    """Parse and validate one scene document; raises InputError listing every problem. Given
    ``problems``, adds them there instead and returns what could be read (the objects with no
    problem of their own, None for no document), so that what the knowledge base must say of
    them (a class's name) is told in the same refusal, not after these are fixed."""
    found: list[Problem] = []
    doc = _load(name, data, found)
    scene = None if found else _validate(name, doc, found)
    if problems is None:
        if found or scene is None:
            raise InputError(found)
        return scene
    problems.extend(found)
    if scene is not None and found:
        bad = {p.where for p in found}
        scene = replace(scene, objects=tuple(o for o in scene.objects if f"object '{o.id}'" not in bad and f"objects[{o.index}]" not in bad))
    return scene


# ---- loading ----------------------------------------------------------------------------
class _DuplicateKey(Exception):
    pass


def _load(name: str, data: bytes, problems: list[Problem]) -> object:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        problems.append(Problem(name, "", "", f"not UTF-8 text ({exc.reason} at byte {exc.start})"))
        return None
    stripped = text.lstrip()
    if name.endswith(".json") or stripped.startswith(("{", "[")):
        def pairs(items: list[tuple[str, object]]) -> dict[str, object]:
            keys = [k for k, _ in items]
            dupes = sorted({k for k in keys if keys.count(k) > 1})
            if dupes:
                raise _DuplicateKey(f"duplicate key '{dupes[0]}'")
            return dict(items)

        def constant(token: str) -> object:
            raise ValueError(f"{token} is not a number pmk accepts (NaN and infinity never are)")

        try:
            return json.loads(text, object_pairs_hook=pairs, parse_constant=constant)
        except json.JSONDecodeError as exc:
            problems.append(Problem(name, "", "", f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})"))
        except (_DuplicateKey, ValueError, RecursionError) as exc:
            problems.append(Problem(name, "", "", f"not valid JSON: {exc}"))
        return None
    import yaml

    from pmk_cli.perception.documents import loader

    try:
        docs = [d for d in yaml.load_all(text, Loader=loader())]
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        what = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        problems.append(Problem(name, "", "", f"not valid YAML: {what}{where}"))
        return None
    except RecursionError:
        problems.append(Problem(name, "", "", "not valid YAML: nested too deeply"))
        return None
    docs = [d for d in docs if d is not None]
    if len(docs) != 1:
        problems.append(Problem(name, "", "", f"a scene file holds one document; this one holds {len(docs)}"))
        return None
    return docs[0]


# ---- validation ---------------------------------------------------------------------------
def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number_problem(value: object, bound: Bound | None = None) -> str | None:
    """Why ``value`` is not a finite number (within ``bound``), or None."""
    if isinstance(value, bool):
        return f"{str(value).lower()} is a boolean, not a number"
    if isinstance(value, str):
        try:
            float(value)
            return f"'{value}' is a string; numbers are never quoted"
        except ValueError:
            return f"'{value}' is a string, not a number"
    if not _is_number(value):
        return f"{kind(value)} is not a number"
    if bound is not None and not (isinstance(value, (int, float)) and value <= 0 and bound.low_open):
        return check(value, bound)  # type: ignore[arg-type]
    if not math.isfinite(value):  # type: ignore[arg-type]
        return f"{value} is not finite (NaN and infinity are never accepted)"
    return None


def _vector(value: object, n: int, bound: Bound | None, positive: bool = False) -> tuple[tuple[float, ...] | None, str | None]:
    if isinstance(value, list) and len(value) == n and all(type(v) is float for v in value):  # the usual: plain floats in bounds
        low, high = (bound.low, bound.high) if bound else (-math.inf, math.inf)
        if all(low < v <= high for v in value) and (not positive or all(v > 0 for v in value)):
            return tuple(value), None  # (a NaN fails the comparison; the ends are left to the checks below)
    if not isinstance(value, list) or len(value) != n:
        return None, f"must be a list of {n} numbers, got {kind(value)}"
    for item in value:
        why = _number_problem(item)
        if why:
            return None, why
        if positive and item <= 0:
            return None, f"{item} is not positive"
        why = check(item, bound) if bound else None  # type: ignore[arg-type]
        if why:
            return None, why
    return tuple(float(v) for v in value), None


def _num(v: float) -> str:
    return f"{v:g}"


def _uncertainty(pose: dict, where: str, bad) -> tuple[float, ...] | None:
    """pose.sigma (metres: one number, or x, y, z), pose.sigma_yaw (radians) or pose.covariance
    (36 numbers, 6x6 row-major) as one covariance; None for a certain pose."""
    if "covariance" in pose:
        if "sigma" in pose or "sigma_yaw" in pose:
            bad(where, "pose.covariance", "give either covariance or sigma / sigma_yaw, not both")
            return None
        values, why = _vector(pose["covariance"], 36, None)
        if why:
            bad(where, "pose.covariance", why + " (6x6, row-major: x, y, z, rotation about x, y, z)")
            return None
        from pmk_cli.situation.uncertain import problem

        why = problem(values)  # type: ignore[arg-type]
        if why:
            bad(where, "pose.covariance", why)
            return None
        return values
    if "sigma" not in pose and "sigma_yaw" not in pose:
        return None
    sigma: tuple[float, ...] = (0.0, 0.0, 0.0)
    if "sigma" in pose:
        raw = pose["sigma"]
        values, why = _vector(raw if isinstance(raw, list) else [raw], 3 if isinstance(raw, list) else 1, SIGMA)
        if why:
            bad(where, "pose.sigma", why + " (metres: one number, or one per axis x, y, z)")
            return None
        sigma = values if len(values) == 3 else values * 3  # type: ignore[arg-type,operator]
    yaw = 0.0
    if "sigma_yaw" in pose:
        why = _number_problem(pose["sigma_yaw"], SIGMA_ANGLE)
        if why:
            bad(where, "pose.sigma_yaw", why + " (radians)")
            return None
        yaw = float(pose["sigma_yaw"])
    from pmk_cli.situation.uncertain import from_sigma

    return from_sigma(sigma, yaw)


def _unknown_keys(value: dict[object, object], allowed: tuple[str, ...]) -> list[str]:
    out = []
    for key in value:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            out.append(f"unknown key '{key}'" + (f" (did you mean '{close[0]}'?)" if close else "")
                       + f"; allowed: {', '.join(allowed)}")
    return out


def _stamp(value: object) -> tuple[float | None, str | None]:
    if value is None:
        return None, None
    if isinstance(value, datetime):
        stamp = value if value.tzinfo else value.replace(tzinfo=timezone.utc)
        return stamp.timestamp(), None
    if isinstance(value, str):
        try:
            stamp = datetime.fromisoformat(value)
        except ValueError:
            return None, f"'{value}' is neither seconds nor an ISO-8601 time"
        stamp = stamp if stamp.tzinfo else stamp.replace(tzinfo=timezone.utc)
        return stamp.timestamp(), None
    why = _number_problem(value, STAMP)
    return (None, why) if why else (float(value), None)  # type: ignore[arg-type]


def _validate(name: str, doc: object, problems: list[Problem]) -> Scene | None:
    def bad(where: str, field: str, message: str) -> None:
        problems.append(Problem(name, where, field, message))

    if not isinstance(doc, dict):
        bad("", "", f"the document must be a mapping with 'pmk' and 'objects', got {kind(doc)}")
        return None
    for message in _unknown_keys(doc, _TOP_KEYS):
        bad("", "", message)
    version = doc.get("pmk")
    if "pmk" not in doc:
        bad("", "pmk", "missing: the format version, write 'pmk: 1'")
    elif type(version) is not int or version != 1:
        bad("", "pmk", f"must be the integer 1, got {kind(version)}")
    scene_name = doc.get("scene")
    if scene_name is not None and not isinstance(scene_name, str):
        bad("", "scene", f"must be a string, got {kind(scene_name)}")
    lab = doc.get("lab")
    if lab is not None and (not isinstance(lab, str) or not lab.strip()):
        bad("", "lab", f"must be a bundled lab's name (ioc-lab) or a lab file's path, got {kind(lab)}")
    frame = doc.get("frame", "world")
    if not isinstance(frame, str) or not frame:
        bad("", "frame", f"must be a frame id, got {kind(frame)}")
    stamp, why = _stamp(doc.get("stamp"))
    if why:
        bad("", "stamp", why)
    objects = doc.get("objects")
    if "objects" not in doc:
        bad("", "objects", "missing: list the detected objects (it may be an empty list)")
        return None
    if not isinstance(objects, list):
        bad("", "objects", f"must be a list, got {kind(objects)}")
        return None
    out: list[SceneObject] = []
    seen: dict[str, int] = {}
    doubts: list[Problem] = []

    def doubt(where: str, field: str, message: str) -> None:
        doubts.append(Problem(name, where, field, message))

    order = []
    for index, item in enumerate(objects):
        ident = item.get("id") if isinstance(item, dict) else None
        order.append(f"object '{ident}'" if isinstance(ident, str) and ID_RE.match(ident) else f"objects[{index}]")
        obj = _object(index, item, seen, bad, doubt)
        if obj is not None:
            out.append(obj)
    return Scene(name, scene_name if isinstance(scene_name, str) else None,
                 frame if isinstance(frame, str) else "world", stamp, tuple(out), lab if isinstance(lab, str) else None,
                 tuple(doubts), tuple(order))


def _object(index: int, item: object, seen: dict[str, int], bad, doubt) -> SceneObject | None:
    where = f"objects[{index}]"
    if not isinstance(item, dict):
        bad(where, "", f"must be a mapping with id and pose, got {kind(item)}")
        return None
    ident = item.get("id")
    if "id" not in item:
        bad(where, "id", "missing")
    elif not isinstance(ident, str) or not ID_RE.match(ident):
        bad(where, "id", f"{kind(ident)} is not an id: letters, digits, '_', '.', '-', not starting with a digit")
    else:
        where = f"object '{ident}'"
        if ident in seen:
            bad(where, "id", f"duplicated (also objects[{seen[ident]}])")
        seen.setdefault(ident, index)
    for message in _unknown_keys(item, _OBJECT_KEYS):
        bad(where, "", message)
    cls = item.get("class")
    if cls is not None and (not isinstance(cls, str) or not cls):
        bad(where, "class", f"must be a class name, got {kind(cls)}")
    position, orientation, covariance = None, IDENTITY, None
    pose = item.get("pose")
    if "pose" not in item:
        bad(where, "pose", "missing: give pose.position [x, y, z] in metres")
    elif not isinstance(pose, dict):
        bad(where, "pose", f"must be a mapping with 'position', got {kind(pose)}")
    else:
        for message in _unknown_keys(pose, _POSE_KEYS):
            bad(where, "pose", message)
        if "position" not in pose:
            bad(where, "pose.position", "missing")
        else:
            position, why = _vector(pose["position"], 3, POSITION)
            if why:
                bad(where, "pose.position", why)
        if "orientation" in pose and "rpy" in pose:
            bad(where, "pose", "give either orientation or rpy, not both")
        elif "orientation" in pose:
            quat, why = _vector(pose["orientation"], 4, None)  # the norm check below says more
            if why:
                bad(where, "pose.orientation", why)
            elif quat is not None:
                norm = math.hypot(*quat)  # no overflow, whatever the components
                if abs(norm - 1.0) > 1e-3:
                    bad(where, "pose.orientation", f"quaternion norm is {norm:.6g}, not 1 (within 1e-3); "
                        "give x, y, z, w of a unit quaternion")
                else:
                    orientation = tuple(v / norm for v in quat)  # type: ignore[assignment]
        elif "rpy" in pose:
            rpy, why = _vector(pose["rpy"], 3, ANGLE)
            if why:
                bad(where, "pose.rpy", why)
            elif rpy is not None:
                orientation = quat_from_rpy(*rpy)
                wide = [v for v in rpy if abs(v) > 2 * math.pi]
                if wide:  # 90 for a quarter turn: degrees, which the quaternion would silently wrap
                    doubt(where, "pose.rpy", f"{_num(wide[0])} rad is more than a full turn (2π): rpy is in radians "
                          f"({_num(wide[0])}° would be {math.radians(wide[0]):.4g})")
        covariance = _uncertainty(pose, where, bad)
    size = None
    if "size" in item:
        size, why = _vector(item["size"], 3, SIZE, positive=True)
        if why:
            bad(where, "size", why)
    mass = None
    if "mass" in item:
        why = _number_problem(item["mass"], MASS)
        if why is None and item["mass"] <= 0:
            why = f"{item['mass']} is not positive"
        if why:
            bad(where, "mass", why)
        else:
            mass = float(item["mass"])
    filled = item.get("filled")
    if filled is not None and not isinstance(filled, bool):
        bad(where, "filled", f"must be true or false, got {kind(filled)}")
    tag = item.get("tag")
    if tag is not None and (type(tag) is not int or tag < 0):
        bad(where, "tag", f"must be a non-negative integer, got {kind(tag)}")
    elif tag is not None and check(tag, TAG):
        bad(where, "tag", check(tag, TAG))
        tag = None
    if not isinstance(ident, str) or position is None:
        return None
    return SceneObject(ident, cls if isinstance(cls, str) else None, position, orientation,  # type: ignore[arg-type]
                       size, mass, filled if isinstance(filled, bool) else None,  # type: ignore[arg-type]
                       tag if type(tag) is int else None, index, covariance=covariance)
