"""The knowledge base's storage: every read and write of the packages above goes through
:class:`protocol.Backend`, opened by location in :mod:`backends`.

Modules: :mod:`protocol` (the graphs, precedence of values, the Backend operations),
:mod:`backends` (location -> backend: a path, or a SPARQL server's URL), :mod:`remote` (a KB on a
SPARQL 1.1 server, docs/shared-kb.md), :mod:`dataset` (the quads every SPARQL view holds),
:mod:`sqlite` (the embedded file, the default) with
:mod:`packed` (the situation's packed parts) and :mod:`lock`, :mod:`terms` (N-Triples terms),
:mod:`reader` (one value per single-valued property, types, names, poses; :func:`reader.opened`),
:mod:`sparql` (SELECT/ASK over the union graph; :mod:`sparql.keys`, what a query can read), :mod:`backup` (export, backup files), :mod:`files`
(the other files pmk writes, atomically) and :mod:`integrity` (`pmk kb check`).

The Backend's operations, in groups (each documented in :mod:`protocol`):

- life: ``close``, ``transaction`` (all or nothing), ``version`` (changes on any commit),
  ``integrity``;
- bookkeeping: ``meta``, ``set_meta`` (JSON values: the compiled TBox, settings, ontologies);
- quad reads: ``objects``, ``objects_src``, ``subjects`` (rdf:type with subclass members),
  ``subjects_src``, ``subjects_with``, ``predicate_rows``, ``rows_for_subjects``,
  ``quads_for_subjects``, ``supers``, ``graph_rows``, ``all_rows``, ``quads``, ``count``,
  ``sources``;
- quad writes: ``insert``, ``delete_src``, ``clear``;
- names (local name -> IRI): ``add_names``, ``delete_names``, ``lookup``, ``lookup_many``;
- episodes: ``episodes``, ``open_episodes``, ``close_episodes``, ``add_episodes``,
  ``last_stamp``, ``episode_triples``;
- the packed situation: ``set_situation``, ``set_situation_delta``, ``situation_terms``,
  ``situation_delta``, ``situation_ids``, ``situation_where``, ``subject_ids``, ``situation_triples``,
  ``whole_chunks``, ``part_count``, ``set_boxes``, ``boxes``.

Imports: only :mod:`pmk_cli.errors` and :mod:`pmk_cli.results`; no SQL outside :mod:`sqlite`,
:mod:`packed` and the in-memory copy of :mod:`remote.store` (its parts and replica); HTTP only in :mod:`remote.http`.
"""
