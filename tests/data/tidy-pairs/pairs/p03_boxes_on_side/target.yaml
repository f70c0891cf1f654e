# p03_boxes_on_side, target (with a simulator's noise): a cereal box and a snack box standing are laid down on their narrow sides (turned about their thickness)
pmk: 1
scene: p03_boxes_on_side-target
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.44772, 0.21874, 0.09788], rpy: [0.0, 1.570796, -0.026743]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.45099, 0.40289, 0.08139], rpy: [0.0, 1.570796, -0.046916]}}
