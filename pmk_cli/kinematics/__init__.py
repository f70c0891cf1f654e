"""Kinematics from a robot's own description: URDF (and SRDF) read without ROS (:mod:`urdf`),
forward kinematics with numpy, and an arm's reach map built from it (:mod:`reachmap`), which
the one reach decision (pmk_cli.planning.reach, through pmk_cli.world.model.Arm) reads.

Imports: errors (and numpy, inside the functions that compute).
"""
