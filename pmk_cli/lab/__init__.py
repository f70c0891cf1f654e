"""Lab files (docs/lab-format.md): a workplace described in YAML or JSON, read with the line of
every key (:mod:`document`), checked section by section against the lab itself and the
metaontology's vocabulary (:mod:`reading`), compiled into the ontology's schema and instance
layers (:mod:`compile`), as ontology sources for the write path (:mod:`files`), and written
back from a knowledge base (:mod:`export`); `pmk lab check|compile|list` (:mod:`answers`), the
shipped closures (:mod:`shipped`).

Imports: perception (the scene ids' rule, the YAML loader), situation (geometry), reasoning
(ontology sources, the vocabulary), storage (terms, reading a KB), bounds, errors, results.
"""
