"""How an answer of `pmk why` reads: terms by local name and class expressions in Manchester
syntax for a user (the tree), full IRIs and typed literals for a tool (JSON)."""

from __future__ import annotations

from pmk_cli.explain.derive import Derivation
from pmk_cli.explain.origins import Origins
from pmk_cli.explain.view import View
from pmk_cli.storage import terms as t

Triple = tuple[str, str, str]
SHORT = {t.TYPE: "a", t.SUBCLASS: "subClassOf"}


def _short(path: str) -> str:
    """A file under the working directory as a relative path (the tree is read at a terminal);
    JSON keeps the absolute one."""
    import os

    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return rel if not rel.startswith("..") else path


class Shown:
    """Terms as a user reads them (local names, class expressions) and as a tool reads them."""

    def __init__(self, view: View) -> None:
        self.view = view

    # ---- JSON --------------------------------------------------------------------------------
    def term(self, term: str) -> object:
        if t.is_iri(term):
            return term[1:-1]
        if t.is_literal(term):
            lexical, datatype, lang = t.literal_parts(term)
            value: object = t.value(term) if datatype else lexical
            out: dict[str, object] = {"value": value, "datatype": (datatype or f"<{t.XSD}string>")[1:-1], "lexical": lexical}
            if lang:
                out["lang"] = lang
            return out
        return term  # _:name

    def triple(self, fact: Triple) -> list[object]:
        return [self.term(x) for x in fact]

    def json(self, d: Derivation, origins: Origins) -> dict[str, object]:
        out: dict[str, object] = {"fact": self.triple(d.fact), "rule": None if d.rule is None else d.rule}
        if d.rule is None or d.rule == "closure":
            out["origin"] = origins.of(d.fact, d.src)
        else:
            out["premises"] = [self.json(p, origins) for p in d.premises]
        if d.axiom:
            out["axiom"] = [self.triple(tr) for tr in d.axiom]
        if d.figures:
            out["figures"] = dict(d.figures)
        return out

    # ---- text ---------------------------------------------------------------------------------
    def name(self, term: str) -> str:
        if t.is_literal(term):
            value = t.value(term)
            return f"{value:g}" if isinstance(value, float) else str(value)
        if t.is_bnode(term):
            return f"({self.expression(term)})"
        return SHORT.get(term) or t.local_name(term)

    def names(self, terms) -> list[str]:
        """Display names of ``terms``, sorted; a local name two terms share is given prefixed
        (pmk:Artifact, sumo:Artifact)."""
        terms = sorted(set(terms), key=t.local_name)
        local = [self.name(x) for x in terms]
        return sorted(t.compact(x[1:-1]) if t.is_iri(x) and local.count(n) > 1 else n for x, n in zip(terms, local))

    def expression(self, node: str, depth: int = 0) -> str:
        """A class expression as Manchester syntax writes it: (hasMaterial value Glass)."""
        v, O = self.view, t.OWL
        if not t.is_bnode(node) or depth > 4:
            return self.name(node) if not t.is_bnode(node) else "..."
        one = lambda p: v.one(node, f"<{O}{p}>")  # noqa: E731
        sub = lambda x: self.expression(x, depth + 1) if t.is_bnode(x) else self.name(x)  # noqa: E731
        prop = one("onProperty")
        if prop:
            for key, word in (("hasValue", "value"), ("someValuesFrom", "some"), ("allValuesFrom", "only")):
                if one(key):
                    return f"{self.name(prop)} {word} {sub(one(key))}"
            for key in ("maxCardinality", "maxQualifiedCardinality", "cardinality", "minCardinality"):
                if one(key):
                    kind = one("onClass")
                    return f"{self.name(prop)} max {t.value(one(key))}" + (f" {sub(kind)}" if kind else "")
        for key, word in (("intersectionOf", " and "), ("unionOf", " or ")):
            if one(key):
                return word.join(sub(m) for m in v.rdf_list(one(key)))
        if one("oneOf"):
            return "{" + ", ".join(self.name(m) for m in v.rdf_list(one("oneOf"))) + "}"
        if one("complementOf"):
            return f"not {sub(one('complementOf'))}"
        if one("inverseOf"):
            return f"inverse {sub(one('inverseOf'))}"
        return node

    def fact(self, fact: Triple) -> str:
        return " ".join(self.name(x) for x in fact)

    def origin_text(self, origin: dict[str, object]) -> str:
        kind = origin.get("kind")
        if kind == "perception":
            parts = [str(origin["message"])]
            if "stamp" in origin:
                parts.append(f"stamp {origin['stamp']}")
            if "sensor" in origin:
                parts.append(f"seen by {origin['sensor']}")
            return "perceived: " + ", ".join(parts)
        if kind == "closure":
            return "held by the closure; pmk names no rule for it"
        where = _short(str(origin["file"])) if "file" in origin else str(origin.get("object", ""))
        if "line" in origin:
            where += f", line {origin['line']}"
        label = {"scene": "scene", "lab": "lab", "ontology": "ontology"}.get(str(kind), str(kind))
        note = f" ({origin['note']})" if origin.get("note") else ""
        return f"{label} {where}{note}"

    def tree(self, d: Derivation, origins: Origins) -> str:
        lines: list[str] = []
        self._tree(d, origins, "", "", lines)
        return "\n".join(lines)

    def _tree(self, d: Derivation, origins: Origins, lead: str, child: str, lines: list[str]) -> None:
        if d.rule is None or d.rule == "closure":
            what = self.fact(d.fact)
            if len(d.axiom) > 1 and any(t.is_bnode(x) for x in d.fact):
                what = f"{what}  [axiom]"
            lines.append(f"{lead}{what}  <- {self.origin_text(origins.of(d.fact, d.src))}")
            return
        note = ""
        figures = dict(d.figures)
        if "eps" in figures and "conditions" in figures:
            note = f", tolerance {figures['eps']:g} m"
        kept = "" if self.view.holds(d.fact) else "  (OWL 2 RL's value; pmk keeps another: one value per single-valued feature)"
        lines.append(f"{lead}{self.fact(d.fact)}  [{d.rule}{note}]{kept}")
        for cond in figures.get("conditions", ()):  # type: ignore[union-attr]
            lines.append(f"{child}  · {cond['text']}")  # type: ignore[index]
        groups = self._grouped(d.premises, origins)
        for k, group in enumerate(groups):
            last = k == len(groups) - 1
            lead_k, child_k = child + ("└─ " if last else "├─ "), child + ("   " if last else "│  ")
            if len(group) == 1:
                self._tree(group[0], origins, lead_k, child_k, lines)
            else:  # a pose's or a size's numbers, from one place: one line
                values = ", ".join(f"{self.name(g.fact[1])} {self.name(g.fact[2])}" for g in group)
                lines.append(f"{lead_k}{self.name(group[0].fact[0])} {values}  <- {self.origin_text(origins.of(group[0].fact, group[0].src))}")

    def _grouped(self, premises: list[Derivation], origins: Origins) -> list[list[Derivation]]:
        out: list[list[Derivation]] = []
        for p in premises:
            leaf = p.rule is None and t.is_literal(p.fact[2])
            if out and leaf and out[-1][-1].rule is None and t.is_literal(out[-1][-1].fact[2]) and out[-1][-1].fact[0] == p.fact[0] \
                    and origins.of(out[-1][-1].fact, out[-1][-1].src) == origins.of(p.fact, p.src):
                out[-1].append(p)
            else:
                out.append([p])
        return out
