# p14_plate_lid, target (with a simulator's noise): a small plate covers the large bowl as a lid (wider than the bowl: it rests on the rim, overhanging)
pmk: 1
scene: p14_plate_lid-target
lab: ../../lab.yaml
objects:
  - {id: bl1, class: BowlLarge, pose: {position: [0.44862, 0.10168, 0.04595], rpy: [0.0, 0.0, -0.045029]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.45117, 0.09977, 0.09586], rpy: [0.0, 0.0, -0.020131]}}
