# Shelf-restocking cell (a newcomer's, issue 39): a Panda-sized arm, a packing table, a two-level shelf, a camera.
pmk-lab: 1
lab: restock-cell
label: Shelf restocking cell
classes:
  Table: {parent: Furniture}
  ShelfLevel: {parent: Furniture}
  SnackBox:
    parent: MovableObject
    size: [0.06, 0.15, 0.20]
    mass: 0.25
    material: Cardboard
    friction: 0.5
    grasp: [{part: body, width: 0.06, approach: side, axis: x}]
    push: [body]
  SoupCan:
    parent: MovableObject
    size: [0.066, 0.066, 0.10]
    mass: 0.40
    material: Metal
    friction: 0.3
    grasp: [{part: body, width: 0.066, approach: side}]
    push: [body]
    symmetry: cylinder
  Crate:
    parent: [Container, MovableObject]
    size: [0.30, 0.20, 0.12]
    mass: 0.8
    material: Plastic
    friction: 0.6
    grasp: [{part: handle, width: 0.03, approach: top}]
    push: [{region: side, id: CrateSide}]
robots:
  panda:
    pose: {position: [0.0, 0.0, 0.0]}
    arms:
      panda_arm:
        reach: [{name: shelfSide, min: [0.0, -0.8, -0.1], max: [0.85, 0.8, 0.9]}]
        payload: 3.0
        gripper: {kind: parallel, max_aperture: 0.08, max_push_force: 20.0}
sensors:
  packCam:
    kind: Camera3D
    pose: {position: [0.5, 0.0, 1.3], rpy: [3.14159, 0, 0]}
    frame_id: pack_cam_optical_frame
    range: [0.3, 1.8]
    observes: packTable
    feature: PointCloud
    process: {name: PackCamNode, implementation: apriltag_ros, observes: [Location, ID]}
furniture:
  packTable: {class: Table, pose: {position: [0.50, -0.10, -0.025]}, size: [0.50, 0.70, 0.05]}
  shelfLow:  {class: ShelfLevel, pose: {position: [0.45, 0.55, 0.19]}, size: [0.30, 0.30, 0.02]}
  shelfHigh: {class: ShelfLevel, pose: {position: [0.45, 0.55, 0.49]}, size: [0.30, 0.30, 0.02]}
regions:
  P1: {on: packTable, min: [0.35, -0.35], max: [0.55, -0.15]}
  P2: {on: packTable, min: [0.35, 0.0], max: [0.55, 0.20]}
  SL: {on: shelfLow, min: [0.35, 0.45], max: [0.55, 0.65]}
  SH: {on: shelfHigh, min: [0.35, 0.45], max: [0.55, 0.65]}
objects:
  snack01: {class: SnackBox, tag: 11, regions: [P1, P2, SL, SH]}
  snack02: {class: SnackBox, tag: 12, regions: [P1, P2, SL, SH]}
  snack03: {class: SnackBox, tag: 13}
  can01: {class: SoupCan, tag: 21, regions: [P1, P2, SL, SH]}
  can02: {class: SoupCan, tag: 22}
  can03: {class: SoupCan, tag: 23}
  crate01: {class: Crate, tag: 31}
tasks:
  restock: {for: MovableObject, steps: [FindObject, Move, PickUp, MoveHolding, Place], uses: [PackCamNode]}
