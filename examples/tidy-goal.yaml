# Tidy up (docs/goals.md): two mugs into the crate, the plates stacked, the third mug left alone.
pmk-goal: 1
goal:
  - [mug1, inside, crate]
  - [mug2, inside, crate]
  - [plate2, on, plate1]
keep: [mug3]
