# p06_drill_stand, initial: a power drill lying on its side stands up; a standing book stays beside its target
pmk: 1
scene: p06_drill_stand-initial
lab: ../../lab.yaml
objects:
  - {id: dr1, class: PowerDrill, pose: {position: [0.35, 0.3, 0.035], rpy: [1.570796, 0.0, 0.4]}}
  - {id: bk1, class: Book, pose: {position: [0.6, 0.14, 0.11]}}
