# p44_goal12, initial: 12 items: two chips cans upright into the clear box, three identical mugs in a row (one already in place), a plate lid on a bowl, a cup nested, two plates stacked
pmk: 1
scene: p44_goal12-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.65, -0.2, 0.075]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.25, -0.5, 0.0375], rpy: [1.570796, 0.0, 0.0]}}
  - {id: cc2, class: ChipsCan, pose: {position: [0.36, -0.5, 0.125]}}
  - {id: mg1, class: Mug, pose: {position: [0.25, 0.45, 0.0475]}}
  - {id: mg2, class: Mug, pose: {position: [0.4, 0.55, 0.0475]}}
  - {id: mg3, class: Mug, pose: {position: [0.7, 0.15, 0.0475]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.25, 0.25, 0.0075]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.45, 0.35, 0.045]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.3, 0.05, 0.055]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.15, 0.05, 0.045]}}
  - {id: pl1, class: PlateLarge, pose: {position: [0.3, -0.22, 0.01]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.55, -0.52, 0.01]}}
  - {id: bk1, class: Book, pose: {position: [0.55, 0.55, 0.11]}}
  - {id: dr1, class: PowerDrill, pose: {position: [0.9, 0.45, 0.11]}}
