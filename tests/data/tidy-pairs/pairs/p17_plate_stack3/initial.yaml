# p17_plate_stack3, initial: three plates are stacked on the one that stays: large, large, small on top
pmk: 1
scene: p17_plate_stack3-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45, 0.2, 0.01]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.3, -0.35, 0.01]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.28, 0.5, 0.0075]}}
