# The counter after breakfast: three mugs in a row, two plates side by side, the crate at the back.
pmk: 1
scene: after-breakfast
lab: tidy-lab.yaml          # the lab this scene is of: a path relative to this file
objects:
  - {id: mug1, class: Mug, pose: {position: [0.30, -0.50, 0.05]}}
  - {id: mug2, class: Mug, pose: {position: [0.45, -0.50, 0.05]}}
  - {id: mug3, class: Mug, pose: {position: [0.60, -0.50, 0.05]}}
  - {id: crate, class: Crate, pose: {position: [0.60, 0.40, 0.075]}}
  - {id: plate1, class: Plate, pose: {position: [0.30, 0.20, 0.01]}}
  - {id: plate2, class: Plate, pose: {position: [0.30, -0.10, 0.01]}}
