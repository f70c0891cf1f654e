# p01_notebook_flat, initial: two standing pocket notebooks lie flat side by side (held across their width, turned about it)
pmk: 1
scene: p01_notebook_flat-initial
lab: ../../lab.yaml
objects:
  - {id: nb1, class: Notebook, pose: {position: [0.3, -0.2, 0.0525]}}
  - {id: nb2, class: Notebook, pose: {position: [0.3, -0.05, 0.0525], rpy: [0.0, 0.0, 0.4]}}
  - {id: bk1, class: Book, pose: {position: [0.3, 0.25, 0.11], rpy: [0.0, 0.0, 1.570796]}}
