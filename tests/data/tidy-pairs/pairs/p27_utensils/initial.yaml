# p27_utensils, initial: a fork, a knife and a spoon lying flat stand on end in the utensil holder
pmk: 1
scene: p27_utensils-initial
lab: ../../lab.yaml
objects:
  - {id: uh1, class: UtensilHolder, pose: {position: [0.45, 0.3, 0.06]}}
  - {id: fk1, class: Fork, pose: {position: [0.3, -0.2, 0.01]}}
  - {id: kn1, class: Knife, pose: {position: [0.3, -0.1, 0.006]}}
  - {id: sp1, class: Spoon, pose: {position: [0.3, 0.02, 0.01], rpy: [0.0, 0.0, 0.2]}}
