# p23_fruit_box_many, target (with a simulator's noise): three identical apples and two oranges fill the clear box in a 3 x 2 grid
pmk: 1
scene: p23_fruit_box_many-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.60048, -0.10296, 0.07456], rpy: [0.0, 0.0, 0.048001]}}
  - {id: ap2, class: Apple, pose: {position: [0.47898, -0.16873, 0.04583], rpy: [0.0, 0.0, 0.008633]}}
  - {id: ap3, class: Apple, pose: {position: [0.59837, -0.17267, 0.05036], rpy: [0.0, 0.0, 0.039292]}}
  - {id: ap1, class: Apple, pose: {position: [0.72301, -0.17331, 0.04617], rpy: [0.0, 0.0, 0.04426]}}
  - {id: or2, class: Orange, pose: {position: [0.48031, -0.02771, 0.04734], rpy: [0.0, 0.0, -0.032914]}}
  - {id: or1, class: Orange, pose: {position: [0.5982, -0.02773, 0.04628], rpy: [0.0, 0.0, 0.02559]}}
