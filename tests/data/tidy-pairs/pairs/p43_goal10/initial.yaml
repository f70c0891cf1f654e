# p43_goal10, initial: 10 items: two books into the holder, fruit into the tray on KIT, a shampoo bottle stood up, a cereal box and a snack box swapped
pmk: 1
scene: p43_goal10-initial
lab: ../../lab.yaml
objects:
  - {id: bh1, class: BookHolder, pose: {position: [0.3, 0.55, 0.06]}}
  - {id: tr1, class: Tray, pose: {position: [0.7, 0.25, 0.015]}}
  - {id: bk1, class: Book, pose: {position: [0.2, 0.25, 0.11], rpy: [0.0, 0.0, 1.570796]}}
  - {id: bk2, class: Book, pose: {position: [0.3, 0.25, 0.11], rpy: [0.0, 0.0, 1.570796]}}
  - {id: ap1, class: Apple, pose: {position: [0.42, 0.05, 0.0375]}}
  - {id: or1, class: Orange, pose: {position: [0.42, 0.17, 0.035]}}
  - {id: bn1, class: Banana, pose: {position: [0.25, -0.05, 0.02]}}
  - {id: sh1, class: ShampooBottle, pose: {position: [0.45, -0.15, 0.0325], rpy: [1.570796, 0.0, 1.570796]}}
  - {id: cb1, class: CerealBox, pose: {position: [0.3, -0.35, 0.14]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.3, -0.5, 0.105]}}
