# p40_too_wide, initial: a melon (0.16 m, no narrower part) and an apple should go into the clear box: the melon fits no gripper
pmk: 1
scene: p40_too_wide-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.6, 0.0, 0.075]}}
  - {id: me1, class: Melon, pose: {position: [0.3, 0.3, 0.075]}}
  - {id: ap1, class: Apple, pose: {position: [0.3, -0.3, 0.0375]}}
