# p04_drill_on_side, initial: an upright power drill is laid on its side next to a chips can that stays
pmk: 1
scene: p04_drill_on_side-initial
lab: ../../lab.yaml
objects:
  - {id: dr1, class: PowerDrill, pose: {position: [0.3, 0.25, 0.11]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.5, 0.08, 0.125]}}
