"""Planning (the black box for planners): reach (:mod:`reach`), action feasibility with
reasons (:mod:`feasibility`), placement regions (:mod:`placement`), manipulation constraints
(:mod:`constraints`), tasks (:mod:`tasks`), the PDDL domain and problem (:mod:`pddl`), the
planners (:mod:`planners`) and `pmk plan` (:mod:`plan`).

Imports: the packages below it (world, perception, situation, reasoning, storage).
"""
