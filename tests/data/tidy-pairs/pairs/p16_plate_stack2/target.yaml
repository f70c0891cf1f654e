# p16_plate_stack2, target (with a simulator's noise): two identical large plates are stacked at a new place
pmk: 1
scene: p16_plate_stack2-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.49797, 0.00335, 0.00756], rpy: [0.0, 0.0, -0.001439]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.49728, -0.00232, 0.03168], rpy: [0.0, 0.0, -0.002377]}}
