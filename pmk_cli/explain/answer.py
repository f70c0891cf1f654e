"""`pmk why FACT` and `pmk why --not FACT` (why.md): the answer, as JSON and as a tree.

JSON: ``{"fact": [s, p, o], "holds": true, "rule": "...", "premises": [...]}``, nested; a leaf has
``"rule": null`` and its ``"origin"``; full IRIs, a literal as ``{"value", "datatype"}``, a blank
node as ``_:name`` (the knowledge base's own label, the same for the same node in one answer).
A leaf's ``"axiom"`` is every triple it stands for (a class expression's with the axiom that
names it); a step's, what the rule read of a class expression. Together the leaves' triples
entail the fact under OWL 2 RL and pmk's rules, and every leaf is needed.
"""

from __future__ import annotations

from pmk_cli.explain import spatial
from pmk_cli.explain.derive import derive
from pmk_cli.explain.facts import CLASS_OBJECTS, Names, split_words
from pmk_cli.explain.missing import why_not
from pmk_cli.explain.origins import Origins
from pmk_cli.explain.shown import Shown
from pmk_cli.explain.view import View
from pmk_cli.results import Result
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import G
from pmk_cli.storage.reader import KB, opened

Triple = tuple[str, str, str]
RULES = [spatial.pmk_rules]


def open_view(store) -> View:
    spatial_terms = set(store.situation_terms(G.SITUATION) or []) | set(store.situation_terms(G.INFERRED) or [])
    return View(store, {term for term in spatial_terms if t.is_iri(term)})


def why(path: KB, words: list[str], negate: bool = False, every: bool = False, most: int = 10) -> Result:
    with opened(path) as reader:
        view = reader.memo(("explain", "view"), lambda: open_view(reader.store))  # a server's Reader keeps it until the next write
        return answer(view, words, negate, every, most)


def answer(view: View, words: list[str], negate: bool = False, every: bool = False, most: int = 10) -> Result:
    names = Names(view)
    s_word, p_word, o_word = split_words(words)
    p = names.predicate(p_word)
    s = names.term(s_word, "class" if p in CLASS_OBJECTS and p != t.TYPE else "subject")  # Artifact subClassOf ...: pmk's
    o = names.value(s, p, o_word)
    fact = (s, p, o)
    holds = view.holds(fact)
    if not holds:
        return why_not(view, fact, negate)
    found = derive(view, fact, RULES, most if every else 1)
    origins = Origins(view)
    shown = Shown(view)
    docs = [shown.json(d, origins) for d in found]
    text = "\n\n".join(shown.tree(d, origins) for d in found) if found else f"{shown.fact(fact)}: held, but pmk finds no derivation"
    if negate:
        text = f"{shown.fact(fact)} holds:\n{text}"
    data: object = {"fact": shown.triple(fact), "holds": True, "derivations": docs} if every else {**docs[0], "holds": True}
    return Result(data, text=text + "\n", answer=not negate)


FEATURES = {"mass": t.pmk("mass"), "material": t.pmk("hasMaterial"), "friction": t.pmk("friction"), "size": t.pmk("hasSize")}


def features_why(path: KB, obj: str, iri: bool = False) -> Result:
    """`pmk query features OBJ --why`: the features, and for each class and value the rule that
    gives it with its leaves' files and lines (the derivations `pmk why` prints)."""
    from pmk_cli.results import Table
    from pmk_cli.world.features import query_features

    base = query_features(path, obj, iri)
    with opened(path) as reader:
        view = reader.memo(("explain", "view"), lambda: open_view(reader.store))
        x = reader.resolve(obj)
        classes = sorted((c for c in reader.types(x) if t.is_iri(c) and not c.startswith(f"<{t.OWL}")), key=t.local_name)
        locals_ = [t.local_name(c) for c in classes]
        asked = [(t.compact(c[1:-1]) if locals_.count(t.local_name(c)) > 1 else t.local_name(c), (x, t.TYPE, c)) for c in classes]
        asked += [(key, (x, prop, o)) for key, prop in FEATURES.items() for o in sorted(reader.values(x, prop))[:1]]
        origins, shown = Origins(view), Shown(view)
        rows, why_data = [], {}
        for name, fact in asked:
            found = derive(view, fact, RULES) if view.holds(fact) else []
            if not found:
                continue
            d = found[0]
            why_data[name] = shown.json(d, origins)
            files = sorted({shown.origin_text(origins.of(leaf.fact, leaf.src)) for leaf in d.leaves()})
            rows.append([name, "asserted" if d.rule is None else d.rule, "; ".join(files)])
    data = {**base.data, "why": why_data}  # type: ignore[dict-item]
    tables = [*base.tables, Table(["feature", "rule", "from"], rows, title=f"why (pmk why {obj} a CLASS shows the whole derivation)")]
    return Result(data, tables, warnings=base.warnings)
