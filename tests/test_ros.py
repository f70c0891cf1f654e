"""ROS input: echo dumps (ROS 1 and ROS 2 styles) and real bags written with rosbags; world
poses against transforms worked out by hand (ioc-lab.md's frames); provenance; what is skipped;
bad input refused with the KB unchanged."""

import json
from pathlib import Path

import pytest

ROS = Path(__file__).parent / "data" / "ros"
# fixedCam's optical frame: (0.45, 0, 1.0), rotated 180 degrees about x (looking down), so a
# point (x, y, z) seen by it is at (0.45 + x, -y, 1.0 - z) in the world; a tag facing the
# camera has orientation (1, 0, 0, 0) there, identity in the world; the box centre is half the
# object's height below its tag.
WINEGLASS = [0.40, -0.35, 0.11]  # tag 1 at (-0.05, 0.35, 0.80): top at z 0.20, height 0.18
CAN = [0.40, -0.06, 0.175]       # tag 2 at (-0.05, 0.06, 0.75): top at z 0.25, height 0.15


def _features(run, obj):
    return run.json("query", "features", obj)


def _close(a, b):
    return all(abs(x - y) < 1e-9 for x, y in zip(a, b))


def test_alvar_echo_ros1(run):
    result = run("assert", str(ROS / "alvar-ros1.txt"), "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["asserted"] == ["can01", "wineglass01"]
    assert data["perception"]["skipped"] == [{"source": str(ROS / "alvar-ros1.txt"), "message": 0, "field": "markers[1]",
                                              "reason": "tag 9 is not on any known object"}]
    assert "tag 9 is not on any known object; not asserted" in result.stderr
    glass, can = _features(run, "wineglass01"), _features(run, "can01")
    assert _close(glass["position"], WINEGLASS) and glass["orientation"] == [0.0, 0.0, 0.0, 1.0]
    assert _close(can["position"], CAN)
    assert glass["provenance"] == {"sensor": "fixedCam", "process": "FixedCamNode", "stamp": 100.0,
                                   "origin": f"{ROS / 'alvar-ros1.txt'} #0 markers[0]"}
    assert can["provenance"]["stamp"] == 101.5  # padded nsecs: 101 s + 500000000 ns
    # the paper's situation follows from the perceived poses
    facts = run.json("query", "spatial", "--relation", "inside")
    assert {"subject": "wineglass01", "relation": "inside", "object": "box01"} in facts


def test_unknown_tag_is_an_error_with_strict(run, kb):
    before = kb.read_bytes()
    result = run("assert", str(ROS / "alvar-ros1.txt"), "--strict")
    assert result.exit_code == 2
    assert "message 0, field 'markers[1].id': tag 9 is not on any known object (--strict)" in result.stderr
    assert kb.read_bytes() == before


def test_apriltag_echo_ros1(run):
    assert run("assert", str(ROS / "apriltag-ros1.txt")).exit_code == 0
    cup = _features(run, "cup01")
    assert _close(cup["position"], [0.55, -0.60, 0.05])  # tag at (0.10, 0.60, 0.90): top at 0.10, height 0.10
    regions = {r["region"]: r for r in run.json("query", "placement", "cup01")["regions"]}
    assert regions["PR2"]["occupied_by"] == ["cup01"]


def test_detection3d_echo_ros2_classes_and_scores(run):
    result = run("assert", str(ROS / "detection3d-ros2.txt"), "--min-score", "0.5", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["asserted"] == ["mug_7"] and data["perception"]["low_score"] == 1
    mug = _features(run, "mug_7")
    assert mug["class"] == "Cup" and mug["size"] == [0.08, 0.08, 0.1]
    assert _close(mug["position"], [0.55, 0.50, 0.10])  # the box centre itself: (0.10, -0.50, 0.90)
    assert mug["provenance"]["stamp"] == pytest.approx(1700000000.25)
    # without the threshold, "wine glass" is no class of the KB: reported, not asserted
    result = run("assert", str(ROS / "detection3d-ros2.txt"), "--json")
    assert "detector class 'wine glass' is no class" in result.stderr


def _echo(tmp_path, text: str) -> str:
    path = tmp_path / "dump.txt"
    path.write_text(text)
    return str(path)


ONE_TAG = (ROS / "alvar-ros1.txt").read_text().split("---")[1]  # the message with tag 2


@pytest.mark.parametrize("change, field", [
    (("w: 0.0", "w: 0.5"), "markers[0].pose.pose.orientation"),       # a non-unit quaternion
    (('"fixed_cam_optical_frame"', '"mystery_frame"'), "markers[0] frame_id"),  # an unknown frame
    (("x: -0.05", "x: .nan"), "markers[0].pose.pose.position.x"),
    (("id: 2", "id: two"), "markers[0].id"),
])
def test_bad_messages_exit_2_naming_message_and_field(run, kb, tmp_path, change, field):
    before = kb.read_bytes()
    result = run("assert", _echo(tmp_path, ONE_TAG.replace(*change)))
    assert result.exit_code == 2, result.output
    assert f"message 0, field '{field}'" in result.stderr
    assert "Traceback" not in result.output
    assert kb.read_bytes() == before


def test_out_of_range_is_reported_and_force_asserts_it(run, tmp_path):
    far = ONE_TAG.replace("z: 0.75", "z: 1.6")  # 1.6 m from fixedCam: beyond its 1.5 m
    result = run("assert", _echo(tmp_path, far), "--json")
    assert json.loads(result.stdout)["asserted"] == []
    assert "outside its range 0.3..1.5 m" in result.stderr
    assert json.loads(run("assert", _echo(tmp_path, far), "--force", "--json").stdout)["asserted"] == ["can01"]


ARM_TAG = """header:
  stamp: {secs: 300, nsecs: 0}
  frame_id: attached_cam_optical_frame
markers:
- header: {stamp: {secs: 300, nsecs: 0}, frame_id: attached_cam_optical_frame}
  id: 3
  confidence: 0
  pose:
    header: {stamp: {secs: 300, nsecs: 0}, frame_id: attached_cam_optical_frame}
    pose:
      position: {x: 0.0, y: 0.0, z: 0.4}
      orientation: {x: 1.0, y: 0.0, z: 0.0, w: 0.0}
"""
# The left arm's flange at (0.40, 0.45, 0.60) pointing down (180 degrees about x); the camera
# 0.05 m along the flange's z: at (0.40, 0.45, 0.55) in the world, looking down. Tag 3 (cup01)
# 0.40 m in front of it: top at z 0.15, box centre at 0.10, on the serving table.
CUP_ON_SERVING_TABLE = [0.40, 0.45, 0.10]


def test_arm_mounted_camera_with_the_arms_pose_given(run, tmp_path):
    dump = _echo(tmp_path, ARM_TAG)
    result = run("assert", dump)
    assert result.exit_code == 2 and "attachedCam is mounted on yumi_left_arm" in result.stderr
    assert run("assert", dump, "--mount-pose", "0.40,0.45,0.60,1,0,0,0").exit_code == 0
    cup = _features(run, "cup01")
    assert _close(cup["position"], CUP_ON_SERVING_TABLE)
    assert cup["provenance"]["sensor"] == "attachedCam" and cup["provenance"]["process"] == "AttachedCamNode"
    assert {"subject": "cup01", "relation": "on", "object": "servingTable"} in run.json("query", "spatial", "--subject", "cup01")


# ---- bags, written with rosbags' own writers -----------------------------------------------
def _alvar(store, ros2: bool, sec: int, tag: int, frame: str, xyz):
    T = store.types
    stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0)
    header = T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame) if ros2 else T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame)
    pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=xyz[0], y=xyz[1], z=xyz[2]),
                                       orientation=T["geometry_msgs/msg/Quaternion"](x=1.0, y=0.0, z=0.0, w=0.0))
    marker = T["ar_track_alvar_msgs/msg/AlvarMarker"](header=header, id=tag, confidence=0,
                                                      pose=T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose))
    return T["ar_track_alvar_msgs/msg/AlvarMarkers"](header=header, markers=[marker])


def _tf(store, ros2: bool, sec: int, child: str, xyz, q):
    T = store.types
    stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0)
    header = T["std_msgs/msg/Header"](stamp=stamp, frame_id="world") if ros2 else T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id="world")
    tr = T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
                                          rotation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]))
    return T["tf2_msgs/msg/TFMessage"](transforms=[T["geometry_msgs/msg/TransformStamped"](header=header, child_frame_id=child, transform=tr)])


ALVAR, TF = "ar_track_alvar_msgs/msg/AlvarMarkers", "tf2_msgs/msg/TFMessage"


def write_bag(path: Path, kind: str, messages):
    """messages: (topic, msgtype, sec, build(store, ros2) -> message)."""
    from pmk_cli.perception.ros.bags import typestore

    ros2 = kind != "ros1"
    store = typestore(ros2)
    if kind == "ros1":
        from rosbags.rosbag1 import Writer

        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3)
    with writer:
        conns = {}
        for topic, msgtype, sec, build in messages:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=store)
            msg = build(store, ros2)
            data = store.serialize_cdr(msg, msgtype) if ros2 else store.serialize_ros1(msg, msgtype)
            writer.write(conns[topic], sec * 1_000_000_000, data)
    return path


@pytest.mark.parametrize("kind", ["ros1", "sqlite3", "mcap"])
def test_bags(run, tmp_path, kind):
    path = tmp_path / ("scene.bag" if kind == "ros1" else f"scene_{kind}")
    write_bag(path, kind, [
        ("/ar_pose_marker", ALVAR, 10, lambda s, r: _alvar(s, r, 10, 1, "fixed_cam_optical_frame", (-0.05, 0.35, 0.80))),
        ("/ar_pose_marker", ALVAR, 11, lambda s, r: _alvar(s, r, 11, 2, "fixed_cam_optical_frame", (-0.05, 0.06, 0.75))),
        ("/tf", TF, 12, lambda s, r: _tf(s, r, 12, "yumi_left_arm", (0.40, 0.45, 0.60), (1.0, 0.0, 0.0, 0.0))),
        ("/arm_cam/markers", ALVAR, 13, lambda s, r: _alvar(s, r, 13, 3, "attached_cam_optical_frame", (0.0, 0.0, 0.4))),
    ])
    data = run.json("assert", str(path))
    assert data["asserted"] == ["can01", "cup01", "wineglass01"] and data["perception"]["messages"] == 4
    assert _close(_features(run, "wineglass01")["position"], WINEGLASS)
    assert _close(_features(run, "can01")["position"], CAN)
    assert _close(_features(run, "cup01")["position"], CUP_ON_SERVING_TABLE)  # the arm's pose from /tf
    only = run.json("assert", str(path), "--topic", "/arm_cam/markers")
    assert only["perception"]["messages"] == 2 and only["asserted"] == ["cup01"]  # /tf is read for the arm's pose


def test_truncated_bag_exits_2_with_kb_unchanged(run, kb, tmp_path):
    path = write_bag(tmp_path / "cut.bag", "ros1", [
        ("/ar_pose_marker", ALVAR, 10, lambda s, r: _alvar(s, r, 10, 1, "fixed_cam_optical_frame", (-0.05, 0.35, 0.80)))])
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    before = kb.read_bytes()
    result = run("assert", str(path))
    assert result.exit_code == 2 and f"{path}: cannot read the bag" in result.stderr
    assert "Traceback" not in result.output and kb.read_bytes() == before


def test_a_bag_without_detections_names_its_topics(run, tmp_path):
    path = write_bag(tmp_path / "tf.bag", "ros1", [("/tf", TF, 1, lambda s, r: _tf(s, r, 1, "yumi_left_arm", (0, 0, 0), (0, 0, 0, 1)))])
    result = run("assert", str(path), "--topic", "/camera/image")
    assert result.exit_code == 2 and "/tf (tf2_msgs/msg/TFMessage)" in result.stderr


# ---- temporal context ------------------------------------------------------------------------
def _stamped(tmp_path, name, stamp, position):
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"pmk: 1\nstamp: {stamp}\nobjects:\n  - {{id: can01, class: Can, pose: {{position: {position}}}}}\n")
    return str(path)


def test_episodes_over_stamped_scenes(run, tmp_path):
    assert run("assert", _stamped(tmp_path, "a", 10.0, "[0.40, -0.06, 0.175]")).exit_code == 0  # on smallTable
    assert run("assert", _stamped(tmp_path, "b", 20.0, "[0.30, 0.20, 0.075]")).exit_code == 0   # on mainTable
    episodes = run.json("query", "temporal")
    on = {(e["object"], e["start"], e["end"]): e["id"] for e in episodes if e["subject"] == "can01" and e["relation"] == "on"}
    assert set(on) == {("smallTable", 10.0, 20.0), ("mainTable", 20.0, None)}
    assert {"subject": "can01", "relation": "on", "object": "smallTable"} in run.json("query", "temporal", "--at", "15")
    assert {"subject": "can01", "relation": "on", "object": "mainTable"} not in run.json("query", "temporal", "--at", "15")
    assert {"subject": "can01", "relation": "on", "object": "mainTable"} in run.json("query", "temporal", "--at", "25")
    first, second = on[("smallTable", 10.0, 20.0)], on[("mainTable", 20.0, None)]
    assert run.json("query", "temporal", "--allen", first, second)["relation"] == "meets"
    assert run.json("query", "temporal", "--allen", second, first)["relation"] == "metBy"
    # episodes are in the KB for SPARQL too
    rows = run.json("query", "sparql", "PREFIX pmk: <https://w3id.org/pmk#> SELECT ?e WHERE { ?e a pmk:Episode ; "
                    "pmk:episodeRelation pmk:on ; pmk:start ?s ; pmk:end ?e2 FILTER(?s = 10 && ?e2 = 20) }")
    assert len(rows) >= 1
    # an older stamp does not rewrite history
    result = run("assert", _stamped(tmp_path, "c", 5.0, "[0.40, -0.06, 0.175]"))
    assert "older than the latest episode change" in result.stderr


@pytest.mark.parametrize("a, b, name", [
    ((0, 1), (2, 3), "before"), ((2, 3), (0, 1), "after"), ((0, 2), (2, 3), "meets"), ((0, 2), (1, 3), "overlaps"),
    ((1, 3), (0, 2), "overlappedBy"), ((1, 2), (0, 3), "during"), ((0, 3), (1, 2), "temporallyContains"),
    ((0, 1), (0, 2), "starts"), ((0, 2), (0, 1), "startedBy"), ((1, 2), (0, 2), "finishes"), ((0, 2), (1, 2), "finishedBy"),
    ((0, 1), (0, 1), "equals"), ((2, 3), (0, 2), "metBy"),
])
def test_allen_relations(a, b, name):
    from pmk_cli.situation.temporal import allen

    assert allen(a, b) == name


TF_ECHO = """transforms:
  -
    header:
      seq: 0
      stamp:
        secs: 50
        nsecs: 0
      frame_id: "fixed_cam_optical_frame"
    child_frame_id: "ar_marker_1"
    transform:
      translation:
        x: -0.05
        y: 0.35
        z: 0.8
      rotation:
        x: 1.0
        y: 0.0
        z: 0.0
        w: 0.0
---
"""


def test_tf_echo_markers(run, tmp_path):
    result = run("assert", _echo(tmp_path, TF_ECHO), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["asserted"] == ["wineglass01"]
    assert _close(_features(run, "wineglass01")["position"], WINEGLASS)


def test_outside_the_observed_region_is_reported(run, tmp_path):
    beyond = ONE_TAG.replace("x: -0.05", "x: 0.40")  # world x 0.85: past the main table's far edge (0.75)
    result = run("assert", _echo(tmp_path, beyond), "--json")
    assert json.loads(result.stdout)["asserted"] == []
    assert "outside mainTable, the region fixedCam observes" in result.stderr
