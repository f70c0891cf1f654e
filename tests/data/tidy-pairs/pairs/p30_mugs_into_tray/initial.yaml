# p30_mugs_into_tray, initial: three identical mugs go into the tray on KIT, handles along y, ids permuted against distance
pmk: 1
scene: p30_mugs_into_tray-initial
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.7, 0.25, 0.015]}}
  - {id: mg1, class: Mug, pose: {position: [0.25, -0.3, 0.0475]}}
  - {id: mg2, class: Mug, pose: {position: [0.25, -0.1, 0.0475]}}
  - {id: mg3, class: Mug, pose: {position: [0.25, 0.1, 0.0475]}}
