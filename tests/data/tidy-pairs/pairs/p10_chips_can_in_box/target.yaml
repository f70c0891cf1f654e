# p10_chips_can_in_box, target (with a simulator's noise): a chips can lying on its side stands upright inside the clear box
pmk: 1
scene: p10_chips_can_in_box-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.5996, -0.15307, 0.07313], rpy: [0.0, 0.0, -0.026684]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.51958, -0.14773, 0.13465], rpy: [0.0, 0.0, 0.025483]}}
