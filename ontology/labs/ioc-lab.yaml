# The IOC-Lab of the case study (Diab et al., Sensors 2019, section 5): the YuMi, its arms and
# grippers, the reachability areas of figure 11, three tables, six placement regions, two
# cameras, the tagged objects and the serve tasks. Numbers: the case-study contract (docs/case-study.md).
# World frame = the YuMi's base frame (REP-103: x forward, y left, z up); the main table's top is z = 0.
# `lab: ioc-lab` in a scene, `pmk assert --lab ioc-lab` or PMK_LAB=ioc-lab chooses it.
pmk-lab: 1
lab: IOCLab
label: IOC-Lab
namespace: https://w3id.org/pmk/ioc-lab#
prefix: ioc

classes:
  Table: {parent: Furniture}
  Wineglass:
    parent: MovableObject
    size: [0.07, 0.07, 0.18]
    mass: 0.15
    material: Glass
    grasp: [{part: stem, width: 0.01, approach: side}]
    friction: 0.4
    comment: "Fragile: it has no push region."
  Can:
    parent: MovableObject
    size: [0.10, 0.10, 0.15]
    mass: 0.55
    material: Metal
    grasp: [{part: body, width: 0.10, approach: side}]
    push: [{region: band below the centre of mass, id: CanPushBand}]
    friction: 0.3
  Cup:
    parent: MovableObject
    size: [0.08, 0.08, 0.10]
    mass: 0.15
    content_mass: 0.10
    material: Ceramic
    grasp: [{part: rim wall, width: 0.006, approach: top}]
    push: [{region: band below the centre of mass, id: CupPushBand}]
    friction: 0.5
    comment: "0.15 kg empty; coffee adds 0.10 kg."
  Box:
    parent: [Container, MovableObject]
    size: [0.20, 0.20, 0.12]
    mass: 0.40
    material: Cardboard
    push: [side faces]
    friction: 0.6
    comment: An open storage box.
  YuMi: {parent: Robot, comment: "ABB IRB 14000, a dual-arm robot."}
  YuMiArm: {parent: Arm, label: YuMi arm, payload: 0.5}
  YuMiSmartGripper: {parent: ParallelGripper, label: YuMi smart gripper, min_aperture: 0.0, max_aperture: 0.05, max_push_force: 5.0}
  Serve:
    parent: Task
    label: serve
    comment: Take a drinking vessel out of the box and put it on the serving table.

robots:
  yumi:
    class: YuMi
    pose: {position: [0.0, 0.0, 0.0]}
    arms:
      yumi_right_arm:
        class: YuMiArm
        gripper: {id: yumi_right_gripper, class: YuMiSmartGripper}
        reach:
          - {name: right, min: [0.15, -0.80, -0.05], max: [0.75, -0.15, 0.60]}
          - {name: middle, min: [0.15, -0.15, -0.05], max: [0.75, 0.15, 0.60]}
      yumi_left_arm:
        class: YuMiArm
        gripper: {id: yumi_left_gripper, class: YuMiSmartGripper}
        reach:
          - {name: left, min: [0.15, 0.15, -0.05], max: [0.75, 0.80, 0.60]}
          - {name: middle, min: [0.15, -0.15, -0.05], max: [0.75, 0.15, 0.60]}
        carries: [attachedCam]

sensors:
  fixedCam:
    kind: Camera2D
    pose: {position: [0.45, 0.0, 1.0], orientation: [1.0, 0.0, 0.0, 0.0]}
    frame_id: fixed_cam_optical_frame
    range: [0.3, 1.5]
    observes: mainTable
    process: {name: FixedCamNode, implementation: ar_track_alvar, observes: [Location, ID],
              comment: "Tag pose and ID from the fixed camera's images."}
    comment: Fixed above the main table, looking straight down (REP-103 optical frame).
  attachedCam:
    kind: Camera2D
    mount: {position: [0.0, 0.0, 0.05]}
    frame_id: attached_cam_optical_frame
    range: [0.1, 0.8]
    observes: servingTable
    process: {name: AttachedCamNode, implementation: ar_track_alvar, comment: "Tag pose and ID from the arm camera's images."}
    comment: "On the left arm's tool flange, 0.05 m along the flange's z."

furniture:
  mainTable: {class: Table, pose: {position: [0.45, 0.0, -0.025]}, size: [0.60, 1.60, 0.05]}
  smallTable: {class: Table, pose: {position: [0.40, 0.0, 0.05]}, size: [0.25, 0.25, 0.10]}
  servingTable: {class: Table, pose: {position: [0.40, 0.45, 0.025]}, size: [0.30, 0.30, 0.05]}

regions:                       # 0.10 x 0.10 rectangles on the top of their surface
  PR1: {on: mainTable, min: [0.20, -0.65], max: [0.30, -0.55]}
  PR2: {on: mainTable, min: [0.50, -0.65], max: [0.60, -0.55]}
  PR3: {on: smallTable, min: [0.35, -0.11], max: [0.45, -0.01], comment: The hand-over place between the arms.}
  PR4: {on: smallTable, min: [0.35, 0.01], max: [0.45, 0.11]}
  PR5: {on: servingTable, min: [0.28, 0.40], max: [0.38, 0.50], comment: The serving target.}
  PR6: {on: servingTable, min: [0.42, 0.40], max: [0.52, 0.50]}

objects:                       # box01 has a default pose; the others get theirs from perception
  box01: {class: Box, tag: 4, pose: {position: [0.40, -0.35, 0.06]}}
  wineglass01: {class: Wineglass, tag: 1, regions: [PR1, PR3, PR5]}
  can01: {class: Can, tag: 2, regions: [PR3, PR4]}
  cup01: {class: Cup, tag: 3, regions: [PR2, PR3, PR5]}

tasks:                         # section 5.9: each step inherits its atomic functions, preconditions and effects
  serveWine:
    class: Serve
    label: serve wine
    for: Wineglass
    steps: [{find: FindObject}, {move: Move}, {pick: PickUp}, {carry: MoveHolding}, {place: Place}]
    uses: [FixedCamNode, AttachedCamNode]
  serveCan:
    class: Serve
    label: serve a soft drink (in a cup)
    for: Cup
    steps: [{find: FindObject}, {move: Move}, {pick: PickUp}, {carry: MoveHolding}, {place: Place}]
    uses: [FixedCamNode, AttachedCamNode]
