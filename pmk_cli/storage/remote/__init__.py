"""A knowledge base on a SPARQL 1.1 server (``--kb http://host:port/query``): :mod:`http`, the
SPARQL Protocol client (errors, credentials), each request within one deadline
(:mod:`deadline`); :mod:`store`, the backend (an in-memory copy of the server's private graph,
written back by leased (:mod:`lease`), guarded, staged updates: :mod:`commit`); :mod:`parts`
and :mod:`replica`, that copy's pieces and its cache; :mod:`audit`, what other clients changed.

Imports: the storage modules beside it (sqlite, protocol, dataset, lock) and :mod:`pmk_cli.errors`.
"""
