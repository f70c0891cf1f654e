# p06_drill_stand, target (with a simulator's noise): a power drill lying on its side stands up; a standing book stays beside its target
pmk: 1
scene: p06_drill_stand-target
lab: ../../lab.yaml
objects:
  - {id: dr1, class: PowerDrill, pose: {position: [0.59896, -0.02026, 0.11049], rpy: [0.0, 0.0, 0.044586]}}
