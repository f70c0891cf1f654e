# p28_utensils_match, target (with a simulator's noise): two identical forks and a knife stand in the utensil holder, which first moves to the front
pmk: 1
scene: p28_utensils_match-target
lab: ../../lab.yaml
objects:
  - {id: uh1, class: UtensilHolder, pose: {position: [0.40316, 0.05285, 0.05985], rpy: [0.0, 0.0, 0.045773]}}
  - {id: fk2, class: Fork, pose: {position: [0.37917, 0.0292, 0.10252], rpy: [0.0, 1.570796, -0.024521]}}
  - {id: fk1, class: Fork, pose: {position: [0.37752, 0.06847, 0.10707], rpy: [0.0, 1.570796, 0.046731]}}
  - {id: kn1, class: Knife, pose: {position: [0.42345, 0.04882, 0.11713], rpy: [0.0, 1.570796, 0.028307]}}
