# p23_fruit_box_many, initial: three identical apples and two oranges fill the clear box in a 3 x 2 grid
pmk: 1
scene: p23_fruit_box_many-initial
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.6, -0.1, 0.075]}}
  - {id: ap1, class: Apple, pose: {position: [0.25, 0.3, 0.0375]}}
  - {id: ap2, class: Apple, pose: {position: [0.38, 0.3, 0.0375]}}
  - {id: ap3, class: Apple, pose: {position: [0.25, 0.45, 0.0375]}}
  - {id: or1, class: Orange, pose: {position: [0.25, -0.4, 0.035]}}
  - {id: or2, class: Orange, pose: {position: [0.38, -0.4, 0.035]}}
