# p08_boxes_upright, initial: a cereal box on its side and a snack box upside down are stood upright elsewhere (upside down is the same box as upright: only the cereal box's turn shows in box IoU)
pmk: 1
scene: p08_boxes_upright-initial
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.35, -0.3, 0.095], rpy: [0.0, 1.570796, 0.2]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.3, 0.05, 0.105], rpy: [3.141593, 0.0, 0.0]}}
