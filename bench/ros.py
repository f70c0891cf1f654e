"""ROS ingest benchmark (not a test): a ROS 1 bag of 10,000 AlvarMarkers messages (the wineglass
still, the can moving between the small table and the main table every 50 messages), asserted
with `pmk assert`, against reading and deserialising the same bag with rosbags alone; then
`pmk query temporal` over the episodes it built.

    python bench/ros.py [--messages N]
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PMK = [sys.executable, "-m", "pmk_cli"]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.setdefault("PMK_LAB", "ioc-lab")  # the generated scenes are of the case study's lab
ALVAR = "ar_track_alvar_msgs/msg/AlvarMarkers"


def write(path: Path, n: int) -> None:
    from rosbags.rosbag1 import Writer

    from pmk_cli.perception.ros.bags import typestore

    store = typestore(False)
    T = store.types

    def marker(header, tag, xyz):
        pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=xyz[0], y=xyz[1], z=xyz[2]),
                                           orientation=T["geometry_msgs/msg/Quaternion"](x=1.0, y=0.0, z=0.0, w=0.0))
        return T["ar_track_alvar_msgs/msg/AlvarMarker"](header=header, id=tag, confidence=0,
                                                        pose=T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose))

    with Writer(path) as writer:
        conn = writer.add_connection("/ar_pose_marker", ALVAR, typestore=store)
        for k in range(n):
            sec, nsec = divmod(k * 100_000_000, 1_000_000_000)  # 10 Hz
            header = T["std_msgs/msg/Header"](seq=k, stamp=T["builtin_interfaces/msg/Time"](sec=1000 + sec, nanosec=nsec),
                                              frame_id="fixed_cam_optical_frame")
            can = (-0.05, 0.06, 0.75) if (k // 50) % 2 == 0 else (-0.15, -0.40, 0.85)  # small table / main table
            msg = T[ALVAR](header=header, markers=[marker(header, 1, (-0.05, 0.35, 0.80)), marker(header, 2, can)])
            writer.write(conn, (1000 + sec) * 1_000_000_000 + nsec, store.serialize_ros1(msg, ALVAR))


def raw_read(path: Path) -> float:
    from rosbags.highlevel import AnyReader

    from pmk_cli.perception.ros.bags import typestore

    start = time.perf_counter()
    with AnyReader([path], default_typestore=typestore(False)) as reader:
        for conn, _t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
    return time.perf_counter() - start


def timed(args) -> float:
    start = time.perf_counter()
    subprocess.run(PMK + args, check=True, stdout=subprocess.DEVNULL, env=ENV)
    return time.perf_counter() - start


def main():
    n = int(sys.argv[sys.argv.index("--messages") + 1]) if "--messages" in sys.argv else 10_000
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        bag, kb = tmp / "run.bag", tmp / "run.kb"
        write(bag, n)
        subprocess.run(PMK + ["kb", "init", "--kb", str(kb)], check=True, stdout=subprocess.DEVNULL, env=ENV)
        ingest = timed(["assert", str(bag), "--kb", str(kb)])
        base = raw_read(bag)
        query = min(timed(["query", "temporal", "--json", "--kb", str(kb)]) for _ in range(3))
        at = min(timed(["query", "temporal", "--at", str(1000 + n / 20), "--json", "--kb", str(kb)]) for _ in range(3))
        episodes = subprocess.run(PMK + ["query", "temporal", "--ndjson", "--kb", str(kb)], capture_output=True, text=True, env=ENV).stdout.count("\n")
    print(f"{'measure':46} {'pmk':>12} {'baseline':>12} {'ratio':>7}")
    print(f"{f'assert a bag of {n} AlvarMarkers (msg/s)':46} {n / ingest:12.0f} {n / base:12.0f} {base / ingest:7.2f}  "
          "baseline: rosbags read + deserialise only, in-process")
    print(f"{f'query temporal --json ({episodes} episodes)':46} {query * 1000:10.0f}ms")
    print(f"{'query temporal --at T --json':46} {at * 1000:10.0f}ms")


if __name__ == "__main__":
    main()
