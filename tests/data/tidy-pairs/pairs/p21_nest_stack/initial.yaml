# p21_nest_stack, initial: the large bowl onto the plate, the small bowl into it; the small cup into the large cup
pmk: 1
scene: p21_nest_stack-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45, 0.0, 0.01]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.3, 0.4, 0.045]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.3, -0.4, 0.025]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.6, 0.3, 0.055]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.6, -0.3, 0.045]}}
