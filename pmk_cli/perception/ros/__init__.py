"""Perception input as robots emit it: ROS message dumps (`rostopic echo`, `ros2 topic echo`)
and bags, turned into detections (:mod:`messages`), one module per source:

- :mod:`echo`: the YAML that the echo tools print (multi-document, ROS 1 and ROS 2 spellings);
- :mod:`bags`: ROS 1 .bag and ROS 2 bags (sqlite3, mcap) through rosbags, no ROS needed;
- :mod:`messages`: one reader per message type (FORMATS), from the message as a dict.

What a detection means (which individual, which sensor, where in the world) is the
knowledge base's business: :mod:`pmk_cli.perception.detections`.
"""
