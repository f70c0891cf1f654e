# What the top camera saw in the shelf lab: the bottle standing on region T1 of the work table.
pmk: 1
scene: bottle-on-the-table
lab: shelf-lab.yaml          # the lab this scene is of: a path relative to this file
objects:
  - id: bottle01
    pose: {position: [0.35, -0.35, 0.125]}
