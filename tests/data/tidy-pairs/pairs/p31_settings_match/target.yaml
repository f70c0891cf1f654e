# p31_settings_match, target (with a simulator's noise): two identical small plates and two identical small bowls: each bowl on a plate, ids crossed
pmk: 1
scene: p31_settings_match-target
lab: ../../lab.yaml
objects:
  - {id: ps2, class: PlateSmall, pose: {position: [0.49906, -0.14799, 0.00924], rpy: [0.0, 0.0, -0.021391]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.49814, 0.1487, 0.00986], rpy: [0.0, 0.0, -0.001672]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.50183, 0.15263, 0.03738], rpy: [0.0, 0.0, -0.012994]}}
  - {id: bs2, class: BowlSmall, pose: {position: [0.50069, -0.14754, 0.03875], rpy: [0.0, 0.0, -0.044689]}}
