"""The baseline pmk's assert is measured against: one full owlrl closure of the same ontology
plus the same individuals, as a hand-written rdflib + owlrl script would do it.

    python bench/owlrl_closure.py KB

Reads the ontology files' triples and every asserted triple (the individuals, their pose and
size nodes) from a knowledge base that pmk wrote, so both sides reason over exactly the same
input; parses them with rdflib and expands the graph with owlrl's OWL 2 RL semantics.
"""

import sqlite3
import sys

import owlrl
import rdflib

ONTOLOGY, ASSERTED = 0, 2


def main() -> None:
    conn = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
    lines = [f"{s} {p} {o} ." for s, p, o in conn.execute("SELECT s, p, o FROM quads WHERE g IN (?, ?)", (ONTOLOGY, ASSERTED))]
    graph = rdflib.Graph()
    graph.parse(data="\n".join(lines), format="nt")
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    print(f"{len(lines)} triples in, {len(graph)} after the closure")


if __name__ == "__main__":
    main()
