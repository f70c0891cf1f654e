# p02_book_flat_infeasible, target (with a simulator's noise): a standing book should lie flat: its one grasp closes across its thickness, which would have to turn vertical
pmk: 1
scene: p02_book_flat_infeasible-target
lab: ../../lab.yaml
objects:
  - {id: bk1, class: Book, pose: {position: [0.39937, -0.19713, 0.01365], rpy: [1.570796, 0.0, 0.160551]}}
