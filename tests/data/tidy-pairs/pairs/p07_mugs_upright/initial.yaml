# p07_mugs_upright, initial: two identical mugs, one upside down and one lying on its side handle up, stand upright elsewhere (upside down is the same box as upright: only the side one's turn shows in box IoU)
pmk: 1
scene: p07_mugs_upright-initial
lab: ../../lab.yaml
objects:
  - {id: mg1, class: Mug, pose: {position: [0.3, 0.1, 0.0475], rpy: [3.141593, 0.0, 0.0]}}
  - {id: mg2, class: Mug, pose: {position: [0.3, 0.3, 0.0575], rpy: [0.0, 1.570796, 0.3]}}
