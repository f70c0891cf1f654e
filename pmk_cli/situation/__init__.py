"""The situation (the paper's Context Reasoning): geometry (:mod:`geometry`), the spatial
relations between boxes (:mod:`relations`, relations.md), what they are computed from
(:mod:`layout`), computing and storing them at assertion time (:mod:`stored`), reading them
back (:mod:`query`, `pmk query spatial`), and episodes over time (:mod:`temporal`).

Imports: :mod:`pmk_cli.reasoning` (the entailments of spatial facts) and :mod:`pmk_cli.storage`.
"""
