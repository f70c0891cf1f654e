# p32_swap_boxes, target (with a simulator's noise): a cereal box and a snack box trade places: one of them must wait at a free spot
pmk: 1
scene: p32_swap_boxes-target
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.35107, 0.19957, 0.13891], rpy: [0.0, 0.0, -0.025504]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.34951, -0.20155, 0.10492], rpy: [0.0, 0.0, 0.029522]}}
