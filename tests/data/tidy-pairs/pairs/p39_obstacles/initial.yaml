# p39_obstacles, initial: a crowded table: an apple, a shampoo bottle and a small cup go into the clear box between a drill, a cereal box and books that stay
pmk: 1
scene: p39_obstacles-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.62, 0.0, 0.075]}}
  - {id: dr1, class: PowerDrill, pose: {position: [0.62, 0.22, 0.11]}}
  - {id: cb1, class: CerealBox, pose: {position: [0.62, -0.2, 0.14]}}
  - {id: bk1, class: Book, pose: {position: [0.38, 0.12, 0.11], rpy: [0.0, 0.0, 1.570796]}}
  - {id: bk2, class: Book, pose: {position: [0.38, -0.12, 0.11], rpy: [0.0, 0.0, 1.570796]}}
  - {id: ap1, class: Apple, pose: {position: [0.22, 0.3, 0.0375]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.22, -0.3, 0.1]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.22, 0.0, 0.045]}}
