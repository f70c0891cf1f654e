# p41_goal6, initial: 6 items: fruit and an upright chips can into the clear box, a mug lying on its side stood up, a notebook laid flat; a drill stays
pmk: 1
scene: p41_goal6-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.65, -0.15, 0.075]}}
  - {id: ap1, class: Apple, pose: {position: [0.25, -0.45, 0.0375]}}
  - {id: or1, class: Orange, pose: {position: [0.38, -0.45, 0.035]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.25, 0.0, 0.0375], rpy: [1.570796, 0.0, 1.570796]}}
  - {id: mg1, class: Mug, pose: {position: [0.45, 0.1, 0.0575], rpy: [0.0, 1.570796, 0.5]}}
  - {id: nb1, class: Notebook, pose: {position: [0.4, 0.45, 0.0525]}}
  - {id: dr1, class: PowerDrill, pose: {position: [0.75, 0.25, 0.11]}}
