# p32_swap_boxes, initial: a cereal box and a snack box trade places: one of them must wait at a free spot
pmk: 1
scene: p32_swap_boxes-initial
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.35, -0.2, 0.14]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.35, 0.2, 0.105]}}
