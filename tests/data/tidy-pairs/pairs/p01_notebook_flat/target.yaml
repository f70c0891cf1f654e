# p01_notebook_flat, target (with a simulator's noise): two standing pocket notebooks lie flat side by side (held across their width, turned about it)
pmk: 1
scene: p01_notebook_flat-target
lab: ../../lab.yaml
objects:
  - {id: nb1, class: Notebook, pose: {position: [0.44974, 0.04673, 0.00636], rpy: [1.570796, 0.0, -0.021046]}}
  - {id: nb2, class: Notebook, pose: {position: [0.44772, 0.18723, 0.00753], rpy: [1.570796, 0.0, 0.014964]}}
