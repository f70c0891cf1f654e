# p31_settings_match, initial: two identical small plates and two identical small bowls: each bowl on a plate, ids crossed
pmk: 1
scene: p31_settings_match-initial
lab: ../../lab.yaml
objects:
  - {id: ps1, class: PlateSmall, pose: {position: [0.25, -0.45, 0.0075]}}
  - {id: ps2, class: PlateSmall, pose: {position: [0.25, 0.45, 0.0075]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.3, -0.15, 0.025]}}
  - {id: bs2, class: BowlSmall, pose: {position: [0.3, 0.15, 0.025]}}
