# p04_drill_on_side, target (with a simulator's noise): an upright power drill is laid on its side next to a chips can that stays
pmk: 1
scene: p04_drill_on_side-target
lab: ../../lab.yaml
objects:
  - {id: dr1, class: PowerDrill, pose: {position: [0.50277, -0.1115, 0.03775], rpy: [1.570796, 0.0, -0.03485]}}
