# p09_cup_upright_nested, target (with a simulator's noise): a small cup upside down goes upright into the large cup, which stays (upside down is the same box as upright, so box IoU scores the nesting, not the turn)
pmk: 1
scene: p09_cup_upright_nested-target
lab: ../../lab.yaml
objects:
  - {id: cl1, class: CupLarge, pose: {position: [0.45071, -0.04803, 0.05674], rpy: [0.0, 0.0, 0.043887]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.45315, -0.05207, 0.052], rpy: [3.141593, 0.0, -0.036817]}}
