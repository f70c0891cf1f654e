# p42_goal8, target (with a simulator's noise): 8 items: plates stacked with a bowl on top, a cup nested, the utensil holder to where a snack box stands, a fork and a spoon into it
pmk: 1
scene: p42_goal8-target
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.55104, 0.20154, 0.01265], rpy: [0.0, 0.0, -0.014302]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.39921, -0.19984, 0.05393], rpy: [0.0, 0.0, 0.034479]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.55319, 0.19791, 0.03039], rpy: [0.0, 0.0, -0.049492]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.55249, 0.20304, 0.06375], rpy: [0.0, 0.0, -0.008005]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.40067, -0.19727, 0.05598], rpy: [0.0, 0.0, 0.049618]}}
  - {id: uh1, class: UtensilHolder, pose: {position: [0.60189, -0.10097, 0.06132], rpy: [0.0, 0.0, -0.00567]}}
  - {id: fk1, class: Fork, pose: {position: [0.57798, -0.09859, 0.10376], rpy: [0.0, 1.570796, 0.048335]}}
  - {id: sp1, class: Spoon, pose: {position: [0.6189, -0.09734, 0.09538], rpy: [0.0, 1.570796, 0.020763]}}
