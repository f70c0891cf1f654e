# p11_cans_in_box, initial: two chips cans (one lying along x, one standing) and a shampoo bottle stand side by side in the clear box
pmk: 1
scene: p11_cans_in_box-initial
lab: ../../lab.yaml
objects:
  - {id: cc1, class: ChipsCan, pose: {position: [0.3, 0.3, 0.0375], rpy: [1.570796, 0.0, 1.570796]}}
  - {id: cc2, class: ChipsCan, pose: {position: [0.3, -0.3, 0.125]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.4, -0.45, 0.1]}}
  - {id: bx1, class: ClearBox, pose: {position: [0.6, 0.1, 0.075]}}
