# A small lab: a one-arm robot, a table, a shelf, two regions, a camera (docs/lab-format.md).
pmk-lab: 1
lab: shelf-lab
classes:
  Bottle:
    parent: MovableObject
    size: [0.07, 0.07, 0.25]
    mass: 0.30
    material: Glass
    friction: 0.4
    grasp: [{part: neck, width: 0.03, approach: side}]
  Table: {parent: Furniture}
robots:
  panda:
    arms:
      panda_arm:
        payload: 3.0
        reach: [{name: front, min: [0.20, -0.60, -0.05], max: [0.85, 0.60, 0.80]}]
        gripper: {kind: parallel, max_aperture: 0.08, max_push_force: 20.0}
sensors:
  topCam:
    kind: Camera2D
    pose: {position: [0.5, 0.0, 1.2], orientation: [1, 0, 0, 0]}
    frame_id: top_cam_optical_frame
    range: [0.3, 1.5]
    observes: workTable
    process: {name: TopCamNode, implementation: ar_track_alvar, observes: [Location, ID]}
furniture:
  workTable: {class: Table, pose: {position: [0.50, 0.0, -0.025]}, size: [0.80, 1.20, 0.05]}
  shelf: {class: Table, pose: {position: [0.45, 0.50, 0.15]}, size: [0.30, 0.20, 0.30]}
regions:
  T1: {on: workTable, min: [0.30, -0.40], max: [0.40, -0.30]}
  S1: {on: shelf, min: [0.40, 0.45], max: [0.50, 0.55]}
objects:
  bottle01: {class: Bottle, tag: 7, regions: [T1, S1]}
tasks:
  shelve: {for: Bottle, steps: [FindObject, Move, PickUp, MoveHolding, Place], uses: [TopCamNode]}
