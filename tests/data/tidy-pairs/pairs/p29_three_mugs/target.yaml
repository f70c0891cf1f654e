# p29_three_mugs, target (with a simulator's noise): three identical mugs: two targets are where two mugs already stand, under other ids; matched by class one mug moves
pmk: 1
scene: p29_three_mugs-target
lab: ../../lab.yaml
objects:
  - {id: mg1, class: Mug, pose: {position: [0.29937, 0.00114, 0.04637], rpy: [0.0, 0.0, -0.001585]}}
  - {id: mg2, class: Mug, pose: {position: [0.30318, 0.30332, 0.04763], rpy: [0.0, 0.0, -0.042315]}}
  - {id: mg3, class: Mug, pose: {position: [0.54694, -0.00068, 0.04607], rpy: [0.0, 0.0, -0.020208]}}
