# p37_move_aside, target (with a simulator's noise): the cereal box's target is where the snack box stands; the snack box is not in the goal and must make way
pmk: 1
scene: p37_move_aside-target
lab: ../../lab.yaml
objects:
  - {id: cb1, class: CerealBox, pose: {position: [0.45088, -0.1021, 0.13883], rpy: [0.0, 0.0, -0.032215]}}
