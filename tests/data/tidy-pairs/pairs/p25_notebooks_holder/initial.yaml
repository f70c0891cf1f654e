# p25_notebooks_holder, initial: three pocket notebooks lying flat stand in the book holder beside a book already there, which stays
pmk: 1
scene: p25_notebooks_holder-initial
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.45, -0.45, 0.06]}}
  - {id: bk1, class: Book, pose: {position: [0.45, -0.505, 0.12]}}
  - {id: nb1, class: Notebook, pose: {position: [0.25, 0.05, 0.006], rpy: [1.570796, 0.0, 0.0]}}
  - {id: nb2, class: Notebook, pose: {position: [0.25, 0.25, 0.006], rpy: [1.570796, 0.0, 0.5]}}
  - {id: nb3, class: Notebook, pose: {position: [0.4, 0.2, 0.006], rpy: [1.570796, 0.0, 1.570796]}}
