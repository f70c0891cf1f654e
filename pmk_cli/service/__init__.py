"""`pmk serve`: the knowledge base held open for planners, JSON lines on stdin/stdout or over
HTTP on 127.0.0.1 (:mod:`server`).

Imports: the families (imported when first asked for), the write path, storage.
"""
