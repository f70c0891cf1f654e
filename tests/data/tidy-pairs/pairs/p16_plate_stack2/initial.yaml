# p16_plate_stack2, initial: two identical large plates are stacked at a new place
pmk: 1
scene: p16_plate_stack2-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.3, -0.3, 0.01]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.3, 0.3, 0.01]}}
