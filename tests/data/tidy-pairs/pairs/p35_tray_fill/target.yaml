# p35_tray_fill, target (with a simulator's noise): the tray standing on KIT is filled with an apple, an orange and a small cup
pmk: 1
scene: p35_tray_fill-target
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.69877, 0.2521, 0.0153], rpy: [0.0, 0.0, 0.027535]}}
  - {id: ap1, class: Apple, pose: {position: [0.60281, 0.19669, 0.04791], rpy: [0.0, 0.0, -0.038421]}}
  - {id: or1, class: Orange, pose: {position: [0.69882, 0.30253, 0.04606], rpy: [0.0, 0.0, 0.004514]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.80325, 0.19686, 0.05379], rpy: [0.0, 0.0, -0.017315]}}
