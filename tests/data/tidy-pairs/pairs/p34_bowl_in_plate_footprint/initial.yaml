# p34_bowl_in_plate_footprint, initial: a bowl stands 3 mm into the plate's target footprint, and its own target is on that plate
pmk: 1
scene: p34_bowl_in_plate_footprint-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.3, 0.35, 0.01]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.45, -0.192, 0.025]}}
