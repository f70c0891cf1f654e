# p20_nest_bowls, target (with a simulator's noise): the large bowl moves, then the small bowl nests in it
pmk: 1
scene: p20_nest_bowls-target
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.55139, 0.00074, 0.04304], rpy: [0.0, 0.0, -0.046465]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.54725, 0.00284, 0.03521], rpy: [0.0, 0.0, -0.00593]}}
