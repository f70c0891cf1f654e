# p43_goal10, target (with a simulator's noise): 10 items: two books into the holder, fruit into the tray on KIT, a shampoo bottle stood up, a cereal box and a snack box swapped
pmk: 1
scene: p43_goal10-target
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.30258, 0.54654, 0.06025], rpy: [0.0, 0.0, -0.041803]}}
  - {id: tr1, class: Tray, pose: {position: [0.6997, 0.25233, 0.0126], rpy: [0.0, 0.0, 0.008529]}}
  - {id: bk1, class: Book, pose: {position: [0.30164, 0.5279, 0.11982], rpy: [0.0, 0.0, 0.016912]}}
  - {id: bk2, class: Book, pose: {position: [0.2993, 0.57299, 0.12179], rpy: [0.0, 0.0, 0.016279]}}
  - {id: ap1, class: Apple, pose: {position: [0.59856, 0.17936, 0.0452], rpy: [0.0, 0.0, 0.003462]}}
  - {id: or1, class: Orange, pose: {position: [0.5969, 0.31666, 0.04224], rpy: [0.0, 0.0, -0.035587]}}
  - {id: bn1, class: Banana, pose: {position: [0.7798, 0.25125, 0.03071], rpy: [0.0, 0.0, 1.534059]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.50338, -0.30201, 0.10077], rpy: [0.0, 0.0, -0.013167]}}
  - {id: cb1, class: CerealBox, pose: {position: [0.30035, -0.4975, 0.13776], rpy: [0.0, 0.0, 0.031638]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.302, -0.35269, 0.10215], rpy: [0.0, 0.0, -0.046998]}}
