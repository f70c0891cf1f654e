# p39_obstacles, target (with a simulator's noise): a crowded table: an apple, a shampoo bottle and a small cup go into the clear box between a drill, a cereal box and books that stay
pmk: 1
scene: p39_obstacles-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.62055, 0.0012, 0.07658], rpy: [0.0, 0.0, 0.026379]}}
  - {id: ap1, class: Apple, pose: {position: [0.4869, 0.06332, 0.04712], rpy: [0.0, 0.0, 0.027624]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.62331, -0.0608, 0.10775], rpy: [0.0, 0.0, 0.0157]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.7518, 0.05785, 0.05737], rpy: [0.0, 0.0, -0.025924]}}
