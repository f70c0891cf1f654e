# p11_cans_in_box, target (with a simulator's noise): two chips cans (one lying along x, one standing) and a shampoo bottle stand side by side in the clear box
pmk: 1
scene: p11_cans_in_box-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.59666, 0.09684, 0.07252], rpy: [0.0, 0.0, 0.041534]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.47145, 0.1031, 0.13566], rpy: [0.0, 0.0, 0.026174]}}
  - {id: cc2, class: ChipsCan, pose: {position: [0.55825, 0.10276, 0.13523], rpy: [0.0, 0.0, -0.000741]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.66008, 0.09844, 0.11232], rpy: [0.0, 0.0, -0.020447]}}
