# p35_tray_fill, initial: the tray standing on KIT is filled with an apple, an orange and a small cup
pmk: 1
scene: p35_tray_fill-initial
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.7, 0.25, 0.015]}}
  - {id: ap1, class: Apple, pose: {position: [0.3, -0.2, 0.0375]}}
  - {id: or1, class: Orange, pose: {position: [0.3, 0.0, 0.035]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.3, 0.2, 0.045]}}
