# p08_boxes_upright, target (with a simulator's noise): a cereal box on its side and a snack box upside down are stood upright elsewhere (upside down is the same box as upright: only the cereal box's turn shows in box IoU)
pmk: 1
scene: p08_boxes_upright-target
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.40281, 0.30241, 0.13821], rpy: [0.0, 0.0, 1.601]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.54656, 0.09779, 0.10509], rpy: [0.0, 0.0, -0.046606]}}
