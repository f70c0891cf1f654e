"""`pmk why`: one derivation of a fact, down to what was asserted and where (why.md).

view (the KB as stored, leaves marked) -> rules, spatial (OWL 2 RL's and pmk's rules read
backwards) -> derive (the smallest derivation) -> origins (files and lines) -> shown (terms for a
user and a tool) -> answer (`pmk why`, `query features --why`); missing (`--not`).

Imports: the packages below it (lab, world, situation, reasoning, storage).
"""
