pmk: 1
scene: delivery
lab: restock-lab.yaml
stamp: 10.0
objects:
  - id: crate01                   # open crate on region P1 of the packing table
    pose: {position: [0.45, -0.25, 0.06]}
  - id: can01                     # standing in the crate, on its 5 mm floor
    pose: {position: [0.40, -0.25, 0.055]}
  - id: can02                     # lying on its side in the crate
    pose: {position: [0.50, -0.25, 0.038], rpy: [1.5708, 0, 0]}
  - id: snack01                   # lying flat on P2
    pose: {position: [0.45, 0.10, 0.03], rpy: [0, 1.5708, 0]}
  - id: snack02                   # lying flat, stacked on snack01
    pose: {position: [0.45, 0.10, 0.09], rpy: [0, 1.5708, 0]}
  - id: snack03                   # standing on the lower shelf
    pose: {position: [0.40, 0.60, 0.30]}
  - id: can03                     # lying on the upper shelf
    pose: {position: [0.50, 0.60, 0.533], rpy: [1.5708, 0, 0]}
