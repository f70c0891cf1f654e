"""The world model: the knowledge base's robots, arms, grippers, reachability areas and
placement regions (:mod:`model`), and what manipulation needs to know of an object
(:mod:`objects`), as typed values read from the materialised graph; `pmk query features`
(:mod:`features`). Read-only.

Imports: :mod:`pmk_cli.situation`, :mod:`pmk_cli.storage`.
"""
