# p44_goal12, target (with a simulator's noise): 12 items: two chips cans upright into the clear box, three identical mugs in a row (one already in place), a plate lid on a bowl, a cup nested, two plates stacked
pmk: 1
scene: p44_goal12-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.64662, -0.19843, 0.07211], rpy: [0.0, 0.0, -0.003841]}}
  - {id: bl1, class: BowlLarge, pose: {position: [0.45021, 0.34732, 0.04653], rpy: [0.0, 0.0, -0.036562]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.29902, 0.04771, 0.05252], rpy: [0.0, 0.0, -0.011538]}}
  - {id: pl1, class: PlateLarge, pose: {position: [0.29937, -0.22057, 0.01161], rpy: [0.0, 0.0, 0.019007]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.54851, -0.20014, 0.13307], rpy: [0.0, 0.0, -0.024871]}}
  - {id: cc2, class: ChipsCan, pose: {position: [0.67973, -0.20185, 0.1358], rpy: [0.0, 0.0, -0.014727]}}
  - {id: mg1, class: Mug, pose: {position: [0.70087, 0.14907, 0.04547], rpy: [0.0, 0.0, -0.0458]}}
  - {id: mg2, class: Mug, pose: {position: [0.69913, 0.25033, 0.04797], rpy: [0.0, 0.0, -0.022384]}}
  - {id: mg3, class: Mug, pose: {position: [0.70298, 0.05252, 0.04941], rpy: [0.0, 0.0, -0.038425]}}
  - {id: ps1, class: PlateSmall, pose: {position: [0.44818, 0.35086, 0.09869], rpy: [0.0, 0.0, 0.002717]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.3026, 0.0505, 0.05454], rpy: [0.0, 0.0, 0.042247]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.29748, -0.22315, 0.02735], rpy: [0.0, 0.0, -0.025632]}}
