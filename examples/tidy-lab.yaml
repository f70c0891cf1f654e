# A kitchen counter to tidy: a one-arm robot, a table, mugs, plates, a crate (docs/lab-format.md).
pmk-lab: 1
lab: tidy-lab
classes:
  Mug: {parent: MovableObject, size: [0.08, 0.08, 0.10], mass: 0.3, material: Ceramic, friction: 0.5,
        grasp: [{part: body, width: 0.06}], push: [body]}
  Plate: {parent: MovableObject, size: [0.20, 0.20, 0.02], mass: 0.4, material: Ceramic, friction: 0.5,
          grasp: [{part: rim, width: 0.02, approach: top, axis: z}]}   # pinched across its thickness, lifted by its foot
  Crate: {parent: [Container, MovableObject], size: [0.30, 0.30, 0.15], mass: 1.0, material: Plastic}
  Table: {parent: Furniture}
robots:
  ur:
    arms:
      arm:
        payload: 3.0
        reach: [{name: front, min: [0.1, -0.8, -0.1], max: [1.0, 0.8, 0.8]}]
        gripper: {kind: parallel, max_aperture: 0.08, max_push_force: 20.0}
furniture:
  table: {class: Table, pose: {position: [0.55, 0.0, -0.025]}, size: [0.9, 1.6, 0.05]}
