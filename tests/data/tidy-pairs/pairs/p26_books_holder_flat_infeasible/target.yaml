# p26_books_holder_flat_infeasible, target (with a simulator's noise): a book lying flat and a standing one should stand in the holder: the flat one cannot be stood up
pmk: 1
scene: p26_books_holder_flat_infeasible-target
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.40078, 0.50135, 0.06011], rpy: [0.0, 0.0, -0.027065]}}
  - {id: bk1, class: Book, pose: {position: [0.39898, 0.47505, 0.12265], rpy: [0.0, 0.0, -0.046228]}}
  - {id: bk2, class: Book, pose: {position: [0.39972, 0.52163, 0.1223], rpy: [0.0, 0.0, 0.04809]}}
