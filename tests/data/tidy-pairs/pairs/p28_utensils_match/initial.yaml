# p28_utensils_match, initial: two identical forks and a knife stand in the utensil holder, which first moves to the front
pmk: 1
scene: p28_utensils_match-initial
lab: ../../lab.yaml
objects:
  - {id: uh1, class: UtensilHolder, pose: {position: [0.6, 0.3, 0.06]}}
  - {id: fk1, class: Fork, pose: {position: [0.3, -0.25, 0.01]}}
  - {id: fk2, class: Fork, pose: {position: [0.3, -0.15, 0.01], rpy: [0.0, 0.0, 3.141593]}}
  - {id: kn1, class: Knife, pose: {position: [0.3, 0.3, 0.006]}}
