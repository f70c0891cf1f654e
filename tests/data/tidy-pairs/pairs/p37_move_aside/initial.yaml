# p37_move_aside, initial: the cereal box's target is where the snack box stands; the snack box is not in the goal and must make way
pmk: 1
scene: p37_move_aside-initial
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.3, 0.3, 0.14]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.45, -0.1, 0.105]}}
