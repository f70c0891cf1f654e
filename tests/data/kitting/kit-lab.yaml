pmk-lab: 1
lab: kit-cell
classes:
  Bearing: {parent: MovableObject, size: [0.052, 0.052, 0.015], mass: 0.12, grasp: [{part: ring, width: 0.052, approach: top}]}
  Bench: {parent: Furniture}
  Tray: {parent: Container, size: [0.3, 0.2, 0.05], mass: 0.4, grasp: [{part: rim, width: 0.02, approach: top}]}
robots:
  ur10:
    arms:
      ur10_arm:
        payload: 10.0
        reach: [{name: all, min: [-1.3, -1.3, -0.2], max: [1.3, 1.3, 1.3]}]
        gripper: {kind: parallel, max_aperture: 0.085, max_push_force: 50.0}
        carries: [wristCam]
sensors:
  overheadCam:
    kind: Camera2D
    pose: {position: [0.6, 0.0, 1.5], orientation: [1, 0, 0, 0]}
    frame_id: overhead_optical
    observes: partsBench
  wristCam:
    kind: Camera2D
    mount: {position: [0.0, 0.0, 0.05]}
    frame_id: wrist_optical
    observes: [partsBench, kitTable]
furniture:
  partsBench: {class: Bench, pose: {position: [0.6, -0.5, 0.4]}, size: [0.6, 0.4, 0.8]}
  kitTable: {class: Bench, pose: {position: [0.6, 0.5, 0.4]}, size: [0.6, 0.4, 0.8]}
regions:
  KIT_OUT: {on: kitTable, min: [0.45, 0.35], max: [0.75, 0.65]}
  STAGING: {on: partsBench, min: [0.35, -0.65], max: [0.55, -0.35]}
objects:
  tray01: {class: Tray, regions: [STAGING, KIT_OUT]}
  bearing01: {class: Bearing, regions: [STAGING]}
tasks:
  kitBearing: {for: Bearing, steps: [FindObject, Move, PickUp, MoveHolding, Place]}
