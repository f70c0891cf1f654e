# p22_fruit_box, target (with a simulator's noise): an apple, an orange and a banana go side by side into the clear box (the banana turned along y)
pmk: 1
scene: p22_fruit_box-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.60177, -0.00034, 0.07565], rpy: [0.0, 0.0, 0.04457]}}
  - {id: ap1, class: Apple, pose: {position: [0.47937, -0.06691, 0.04904], rpy: [0.0, 0.0, 0.012093]}}
  - {id: or1, class: Orange, pose: {position: [0.47942, 0.05655, 0.04581], rpy: [0.0, 0.0, -0.011137]}}
  - {id: bn1, class: Banana, pose: {position: [0.67766, 0.00046, 0.03152], rpy: [0.0, 0.0, 1.600803]}}
