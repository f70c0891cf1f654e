"""pmk: Perception and Manipulation Knowledge for robot manipulation planning.

The packages follow the data's path (the paper's Figure 3: perception -> knowledge base ->
reasoning -> planner), and each imports only those before it in this list:

- :mod:`errors`, :mod:`results` - the one exception tree and the result dataclasses;
- :mod:`storage` - the knowledge base behind one protocol (SQLite file today);
- :mod:`reasoning` - ontology files, the TBox, OWL 2 RL, one value per single-valued feature;
- :mod:`situation` - geometry, spatial relations, the stored situation, temporal episodes;
- :mod:`world` - the KB's robots, arms, grippers, regions and objects as typed values;
- :mod:`perception` - scene files, ROS input, detections, sensor reasoning;
- :mod:`planning` - feasibility, reach, placement, constraints, tasks, PDDL, planners;
- :mod:`assertion` - the write path: input -> reasoning -> stored knowledge;
- :mod:`service` - the JSON-lines / HTTP server;
- :mod:`cli` - the Typer front end, the only place that imports typer, rich or click.

tests/test_layout.py checks the order and that the import graph has no cycle.
"""

__version__ = "0.1.0"
