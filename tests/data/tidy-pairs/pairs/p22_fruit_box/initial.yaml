# p22_fruit_box, initial: an apple, an orange and a banana go side by side into the clear box (the banana turned along y)
pmk: 1
scene: p22_fruit_box-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.6, 0.0, 0.075]}}
  - {id: ap1, class: Apple, pose: {position: [0.3, 0.35, 0.0375]}}
  - {id: or1, class: Orange, pose: {position: [0.3, -0.35, 0.035]}}
  - {id: bn1, class: Banana, pose: {position: [0.25, 0.0, 0.02], rpy: [0.0, 0.0, 0.3]}}
