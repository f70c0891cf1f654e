# p15_lid_on_filled_bowl, initial: an orange goes into the large bowl, then a large plate covers it: the lid must come last
pmk: 1
scene: p15_lid_on_filled_bowl-initial
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.5, -0.1, 0.045]}}
  - {id: or1, class: Orange, pose: {position: [0.3, 0.3, 0.035]}}
  - {id: pl1, class: PlateLarge, pose: {position: [0.28, -0.4, 0.01]}}
