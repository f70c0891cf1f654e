# p13_two_settings, initial: two place settings: each plate moves, then its bowl goes on it (large bowl on large plate, small on small)
pmk: 1
scene: p13_two_settings-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.3, -0.4, 0.01]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.3, 0.4, 0.0075]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.7, 0.0, 0.045]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.25, 0.0, 0.025]}}
