# p21_nest_stack, target (with a simulator's noise): the large bowl onto the plate, the small bowl into it; the small cup into the large cup
pmk: 1
scene: p21_nest_stack-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45279, 0.00033, 0.00929], rpy: [0.0, 0.0, 0.010434]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.59898, 0.30069, 0.05762], rpy: [0.0, 0.0, -0.022551]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.45284, 0.00227, 0.06425], rpy: [0.0, 0.0, -0.03117]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.44696, -0.00082, 0.05327], rpy: [0.0, 0.0, -0.033035]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.59723, 0.2998, 0.05591], rpy: [0.0, 0.0, -0.004426]}}
