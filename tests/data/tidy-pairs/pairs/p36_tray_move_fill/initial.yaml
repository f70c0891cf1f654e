# p36_tray_move_fill, initial: the tray moves onto STAGING (turned a quarter), then a small bowl and a mug go into it
pmk: 1
scene: p36_tray_move_fill-initial
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.35, 0.35, 0.015]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.6, 0.0, 0.025]}}
  - {id: mg1, class: Mug, pose: {position: [0.3, -0.05, 0.0475]}}
