"""Write examples/run.bag: a ROS 1 bag of what the IOC-Lab's fixed camera saw for ten seconds
(ar_track_alvar's AlvarMarkers on /ar_pose_marker, 1 Hz from t = 20 s): the can slides from
PR3 to PR4 while the wineglass stands on PR5. Needs the `ros` extra (rosbags):

    python examples/make_run_bag.py            # then: pmk assert examples/run.bag --topic /ar_pose_marker

The fixed camera looks down from (0.45, 0, 1.0) (REP-103 optical frame, turned 180 degrees
about x): a tag at world (x, y, z) is at camera (x - 0.45, -y, 1.0 - z), on its object's top face.
"""

from pathlib import Path

from rosbags.rosbag1 import Writer

from pmk_cli.perception.ros.bags import typestore

ALVAR = "ar_track_alvar_msgs/msg/AlvarMarkers"
FRAME = "fixed_cam_optical_frame"


def markers(store, sec: int, tags: list[tuple[int, tuple[float, float, float]]]):
    T = store.types
    header = T["std_msgs/msg/Header"](seq=sec, stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0), frame_id=FRAME)
    out = []
    for tag, (x, y, z) in tags:
        pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=z),
                                           orientation=T["geometry_msgs/msg/Quaternion"](x=1.0, y=0.0, z=0.0, w=0.0))
        out.append(T["ar_track_alvar_msgs/msg/AlvarMarker"](header=header, id=tag, confidence=0,
                                                            pose=T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)))
    return T[ALVAR](header=header, markers=out)


def main(path: Path) -> None:
    store = typestore(False)
    path.unlink(missing_ok=True)
    with Writer(path) as writer:
        conn = writer.add_connection("/ar_pose_marker", ALVAR, typestore=store)
        for step in range(10):
            sec = 20 + step
            can_y = -0.06 + 0.12 * step / 9  # world y of the can: PR3 (-0.06) to PR4 (+0.06)
            msg = markers(store, sec, [(1, (-0.12, -0.45, 0.77)), (2, (-0.05, round(-can_y, 4), 0.75))])
            writer.write(conn, sec * 1_000_000_000, store.serialize_ros1(msg, ALVAR))


if __name__ == "__main__":
    main(Path(__file__).with_name("run.bag"))
