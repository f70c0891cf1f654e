# p34_bowl_in_plate_footprint, target (with a simulator's noise): a bowl stands 3 mm into the plate's target footprint, and its own target is on that plate
pmk: 1
scene: p34_bowl_in_plate_footprint-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45073, -0.00339, 0.00926], rpy: [0.0, 0.0, -0.00402]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.44997, -0.00149, 0.04454], rpy: [0.0, 0.0, 0.024599]}}
