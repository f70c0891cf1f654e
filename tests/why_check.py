"""Checking a `pmk why --json` answer independently of pmk's reasoner: its leaves' triples are
given to owlrl (tests/owl_reference.py), which must entail the fact; with any one leaf taken
away, it must not. A step of pmk's own rules (pmk:on, pmk:occupies...) is taken as given when
every leaf under it is there: owlrl knows no geometry (the spatial tests check those steps)."""

from __future__ import annotations

from owl_reference import owlrl_closure

from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
STRING = f"<{t.XSD}string>"


def nt(term) -> str:
    """A JSON term back to N-Triples, as a tool reading the answer would."""
    if isinstance(term, dict):
        lexical = term["lexical"].replace("\\", "\\\\").replace('"', '\\"')
        return f'"{lexical}"' if term["datatype"] == STRING[1:-1] else f'"{lexical}"^^<{term["datatype"]}>'
    return term if term.startswith("_:") else f"<{term}>"


def plain(term: str) -> str:
    """RDF 1.1: "x" and "x"^^xsd:string are one literal (rdflib keeps them apart)."""
    return term[: -len(f"^^{STRING}")] if term.endswith(f'"^^{STRING}') else term


def fact_of(node: dict) -> Triple:
    return tuple(plain(nt(x)) for x in node["fact"])  # type: ignore[return-value]


def leaves(node: dict) -> list[dict]:
    if node.get("rule") is None:
        return [node]
    return [leaf for p in node.get("premises", []) for leaf in leaves(p)]


def pmk_steps(node: dict) -> list[dict]:
    out = [node] if str(node.get("rule") or "").startswith("pmk:") else []
    return out + [s for p in node.get("premises", []) for s in pmk_steps(p)]


def triples_of(leaf: dict) -> list[Triple]:
    return [tuple(plain(nt(x)) for x in tr) for tr in (leaf.get("axiom") or [leaf["fact"]])]  # type: ignore[misc]


def rules_of(node: dict) -> set[str]:
    return {node.get("rule") or ""} | {r for p in node.get("premises", []) for r in rules_of(p)}


def closure(triples: list[Triple], reference: str) -> set[Triple]:
    if reference == "owlrl":
        return owlrl_closure(triples)[0]
    from pmk_cli.reasoning.schema import fast_closure

    inferred, _tb, _errors = fast_closure(list(dict.fromkeys(triples)))
    return set(triples) | set(inferred)


def entails(doc: dict, without: Triple | None = None) -> bool:
    """owlrl's closure of the leaves (less the one whose fact is ``without``) holds the fact.
    owlrl's prp-key ignores a key's last property (tests/owl_families.py), so with a leaf taken
    away a key's derivation is checked by pmk's engine, which tests/test_differential.py checks
    against owlrl where owlrl is right."""
    reference = "pmk" if without is not None and "prp-key" in rules_of(doc) else "owlrl"
    kept = [leaf for leaf in leaves(doc) if fact_of(leaf) != without]
    # the leaf's triple goes wherever it is written: also inside another leaf's class expression
    # (an anonymous inverse property is written with the restriction that names it)
    given = [tr for leaf in kept for tr in triples_of(leaf) if tr != without]
    kept_facts = {fact_of(leaf) for leaf in kept}
    for step in pmk_steps(doc):  # pmk's rules: their conclusion, when every leaf under them is there
        if all(fact_of(leaf) in kept_facts for leaf in leaves(step)):
            given.append(fact_of(step))
    found = closure(given, reference)
    return fact_of(doc) in {tuple(plain(x) for x in tr) for tr in found} | {fact_of(doc)} & set(given)


def check(doc: dict) -> list[str]:
    """What is wrong with the derivation (nothing: [])."""
    if not entails(doc):
        return [f"the leaves do not entail {fact_of(doc)}"]
    wrong = []
    for fact in sorted({fact_of(leaf) for leaf in leaves(doc)}):
        if fact != fact_of(doc) and entails(doc, without=fact):
            wrong.append(f"leaf {fact} is not needed")
    return wrong
