# p33_swap_cycle, target (with a simulator's noise): a chips can, a shampoo bottle and a large cup each go where the next one stands (a cycle of three)
pmk: 1
scene: p33_swap_cycle-target
lab: ../../lab.yaml
objects:
  - {id: cc1, class: ChipsCan, pose: {position: [0.35001, -0.00342, 0.126], rpy: [0.0, 0.0, -0.022709]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.35014, 0.25328, 0.10031], rpy: [0.0, 0.0, 0.038549]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.34878, -0.24792, 0.05383], rpy: [0.0, 0.0, -0.034742]}}
