# p05_shampoo_stand, initial: two identical shampoo bottles lying (along y and along x) stand up side by side
pmk: 1
scene: p05_shampoo_stand-initial
lab: ../../lab.yaml
objects:
  - {id: sh1, class: ShampooBottle, pose: {position: [0.3, -0.35, 0.0325], rpy: [1.570796, 0.0, 0.0]}}
  - {id: sh2, class: ShampooBottle, pose: {position: [0.3, 0.2, 0.0325], rpy: [1.570796, 0.0, 1.570796]}}
