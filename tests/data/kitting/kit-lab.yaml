pmk-lab: 1
lab: kit-cell
classes:
  Bearing: {parent: MovableObject, size: [0.052, 0.052, 0.015], mass: 0.12}
  Bench: {parent: Furniture}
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
