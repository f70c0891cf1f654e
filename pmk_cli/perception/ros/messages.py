"""One reader per ROS message type: the message as a plain dict (from an echo dump or a bag)
in, :class:`Message` out. Field names follow the message definitions; both ROS 1 (secs/nsecs)
and ROS 2 (sec/nanosec) stamps are read."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from pmk_cli.bounds import NANOSECONDS, POSITION, SIZE, STAMP, TAG, Bound, check
from pmk_cli.errors import Problem
from pmk_cli.situation.geometry import Quat, Vec3


@dataclass(frozen=True)
class Detection:
    tag: int | None  # a fiducial id (the object is found by its pmk:tagId) ...
    label: str | None  # ... or a detector's class id (cup), with an instance id when it has one
    instance: str | None
    score: float | None
    position: Vec3  # in the message's frame
    orientation: Quat
    size: Vec3 | None
    frame: str
    field: str  # where in the message, for errors: markers[2]
    covariance: tuple[float, ...] | None = None  # the pose's 6x6, in the message's frame (uncertainty.md)


@dataclass(frozen=True)
class Message:
    source: str  # file (and topic, index) it came from
    index: int
    stamp: float | None
    frame: str
    detections: tuple[Detection, ...]
    transforms: tuple[tuple[str, str, Vec3, Quat], ...] = ()  # (parent, child, translation, rotation): TF


class Bad(Exception):
    """A field that is missing or malformed: becomes a Problem naming message and field."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.message = message


_MISSING = object()


def _field(d: object, key: str, default: object = None) -> object:
    """A field of a message: a dict (echo dumps) or a deserialised message object (bags), read
    alike so that bag messages need no conversion."""
    if isinstance(d, dict):
        return d.get(key, default)
    if hasattr(d, "__dataclass_fields__"):
        value = getattr(d, key, default)
        return value.tolist() if hasattr(value, "tolist") else value  # numpy arrays of numbers
    return default


def _get(d: object, path: str, field: str) -> object:
    cur = d
    for key in path.split("."):
        cur = _field(cur, key, _MISSING)
        if cur is _MISSING:
            raise Bad(f"{field}.{path}" if field else path, "missing")
    return cur


def _num(value: object, field: str, bound: Bound | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise Bad(field, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise Bad(field, f"must be finite, got {value}")
    why = check(value, bound) if bound else None
    if why:
        raise Bad(field, why)
    return float(value)


def _vec(d: object, path: str, field: str, keys: str = "xyz", bound: Bound | None = POSITION) -> tuple[float, ...]:
    base = _get(d, path, field) if path else d
    where = f"{field}.{path}" if path else field
    return tuple(_num(_get(base, k, where), f"{where}.{k}", bound) for k in keys)


def _quat(d: object, path: str, field: str) -> Quat:
    q = _vec(d, path, field, "xyzw", None)  # finite; the norm check says the rest
    norm = math.hypot(*q)
    if abs(norm - 1.0) > 1e-3:
        raise Bad(f"{field}.{path}", f"quaternion of norm {norm:.4g}, not 1: not a rotation")
    return tuple(v / norm for v in q)  # type: ignore[return-value]


def stamp(header: object, field: str) -> float | None:
    st = _field(header, "stamp")
    if st is None:
        return None
    secs = _field(st, "secs", _field(st, "sec"))
    nsecs = _field(st, "nsecs", _field(st, "nanosec", 0))
    if secs is None:
        return None
    return _num(secs, f"{field}.stamp.sec", STAMP) + _num(nsecs, f"{field}.stamp.nanosec", NANOSECONDS) * 1e-9


def _frame(header: object, field: str, default: str = "") -> str:
    frame = _field(header, "frame_id", default)
    if not isinstance(frame, str):
        raise Bad(f"{field}.frame_id", f"must be a string, got {frame!r}")
    return frame.lstrip("/")


def _pose(d: object, field: str) -> tuple[Vec3, Quat]:
    return _vec(d, "position", field), _quat(d, "orientation", field)  # type: ignore[return-value]


def _covariance(result: object, field: str) -> tuple[float, ...] | None:
    """A hypothesis's PoseWithCovariance covariance: None when absent, all zeros (what detectors
    that know no better send) or unknown (REP-145: -1 first)."""
    pose = _field(result, "pose")
    values = _field(pose, "covariance") if pose is not None else None
    if values is None or (isinstance(values, list) and not any(values)):
        return None
    if not isinstance(values, list) or len(values) != 36 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise Bad(field, "must be 36 numbers (6x6, row-major)")
    if values[0] == -1:
        return None
    from pmk_cli.situation.uncertain import problem

    why = problem(values)
    if why:
        raise Bad(field, why)
    return tuple(float(v) for v in values)


def _array(msg: dict, key: str) -> tuple[object, str, list]:
    """(header, its frame, the list under ``key``) of an array message."""
    header = _field(msg, "header", {})
    items = _get(msg, key, "")
    if not isinstance(items, list):
        raise Bad(key, "must be a list")
    return header, _frame(header, "header"), items


def alvar(msg: dict, source: str, index: int) -> Message:
    """ar_track_alvar_msgs/AlvarMarkers: markers[].id, .confidence, .pose (PoseStamped)."""
    header, frame, markers = _array(msg, "markers")
    out = []
    for k, m in enumerate(markers):
        f = f"markers[{k}]"
        tag = _get(m, "id", f)
        if isinstance(tag, bool) or not isinstance(tag, int):
            raise Bad(f"{f}.id", f"must be an integer, got {tag!r}")
        _num(tag, f"{f}.id", TAG)
        pose_stamped = _get(m, "pose", f)
        position, orientation = _pose(_get(pose_stamped, "pose", f"{f}.pose"), f"{f}.pose.pose")
        conf = _field(m, "confidence")
        out.append(Detection(tag, None, None, None if conf is None else _num(conf, f"{f}.confidence"), position, orientation,
                             None, _frame(_field(pose_stamped, "header", {}), f"{f}.pose.header", frame)
                             or _frame(_field(m, "header", {}), f"{f}.header", frame), f))
    return Message(source, index, stamp(header, "header"), frame, tuple(out))


def apriltag(msg: dict, source: str, index: int) -> Message:
    """apriltag_ros/AprilTagDetectionArray (ROS 1): detections[].id and .size are lists (a
    bundle has several), .pose a PoseWithCovarianceStamped in the camera's optical frame."""
    header, frame, dets = _array(msg, "detections")
    out = []
    for k, d in enumerate(dets):
        f = f"detections[{k}]"
        ids = _get(d, "id", f)
        ids = ids if isinstance(ids, list) else [ids]
        if len(ids) != 1 or isinstance(ids[0], bool) or not isinstance(ids[0], int):
            raise Bad(f"{f}.id", f"one tag id expected (bundles are not objects), got {ids!r}")
        _num(ids[0], f"{f}.id", TAG)
        pws = _get(d, "pose", f)
        position, orientation = _pose(_get(pws, "pose.pose", f"{f}.pose"), f"{f}.pose.pose.pose")
        out.append(Detection(ids[0], None, None, None, position, orientation, None,
                             _frame(_field(pws, "header", {}), f"{f}.pose.header", frame), f))
    return Message(source, index, stamp(header, "header"), frame, tuple(out))


def detection3d(msg: dict, source: str, index: int) -> Message:
    """vision_msgs/Detection3DArray (ROS 2): results[].hypothesis.class_id / .score, bbox.center
    (a Pose) and bbox.size, in the header's frame; the best-scoring hypothesis names the class."""
    header, frame, dets = _array(msg, "detections")
    out = []
    for k, d in enumerate(dets):
        f = f"detections[{k}]"
        results = _get(d, "results", f)
        if not isinstance(results, list) or not results:
            raise Bad(f"{f}.results", "must be a non-empty list of hypotheses")
        best = None
        for j, r in enumerate(results):
            hyp = _field(r, "hypothesis") or r  # ROS 1 vision_msgs: flat id / score
            label = _get(hyp, "class_id" if _field(hyp, "class_id") is not None else "id", f"{f}.results[{j}]")
            score = _num(_get(hyp, "score", f"{f}.results[{j}]"), f"{f}.results[{j}].score")
            if best is None or score > best[1]:
                best = (str(label), score, _covariance(r, f"{f}.results[{j}].pose.covariance"))
        assert best is not None
        position, orientation = _pose(_get(d, "bbox.center", f), f"{f}.bbox.center")
        size = _vec(d, "bbox.size", f, bound=SIZE)
        instance = _field(d, "id")
        out.append(Detection(None, best[0], str(instance) if instance not in (None, "") else None, best[1], position, orientation,
                             size, _frame(_field(d, "header", {}), f"{f}.header", frame), f, best[2]))  # type: ignore[arg-type]
    return Message(source, index, stamp(header, "header"), frame, tuple(out))


def tf(msg: dict, source: str, index: int) -> Message:
    """tf2_msgs/TFMessage: a child frame ar_marker_<id> is tag <id> seen in its parent frame;
    any other transform (an arm's flange in world) is kept for mounted sensors."""
    transforms = _get(msg, "transforms", "")
    if not isinstance(transforms, list):
        raise Bad("transforms", "must be a list")
    dets, frames, stamps = [], [], []
    for k, tr in enumerate(transforms):
        f = f"transforms[{k}]"
        header = _get(tr, "header", f)
        parent = _frame(header, f"{f}.header")
        child = _get(tr, "child_frame_id", f)
        if not isinstance(child, str):
            raise Bad(f"{f}.child_frame_id", "must be a string")
        child = child.lstrip("/")
        position = _vec(tr, "transform.translation", f)
        orientation = _quat(tr, "transform.rotation", f)
        st = stamp(header, f"{f}.header")
        if st is not None:
            stamps.append(st)
        if child.startswith("ar_marker_") and child[len("ar_marker_"):].isdigit() and not check(int(child[len("ar_marker_"):]), TAG):
            dets.append(Detection(int(child[len("ar_marker_"):]), None, None, None, position, orientation, None, parent, f))  # type: ignore[arg-type]
        else:
            frames.append((parent, child, position, orientation))
    return Message(source, index, max(stamps) if stamps else None, dets[0].frame if dets else "", tuple(dets), tuple(frames))  # type: ignore[arg-type]


Reader = Callable[[dict, str, int], Message]
# name -> (reader, the ROS types it reads)
FORMATS: dict[str, tuple[Reader, tuple[str, ...]]] = {
    "alvar": (alvar, ("ar_track_alvar_msgs/msg/AlvarMarkers",)),
    "apriltag": (apriltag, ("apriltag_ros/msg/AprilTagDetectionArray",)),
    "detection3d": (detection3d, ("vision_msgs/msg/Detection3DArray",)),
    "tf": (tf, ("tf2_msgs/msg/TFMessage",)),
}


def guess(msg: object) -> str | None:
    """The format of one message dict, from its fields."""
    if not isinstance(msg, dict):
        return None
    if "markers" in msg:
        return "alvar"
    if "transforms" in msg:
        return "tf"
    dets = msg.get("detections")
    if isinstance(dets, list):
        first = dets[0] if dets and isinstance(dets[0], dict) else {}
        if "results" in first or "bbox" in first:
            return "detection3d"
        return "apriltag"
    return None


def problem(source: str, index: int, bad: Bad) -> Problem:
    return Problem(source, f"message {index}", bad.field, bad.message)
