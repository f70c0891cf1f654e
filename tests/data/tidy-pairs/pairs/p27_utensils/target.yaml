# p27_utensils, target (with a simulator's noise): a fork, a knife and a spoon lying flat stand on end in the utensil holder
pmk: 1
scene: p27_utensils-target
lab: ../../lab.yaml
objects:
  - {id: uh1, class: UtensilHolder, pose: {position: [0.45113, 0.30159, 0.06013], rpy: [0.0, 0.0, 0.031673]}}
  - {id: fk1, class: Fork, pose: {position: [0.43053, 0.28162, 0.10544], rpy: [0.0, 1.570796, -0.027867]}}
  - {id: kn1, class: Knife, pose: {position: [0.45108, 0.32191, 0.11355], rpy: [0.0, 1.570796, -0.027507]}}
  - {id: sp1, class: Spoon, pose: {position: [0.4722, 0.28685, 0.09513], rpy: [0.0, 1.570796, -0.037328]}}
