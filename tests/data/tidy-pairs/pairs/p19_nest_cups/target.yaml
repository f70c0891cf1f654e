# p19_nest_cups, target (with a simulator's noise): two small cups nest in two large cups that stay (copies: either small cup in either large one)
pmk: 1
scene: p19_nest_cups-target
lab: ../../lab.yaml
objects:
  - {id: cl1, class: CupLarge, pose: {position: [0.40204, 0.24661, 0.05584], rpy: [0.0, 0.0, 0.006085]}}
  - {id: cl2, class: CupLarge, pose: {position: [0.5531, 0.00285, 0.05784], rpy: [0.0, 0.0, 0.010244]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.40198, 0.24837, 0.05217], rpy: [0.0, 0.0, 0.011757]}}
  - {id: cs2, class: CupSmall, pose: {position: [0.54664, 0.00206, 0.05564], rpy: [0.0, 0.0, 0.039966]}}
