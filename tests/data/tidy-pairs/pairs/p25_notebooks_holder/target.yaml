# p25_notebooks_holder, target (with a simulator's noise): three pocket notebooks lying flat stand in the book holder beside a book already there, which stays
pmk: 1
scene: p25_notebooks_holder-target
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.4499, -0.45065, 0.06292], rpy: [0.0, 0.0, 0.019569]}}
  - {id: nb1, class: Notebook, pose: {position: [0.45228, -0.46299, 0.06235], rpy: [0.0, 0.0, -0.007498]}}
  - {id: nb2, class: Notebook, pose: {position: [0.45344, -0.42349, 0.06523], rpy: [0.0, 0.0, -0.021052]}}
  - {id: nb3, class: Notebook, pose: {position: [0.44738, -0.38394, 0.06168], rpy: [0.0, 0.0, 0.024605]}}
