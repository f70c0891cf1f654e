# p38_move_aside_plate, target (with a simulator's noise): a mug that is not in the goal stands where the plate must go; the bowl then goes on the plate
pmk: 1
scene: p38_move_aside_plate-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.44665, 0.09822, 0.01282], rpy: [0.0, 0.0, -0.00985]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.44822, 0.10324, 0.06633], rpy: [0.0, 0.0, -0.0187]}}
