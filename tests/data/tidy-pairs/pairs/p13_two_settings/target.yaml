# p13_two_settings, target (with a simulator's noise): two place settings: each plate moves, then its bowl goes on it (large bowl on large plate, small on small)
pmk: 1
scene: p13_two_settings-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.45006, -0.20223, 0.00844], rpy: [0.0, 0.0, -0.019415]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.45221, -0.20051, 0.06531], rpy: [0.0, 0.0, 0.025379]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.44901, 0.19695, 0.0061], rpy: [0.0, 0.0, 0.009062]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.45118, 0.19894, 0.04023], rpy: [0.0, 0.0, 0.032201]}}
