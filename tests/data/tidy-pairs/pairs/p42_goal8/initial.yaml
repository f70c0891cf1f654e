# p42_goal8, initial: 8 items: plates stacked with a bowl on top, a cup nested, the utensil holder to where a snack box stands, a fork and a spoon into it
pmk: 1
scene: p42_goal8-initial
lab: ../../lab.yaml
objects:
  - {id: pl1, class: PlateLarge, pose: {position: [0.55, 0.2, 0.01]}}
  - {id: pl2, class: PlateLarge, pose: {position: [0.25, 0.45, 0.01]}}
  - {id: bs1, class: BowlSmall, pose: {position: [0.25, -0.45, 0.025]}}
  - {id: cl1, class: CupLarge, pose: {position: [0.4, -0.2, 0.055]}}
  - {id: cs1, class: CupSmall, pose: {position: [0.25, 0.15, 0.045]}}
  - {id: uh1, class: UtensilHolder, pose: {position: [0.25, -0.2, 0.06]}}
  - {id: fk1, class: Fork, pose: {position: [0.4, 0.0, 0.01]}}
  - {id: sp1, class: Spoon, pose: {position: [0.4, -0.06, 0.01]}}
  - {id: sb1, class: SnackBox, pose: {position: [0.6, -0.1, 0.105]}}
  - {id: cb1, class: CerealBox, pose: {position: [0.78, -0.32, 0.14]}}
