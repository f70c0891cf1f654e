# p12_bowl_on_plate, initial: a small bowl goes onto the large plate, which stays
pmk: 1
scene: p12_bowl_on_plate-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.4, 0.25, 0.01]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.35, -0.25, 0.025]}}
