# p26_books_holder_flat_infeasible, initial: a book lying flat and a standing one should stand in the holder: the flat one cannot be stood up
pmk: 1
scene: p26_books_holder_flat_infeasible-initial
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.4, 0.5, 0.06]}}
  - {id: bk1, class: Book, pose: {position: [0.3, -0.3, 0.015], rpy: [1.570796, 0.0, 0.0]}}
  - {id: bk2, class: Book, pose: {position: [0.45, -0.05, 0.11]}}
