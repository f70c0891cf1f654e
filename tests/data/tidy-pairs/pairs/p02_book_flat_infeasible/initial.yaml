# p02_book_flat_infeasible, initial: a standing book should lie flat: its one grasp closes across its thickness, which would have to turn vertical
pmk: 1
scene: p02_book_flat_infeasible-initial
lab: ../../lab.yaml
objects:
  - {id: bk1, class: Book, pose: {position: [0.35, 0.3, 0.11]}}
