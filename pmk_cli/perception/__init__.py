"""Perception: what robots emit and what sensors can see. The scene file format
(:mod:`scene`), ROS input (:mod:`ros`: echo dumps, bags, the message shapes), reading any
input (:mod:`inputs`), detections -> individuals in the world frame (:mod:`detections`), and
sensor reasoning, `pmk query perception` (:mod:`sensors`).

Imports: :mod:`pmk_cli.world`, :mod:`pmk_cli.situation`, :mod:`pmk_cli.reasoning`,
:mod:`pmk_cli.storage`.
"""
