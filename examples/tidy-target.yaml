# The same counter as a simulator left it (a target scene, docs/goals.md): boxes a few
# millimetres off their supports, and mugs that are all alike, so any mug may take any place.
pmk: 1
scene: tidied
objects:
  - {id: mug1, pose: {position: [0.52, 0.32, 0.058]}}    # inside the crate (its floor is at 0.0)
  - {id: mug2, pose: {position: [0.68, 0.32, 0.061]}}
  - {id: mug3, pose: {position: [0.30, -0.50, 0.05]}}   # where it is
  - {id: plate2, pose: {position: [0.30, 0.20, 0.033]}} # on plate1
  - {id: plate1, pose: {position: [0.30, 0.20, 0.01]}}  # where they are
  - {id: crate, pose: {position: [0.60, 0.40, 0.075]}}
