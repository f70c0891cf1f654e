# p09_cup_upright_nested, initial: a small cup upside down goes upright into the large cup, which stays (upside down is the same box as upright, so box IoU scores the nesting, not the turn)
pmk: 1
scene: p09_cup_upright_nested-initial
lab: ../../lab.yaml
objects:
  - {id: cs1, class: CupSmall, pose: {position: [0.3, 0.25, 0.045], rpy: [3.141593, 0.0, 0.0]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.45, -0.05, 0.055]}}
