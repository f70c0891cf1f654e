# p18_stack_reversed, target (with a simulator's noise): a large plate lies on a small one; the target has the small one on the large one, at the same place
pmk: 1
scene: p18_stack_reversed-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.39676, 0.19773, 0.01152], rpy: [0.0, 0.0, 0.030496]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.39847, 0.20101, 0.02476], rpy: [0.0, 0.0, 0.04955]}}
