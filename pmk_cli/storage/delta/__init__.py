"""Following writes by their deltas: :mod:`log`, what each write changed, kept in the knowledge
base by the SQLite backend; :mod:`index`, the SPARQL index of a write's state made from an
earlier index and that log."""
