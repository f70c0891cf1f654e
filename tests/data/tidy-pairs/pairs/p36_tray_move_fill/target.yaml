# p36_tray_move_fill, target (with a simulator's noise): the tray moves onto STAGING (turned a quarter), then a small bowl and a mug go into it
pmk: 1
scene: p36_tray_move_fill-target
lab: ../../lab.yaml
objects:
  - {id: tr1, class: Tray, pose: {position: [0.35053, -0.46791, 0.01553], rpy: [0.0, 0.0, 1.556746]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.34689, -0.55062, 0.0324], rpy: [0.0, 0.0, 0.005641]}}
  - {id: mg1, class: Mug, pose: {position: [0.34857, -0.37754, 0.05541], rpy: [0.0, 0.0, -0.034694]}}
