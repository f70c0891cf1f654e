"""`pmk plan --goal` (docs/goals.md), in the order the data flows: :mod:`reading` (a goal file
or a target scene, checked without the KB), :mod:`matching` (interchangeable objects),
:mod:`places` (resting places, free spots, packing: box geometry), :mod:`build` (goal slots,
who is involved, the locations), :mod:`encode` (the PDDL problem), :mod:`replay` (the plan
checked on the boxes), :mod:`why` (the reason when there is none)."""
