"""ROS 1 .bag and ROS 2 bags (a directory with metadata.yaml and sqlite3 or mcap storage), read
with rosbags: no ROS installation. Message types come from the bag's own definitions when it
carries them, else from pmk's copies of the standard ones (:data:`DEFINITIONS`)."""

from __future__ import annotations

from pathlib import Path

from pmk_cli.errors import InputError, Problem, UsageError, install_hint
from pmk_cli.perception.ros.messages import FORMATS, Bad, Message, problem

# The .msg definitions of the detection types pmk reads (from their ROS packages), for bags that
# do not carry them and for the tests that write bags.
DEFINITIONS = {
    "ar_track_alvar_msgs/msg/AlvarMarker": "std_msgs/Header header\nuint32 id\nuint32 confidence\ngeometry_msgs/PoseStamped pose\n",
    "ar_track_alvar_msgs/msg/AlvarMarkers": "std_msgs/Header header\nar_track_alvar_msgs/AlvarMarker[] markers\n",
    "apriltag_ros/msg/AprilTagDetection": "int32[] id\nfloat64[] size\ngeometry_msgs/PoseWithCovarianceStamped pose\n",
    "apriltag_ros/msg/AprilTagDetectionArray": "std_msgs/Header header\napriltag_ros/AprilTagDetection[] detections\n",
    "vision_msgs/msg/ObjectHypothesis": "string class_id\nfloat64 score\n",
    "vision_msgs/msg/ObjectHypothesisWithPose": "vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose\n",
    "vision_msgs/msg/BoundingBox3D": "geometry_msgs/Pose center\ngeometry_msgs/Vector3 size\n",
    "vision_msgs/msg/Detection3D": "std_msgs/Header header\nvision_msgs/ObjectHypothesisWithPose[] results\nvision_msgs/BoundingBox3D bbox\nstring id\n",
    "vision_msgs/msg/Detection3DArray": "std_msgs/Header header\nvision_msgs/Detection3D[] detections\n",
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",  # not in rosbags' ROS 1 store
}


def _rosbags() -> None:
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise UsageError("reading bags needs rosbags", hint=f"{install_hint('ros')}; echo dumps need nothing") from None


def typestore(ros2: bool):
    """A rosbags type store with the standard messages and pmk's detection types."""
    _rosbags()
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    types: dict = {}
    for name, text in DEFINITIONS.items():
        if name not in store.types:  # the store's own definition wins
            types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


def is_bag(path: Path) -> bool:
    return path.suffix == ".bag" or (path.is_dir() and (path / "metadata.yaml").exists()) or path.suffix in (".mcap", ".db3")


def read(path: Path, topics: list[str] | None, fmt: str | None) -> list[Message]:
    _rosbags()
    from rosbags.highlevel import AnyReader

    name = str(path)
    readable = {t: kind for kind, (_r, types) in FORMATS.items() for t in types}
    problems: list[Problem] = []
    out: list[Message] = []
    bag = path.parent if path.suffix in (".mcap", ".db3") and (path.parent / "metadata.yaml").exists() else path
    try:
        with AnyReader([bag], default_typestore=typestore(ros2=bag.is_dir())) as reader:
            # --topic chooses the detections; transforms (/tf, /tf_static) are always read, for mounted sensors
            conns = [c for c in reader.connections if (fmt or c.msgtype in readable)
                     and (not topics or c.topic in topics or readable.get(c.msgtype) == "tf")]
            if not [c for c in conns if not topics or c.topic in topics]:
                have = ", ".join(sorted(f"{c.topic} ({c.msgtype})" for c in reader.connections)) or "none"
                raise InputError([Problem(name, "", "--topic" if topics else "", f"no topic with a message pmk reads; the bag has: {have}")])
            for k, (conn, _ts, raw) in enumerate(reader.messages(connections=conns)):
                source = f"{name} {conn.topic}"
                try:
                    msg = reader.deserialize(raw, conn.msgtype)  # read as it is: no dict conversion
                    read = FORMATS[fmt or readable[conn.msgtype]][0](msg, source, k)  # type: ignore[arg-type]
                    if topics and conn.topic not in topics:  # a transform topic read for its frames only
                        read = Message(read.source, read.index, read.stamp, read.frame, (), read.transforms)
                    out.append(read)
                except Bad as bad:
                    problems.append(problem(source, k, bad))
    except InputError:
        raise
    except Exception as exc:  # rosbags' errors for truncated or foreign files: one clear line
        raise InputError([Problem(name, "", "", f"cannot read the bag: {type(exc).__name__}: {exc}")],
                         hint="is it a complete ROS 1 .bag or ROS 2 bag directory?") from None
    if problems:
        raise InputError(problems, hint="fix or drop the listed messages; nothing was changed")
    return out
