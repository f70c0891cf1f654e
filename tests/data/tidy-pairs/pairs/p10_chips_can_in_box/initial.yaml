# p10_chips_can_in_box, initial: a chips can lying on its side stands upright inside the clear box
pmk: 1
scene: p10_chips_can_in_box-initial
lab: ../../lab.yaml
objects:
  - {id: cc1, class: ChipsCan, pose: {position: [0.3, 0.35, 0.0375], rpy: [1.570796, 0.0, 0.0]}}
  - {id: bx1, class: ClearBox, pose: {position: [0.6, -0.15, 0.075]}}
