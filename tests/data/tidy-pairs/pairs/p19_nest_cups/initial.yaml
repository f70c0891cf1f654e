# p19_nest_cups, initial: two small cups nest in two large cups that stay (copies: either small cup in either large one)
pmk: 1
scene: p19_nest_cups-initial
lab: ../../lab.yaml
objects:
  - {id: cl1, class: CupLarge, pose: {position: [0.4, 0.25, 0.055]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.35, -0.25, 0.045]}}
  - {id: cl2, class: CupLarge, pose: {position: [0.55, 0.0, 0.055]}}
  - {id: cs2, class: CupSmall, pose: {position: [0.3, 0.0, 0.045]}}
