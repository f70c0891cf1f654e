# p15_lid_on_filled_bowl, target (with a simulator's noise): an orange goes into the large bowl, then a large plate covers it: the lid must come last
pmk: 1
scene: p15_lid_on_filled_bowl-target
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.50051, -0.10067, 0.04527], rpy: [0.0, 0.0, -0.029889]}}
  - {id: or1, class: Orange, pose: {position: [0.5033, -0.09943, 0.04462], rpy: [0.0, 0.0, -0.035121]}}
  - {id: pl1, class: PlateLarge, pose: {position: [0.50172, -0.10319, 0.09717], rpy: [0.0, 0.0, 0.003877]}}
