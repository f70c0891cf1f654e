# p30_mugs_into_tray, target (with a simulator's noise): three identical mugs go into the tray on KIT, handles along y, ids permuted against distance
pmk: 1
scene: p30_mugs_into_tray-target
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.70065, 0.24891, 0.01518], rpy: [0.0, 0.0, 0.045597]}}
  - {id: mg3, class: Mug, pose: {position: [0.59689, 0.24708, 0.05712], rpy: [0.0, 0.0, 1.572611]}}
  - {id: mg1, class: Mug, pose: {position: [0.697, 0.24972, 0.05702], rpy: [0.0, 0.0, 1.617424]}}
  - {id: mg2, class: Mug, pose: {position: [0.79823, 0.24982, 0.05763], rpy: [0.0, 0.0, 1.5989]}}
