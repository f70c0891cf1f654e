# p33_swap_cycle, initial: a chips can, a shampoo bottle and a large cup each go where the next one stands (a cycle of three)
pmk: 1
scene: p33_swap_cycle-initial
lab: ../../lab.yaml
objects:
  - {id: cc1, class: ChipsCan, pose: {position: [0.35, -0.25, 0.125]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.35, 0.0, 0.1]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.35, 0.25, 0.055]}}
