# p20_nest_bowls, initial: the large bowl moves, then the small bowl nests in it
pmk: 1
scene: p20_nest_bowls-initial
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.45, 0.25, 0.045]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.35, -0.25, 0.025]}}
