# p18_stack_reversed, initial: a large plate lies on a small one; the target has the small one on the large one, at the same place
pmk: 1
scene: p18_stack_reversed-initial
lab: ../../lab.yaml
objects:
  - {id: ps1, class: PlateSmall, pose: {position: [0.4, 0.2, 0.0075]}}
  - {id: pl1, class: PlateLarge, pose: {position: [0.4, 0.2, 0.025]}}
