# p05_shampoo_stand, target (with a simulator's noise): two identical shampoo bottles lying (along y and along x) stand up side by side
pmk: 1
scene: p05_shampoo_stand-target
lab: ../../lab.yaml
objects:
  - {id: sh1, class: ShampooBottle, pose: {position: [0.50091, -0.00305, 0.10247], rpy: [0.0, 0.0, 0.037247]}}
  - {id: sh2, class: ShampooBottle, pose: {position: [0.49957, 0.09115, 0.09762], rpy: [0.0, 0.0, 0.012554]}}
