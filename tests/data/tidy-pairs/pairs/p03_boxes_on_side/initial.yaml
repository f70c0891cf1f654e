# p03_boxes_on_side, initial: a cereal box and a snack box standing are laid down on their narrow sides (turned about their thickness)
pmk: 1
scene: p03_boxes_on_side-initial
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.3, -0.3, 0.14]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.3, -0.08, 0.105]}}
