"""`pmk show`: pictures of the knowledge base. :mod:`scene` gathers what is drawn — boxes,
placement regions with their occupancy, reachability areas, fixed sensors, robots' bases, an
object's relations, a plan's steps — from the same functions the commands answer with;
:mod:`draw` draws it with matplotlib (the optional `show` extra), as SVG whose elements carry
the individuals' names as ids, PNG or PDF.

Imports: :mod:`pmk_cli.planning`, :mod:`pmk_cli.perception`, :mod:`pmk_cli.world`,
:mod:`pmk_cli.situation`, :mod:`pmk_cli.storage`.
"""
