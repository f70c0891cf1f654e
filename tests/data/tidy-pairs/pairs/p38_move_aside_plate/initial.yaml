# p38_move_aside_plate, initial: a mug that is not in the goal stands where the plate must go; the bowl then goes on the plate
pmk: 1
scene: p38_move_aside_plate-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.3, -0.35, 0.01]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.3, 0.4, 0.045]}}
  - {id: mg1, class: Mug, pose: {position: [0.45, 0.1, 0.0475]}}
