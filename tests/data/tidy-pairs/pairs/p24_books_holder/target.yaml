# p24_books_holder, target (with a simulator's noise): two books standing elsewhere (one turned a quarter) stand side by side in the book holder
pmk: 1
scene: p24_books_holder-target
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.40221, 0.49765, 0.05898], rpy: [0.0, 0.0, 0.005427]}}
  - {id: bk1, class: Book, pose: {position: [0.4008, 0.47254, 0.12224], rpy: [0.0, 0.0, -0.026517]}}
  - {id: bk2, class: Book, pose: {position: [0.40144, 0.52266, 0.12119], rpy: [0.0, 0.0, -0.032784]}}
