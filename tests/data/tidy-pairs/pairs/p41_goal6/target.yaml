# p41_goal6, target (with a simulator's noise): 6 items: fruit and an upright chips can into the clear box, a mug lying on its side stood up, a notebook laid flat; a drill stays
pmk: 1
scene: p41_goal6-target
lab: ../../lab.yaml
objects:
  - {id: bx1, class: ClearBox, pose: {position: [0.6506, -0.15234, 0.07527], rpy: [0.0, 0.0, 0.01351]}}
  - {id: ap1, class: Apple, pose: {position: [0.5389, -0.14777, 0.0446], rpy: [0.0, 0.0, -0.048298]}}
  - {id: or1, class: Orange, pose: {position: [0.65326, -0.14958, 0.04278], rpy: [0.0, 0.0, 0.046253]}}
  - {id: cc1, class: ChipsCan, pose: {position: [0.75761, -0.14744, 0.1342], rpy: [0.0, 0.0, -0.048513]}}
  - {id: mg1, class: Mug, pose: {position: [0.40238, 0.29788, 0.04864], rpy: [0.0, 0.0, -0.019572]}}
  - {id: nb1, class: Notebook, pose: {position: [0.21707, 0.29745, 0.00648], rpy: [1.570796, 0.0, 1.563777]}}
