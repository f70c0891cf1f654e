# p12_bowl_on_plate, target (with a simulator's noise): a small bowl goes onto the large plate, which stays
pmk: 1
scene: p12_bowl_on_plate-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.40055, 0.25338, 0.01257], rpy: [0.0, 0.0, -0.002917]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.39746, 0.24972, 0.04278], rpy: [0.0, 0.0, -0.004575]}}
