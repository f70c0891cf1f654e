# Two mugs on the IOC-Lab's tables (the classes come from examples/kitchen.ttl):
#   pmk assert --ontology examples/kitchen.ttl examples/mugs.yaml
# The scene format is docs/scene-format.md.
pmk: 1
scene: mugs
lab: ioc-lab                 # the case study's lab (a bundled lab: docs/lab-format.md)
frame: world
objects:
  - id: mug01
    class: Mug
    pose:
      position: [0.50, -0.60, 0.05]      # on the main table, in PR2
  - id: mug02
    class: TeaMug
    filled: true                          # its class's content mass counts: 0.55 kg
    pose:
      position: [0.33, 0.45, 0.10]       # on the serving table, in PR5
