# The set-up done: the YuMi put the wineglass on PR5 (the serving table), as perception then sees it.
pmk: 1
scene: wineglass-on-pr5
lab: ioc-lab                 # the case study's lab (a bundled lab: docs/lab-format.md)
frame: world
objects:
  - id: wineglass01
    class: Wineglass
    pose:
      position: [0.33, 0.45, 0.14]
    tag: 1
