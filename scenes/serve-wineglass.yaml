# serve-wineglass (paper, figure 12): the wineglass is inside the box; the can occupies PR3,
# the hand-over region on the small table. Poses in world (the YuMi base frame), metres.
pmk: 1
scene: serve-wineglass
lab: ioc-lab                 # the case study's lab (a bundled lab: docs/lab-format.md)
frame: world
objects:
  - id: wineglass01
    class: Wineglass
    pose:
      position: [0.40, -0.35, 0.11]
    tag: 1
  - id: can01
    class: Can
    pose:
      position: [0.40, -0.06, 0.175]
    tag: 2
