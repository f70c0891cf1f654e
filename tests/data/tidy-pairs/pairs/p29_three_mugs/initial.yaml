# p29_three_mugs, initial: three identical mugs: two targets are where two mugs already stand, under other ids; matched by class one mug moves
pmk: 1
scene: p29_three_mugs-initial
lab: ../../lab.yaml
objects:
  - {id: mg1, class: Mug, pose: {position: [0.3, -0.3, 0.0475]}}
  - {id: mg2, class: Mug, pose: {position: [0.3, 0.0, 0.0475]}}
  - {id: mg3, class: Mug, pose: {position: [0.3, 0.3, 0.0475]}}
