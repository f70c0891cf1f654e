# p24_books_holder, initial: two books standing elsewhere (one turned a quarter) stand side by side in the book holder
pmk: 1
scene: p24_books_holder-initial
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.4, 0.5, 0.06]}}
  - {id: bk1, class: Book, pose: {position: [0.3, -0.3, 0.11], rpy: [0.0, 0.0, 1.570796]}}
  - {id: bk2, class: Book, pose: {position: [0.45, -0.1, 0.11]}}
