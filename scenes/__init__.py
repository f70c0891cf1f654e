"""The bundled case-study scenes."""
