# serve-coffee (paper, figure 13): a filled cup inside the box; the wineglass occupies PR3.
pmk: 1
scene: serve-coffee
lab: ioc-lab                 # the case study's lab (a bundled lab: docs/lab-format.md)
frame: world
objects:
  - id: cup01
    class: Cup
    pose:
      position: [0.40, -0.35, 0.07]
    filled: true
    tag: 3
  - id: wineglass01
    class: Wineglass
    pose:
      position: [0.40, -0.06, 0.19]
    tag: 1
