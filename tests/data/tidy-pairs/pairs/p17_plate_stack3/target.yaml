# p17_plate_stack3, target (with a simulator's noise): three plates are stacked on the one that stays: large, large, small on top
pmk: 1
scene: p17_plate_stack3-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45311, 0.19707, 0.00774], rpy: [0.0, 0.0, 0.007228]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.44723, 0.19936, 0.02845], rpy: [0.0, 0.0, -0.029332]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.45325, 0.1977, 0.04563], rpy: [0.0, 0.0, -0.004639]}}
