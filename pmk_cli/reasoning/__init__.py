"""Reasoning: ontology files and their OWL 2 RL closure (owlrl, imported lazily, in
:mod:`ontology`), the compiled TBox (:mod:`tbox`), pmk's incremental OWL RL engine
(:mod:`engine`), the entailments of newly asserted individuals (:mod:`individuals`), one value
per single-valued feature (:mod:`values`), class names for scenes and detectors
(:mod:`classes`), and `pmk ontology check` (:mod:`ontology_check`).

Imports: :mod:`pmk_cli.storage` (and errors, results).
"""
