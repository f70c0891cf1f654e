# p14_plate_lid, initial: a small plate covers the large bowl as a lid (wider than the bowl: it rests on the rim, overhanging)
pmk: 1
scene: p14_plate_lid-initial
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.45, 0.1, 0.045]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.3, -0.3, 0.0075]}}
