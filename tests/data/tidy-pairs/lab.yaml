# A tabletop like the public table-organisation benchmarks' (docs/lab-format.md): one UR5e-like
# arm with a Robotiq-2F-85-like parallel gripper at the middle of a 0.9 x 1.5 m table's long
# side, and household objects of realistic size.
#
# Sizes are full extents in the object's own frame, z up as it usually stands. Each grasp
# part's width is what the fingers close on; the checker reads the axis they close along from
# the box (checker.py `closing_axes`): a part as wide as a box extent (within 2 mm) spans the
# object there and closes across that extent only; a narrower part (a handle, a rim, a wall)
# closes along the object's own x or y. README.md lists each class's axes.
#
# `symmetry: cylinder` is in the contract (shared spec lab-format.md), which pmk's lab reader
# does not know yet: check_with_pmk.sh validates a copy without it.
pmk-lab: 1
lab: h35-tabletop
comment: Evaluation lab for the goal planner (initial -> target scene pairs)

classes:
  Table: {parent: Furniture}

  # Books and boxes: no cylinder symmetry. A Book's only graspable extent is its thickness, so
  # a parallel gripper can turn it about that axis and the vertical only: standing (thickness
  # horizontal) and lying flat (thickness vertical) are not reachable from each other.
  Book:
    parent: MovableObject
    size: [0.15, 0.03, 0.22]
    mass: 0.45
    material: Cardboard
    friction: 0.5
    grasp: [{part: cover, width: 0.03, approach: side}]
    push: [spine]
  Notebook:          # an A7 pocket notebook: narrow enough to be held across its width too
    parent: MovableObject
    size: [0.074, 0.012, 0.105]
    mass: 0.06
    material: Cardboard
    friction: 0.5
    grasp: [{part: cover, width: 0.012, approach: side}, {part: edges, width: 0.074, approach: side}]
  CerealBox:
    parent: MovableObject
    size: [0.19, 0.07, 0.28]
    mass: 0.50
    material: Cardboard
    friction: 0.45
    grasp: [{part: body, width: 0.07, approach: side}]
    push: [face]
  SnackBox:
    parent: MovableObject
    size: [0.16, 0.06, 0.21]
    mass: 0.30
    material: Cardboard
    friction: 0.45
    grasp: [{part: body, width: 0.06, approach: side}]
    push: [face]

  # Round things: any turn about their own z axis is the same object.
  ChipsCan:
    parent: MovableObject
    size: [0.075, 0.075, 0.25]
    mass: 0.20
    material: Cardboard
    friction: 0.4
    symmetry: cylinder
    grasp: [{part: body, width: 0.075, approach: side}]
    push: [body]
  ShampooBottle:
    parent: MovableObject
    size: [0.065, 0.065, 0.20]
    mass: 0.40
    material: Plastic
    friction: 0.35
    symmetry: cylinder
    grasp: [{part: body, width: 0.065, approach: side}]
    push: [body]
  Mug:               # the box includes the handle (along x), so it is not a cylinder
    parent: MovableObject
    size: [0.115, 0.08, 0.095]
    mass: 0.35
    material: Ceramic
    friction: 0.5
    grasp: [{part: body, width: 0.08, approach: side}]
    push: [body]
  CupSmall:
    parent: [Container, MovableObject]
    size: [0.07, 0.07, 0.09]
    mass: 0.12
    material: Plastic
    friction: 0.4
    symmetry: cylinder
    grasp: [{part: body, width: 0.07, approach: side}]
    push: [body]
  CupLarge:          # the small cup nests in it
    parent: [Container, MovableObject]
    size: [0.082, 0.082, 0.11]
    mass: 0.15
    material: Plastic
    friction: 0.4
    symmetry: cylinder
    grasp: [{part: body, width: 0.082, approach: side}]
    push: [body]
  BowlSmall:
    parent: [Container, MovableObject]
    size: [0.13, 0.13, 0.05]
    mass: 0.25
    material: Ceramic
    friction: 0.5
    symmetry: cylinder
    grasp: [{part: rim, width: 0.008, approach: top}]
    push: [body]
  BowlLarge:         # a deep one: the small bowl nests in it, an orange fits under a lid
    parent: [Container, MovableObject]
    size: [0.17, 0.17, 0.09]
    mass: 0.40
    material: Ceramic
    friction: 0.5
    symmetry: cylinder
    grasp: [{part: rim, width: 0.008, approach: top}]
    push: [body]
  PlateSmall:        # a plate is pinched at its rim, across its thickness
    parent: MovableObject
    size: [0.20, 0.20, 0.015]
    mass: 0.30
    material: Ceramic
    friction: 0.5
    symmetry: cylinder
    grasp: [{part: rim, width: 0.015, approach: top, axis: z}]   # pinched across its thickness (axis: the lab says it may close vertically)
  PlateLarge:
    parent: MovableObject
    size: [0.26, 0.26, 0.02]
    mass: 0.50
    material: Ceramic
    friction: 0.5
    symmetry: cylinder
    grasp: [{part: rim, width: 0.02, approach: top, axis: z}]

  # Cutlery lies flat as it usually is (length along x); it stands in the utensil holder.
  Fork:
    parent: MovableObject
    size: [0.19, 0.025, 0.02]
    mass: 0.04
    material: Metal
    friction: 0.3
    grasp: [{part: handle, width: 0.012, approach: top}]
  Knife:
    parent: MovableObject
    size: [0.21, 0.02, 0.012]
    mass: 0.05
    material: Metal
    friction: 0.3
    grasp: [{part: handle, width: 0.02, approach: top}]
  Spoon:
    parent: MovableObject
    size: [0.17, 0.04, 0.02]
    mass: 0.04
    material: Metal
    friction: 0.3
    grasp: [{part: handle, width: 0.012, approach: top}]

  Apple:
    parent: MovableObject
    size: [0.08, 0.08, 0.075]
    mass: 0.18
    friction: 0.6
    symmetry: cylinder
    grasp: [{part: body, width: 0.08, approach: top}]
  Orange:
    parent: MovableObject
    size: [0.075, 0.075, 0.07]
    mass: 0.15
    friction: 0.6
    symmetry: cylinder
    grasp: [{part: body, width: 0.075, approach: top}]
  Banana:
    parent: MovableObject
    size: [0.19, 0.045, 0.04]
    mass: 0.12
    friction: 0.6
    grasp: [{part: body, width: 0.045, approach: top}]
  Melon:             # the one object no part of which fits the 0.085 m gripper
    parent: MovableObject
    size: [0.16, 0.16, 0.15]
    mass: 1.2
    friction: 0.6
    symmetry: cylinder
    grasp: [{part: body, width: 0.16, approach: top}]
  PowerDrill:        # nose along x, handle down; on its side it lies on its flank (y vertical)
    parent: MovableObject
    size: [0.20, 0.07, 0.22]
    mass: 1.5
    material: Plastic
    friction: 0.5
    grasp: [{part: handle, width: 0.045, approach: side}]
    push: [body]

  # Containers. Movable ones are also MovableObjects; the book holder is fixed (furniture-like).
  ClearBox:          # a clear plastic storage box, open top
    parent: [Container, MovableObject]
    size: [0.40, 0.30, 0.15]
    mass: 0.8
    material: Plastic
    friction: 0.4
    grasp: [{part: rim, width: 0.012, approach: top}]
    push: [side]
  BookHolder:        # narrow and tall: books stand in it side by side, across its y
    parent: Container
    size: [0.18, 0.15, 0.12]
    mass: 0.9
    material: Wood
  UtensilHolder:     # a cup-like holder: cutlery stands in it
    parent: [Container, MovableObject]
    size: [0.08, 0.08, 0.12]
    mass: 0.25
    material: Ceramic
    friction: 0.5
    symmetry: cylinder
    grasp: [{part: body, width: 0.08, approach: side}]
  Tray:              # shallow; it stands on the KIT region in most scenes
    parent: [Container, MovableObject]
    size: [0.40, 0.30, 0.03]
    mass: 0.6
    material: Plastic
    friction: 0.4
    grasp: [{part: rim, width: 0.012, approach: top}]
    push: [rim]

robots:
  ur5e:
    pose: {position: [0.0, 0.0, 0.0]}       # at the middle of the table's near long side
    arms:
      ur5e_arm:
        payload: 5.0
        # The 0.85 m reach as two boxes: the near half of the table across its width, the far
        # half in the middle (the far corners are out of reach).
        reach:
          - {name: near, min: [0.10, -0.65, -0.05], max: [0.55, 0.65, 0.75]}
          - {name: far, min: [0.10, -0.40, -0.05], max: [0.85, 0.40, 0.75]}
        gripper: {kind: parallel, id: ur5e_gripper, min_aperture: 0.0, max_aperture: 0.085, max_push_force: 30.0}

sensors:
  topCam:
    kind: Camera3D
    pose: {position: [0.55, 0.0, 1.4], orientation: [1, 0, 0, 0]}
    frame_id: top_cam_optical_frame
    range: [0.3, 2.0]
    observes: table
    feature: PointCloud
    process: {name: TopCamDetector, implementation: detection3d, observes: [Location, ID]}

furniture:
  table: {class: Table, pose: {position: [0.55, 0.0, -0.025]}, size: [0.9, 1.5, 0.05]}

regions:
  STAGING: {on: table, min: [0.20, -0.62], max: [0.50, -0.32]}
  KIT: {on: table, min: [0.50, 0.10], max: [0.90, 0.40]}
