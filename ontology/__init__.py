"""The bundled ontology files (package data, read with importlib.resources)."""
