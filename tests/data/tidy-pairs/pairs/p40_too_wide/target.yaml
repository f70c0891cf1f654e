# p40_too_wide, target (with a simulator's noise): a melon (0.16 m, no narrower part) and an apple should go into the clear box: the melon fits no gripper
pmk: 1
scene: p40_too_wide-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.60113, -0.00036, 0.0734], rpy: [0.0, 0.0, -0.034781]}}
  - {id: me1, class: Melon, pose: {position: [0.51817, -0.00018, 0.08687], rpy: [0.0, 0.0, -0.009103]}}
  - {id: ap1, class: Apple, pose: {position: [0.69715, 0.00182, 0.04757], rpy: [0.0, 0.0, 0.039826]}}
