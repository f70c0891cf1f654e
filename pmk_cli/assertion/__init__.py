"""The write path: perception input -> reasoning -> stored knowledge. Ontology files into a
knowledge base (:mod:`ontologies`), `pmk assert` (:mod:`scenes`), `pmk retract`
(:mod:`retract`), `pmk kb import` (:mod:`restore`). Each write is one transaction.

Imports: every package below it but planning (perception, situation, reasoning, storage).
"""
