# p07_mugs_upright, target (with a simulator's noise): two identical mugs, one upside down and one lying on its side handle up, stand upright elsewhere (upside down is the same box as upright: only the side one's turn shows in box IoU)
pmk: 1
scene: p07_mugs_upright-target
lab: ../../lab.yaml
objects:
  - {id: mg1, class: Mug, pose: {position: [0.4524, -0.25194, 0.04878], rpy: [0.0, 0.0, 0.013822]}}
  - {id: mg2, class: Mug, pose: {position: [0.45115, -0.11999, 0.04933], rpy: [0.0, 0.0, -0.005813]}}
