"""Where a leaf came from: a scene file and the line of its key, a lab file's line, an ontology
file's line (Turtle or RDF/XML), a perceived pose's message (file, topic and index, stamp).

Nothing extra is written at assert time but a scene individual's ``pmk:assertedIn`` (its file
and entry); lines are found when asked, in the file as it is now, and a line is given only when
it still holds what the knowledge base says: a file edited since it was asserted is said to be.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from pmk_cli.explain.view import View
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import ASSERTED_IN

Triple = tuple[str, str, str]
ORIGIN = t.pmk("origin")
# scene keys of the asserted predicates (scene-format.md)
SCENE_KEYS = {t.TYPE: ("class",), t.pmk("hasPose"): ("pose",), t.pmk("hasSize"): ("size",), t.pmk("mass"): ("mass",),
              t.pmk("filled"): ("filled",), t.pmk("tagId"): ("tag",), ASSERTED_IN: ("id",)}
NODE_KEYS = {**{k: ("pose", "position") for k in ("x", "y", "z")}, **{k: ("pose", "orientation") for k in ("qx", "qy", "qz", "qw")},
             **{k: ("size",) for k in ("dx", "dy", "dz")}}
# lab keys of the compiled predicates that are not their own names in snake_case (lab-format.md)
LAB_KEYS = {t.SUBCLASS: ("parent",), t.TYPE: ("class", "kind"), t.pmk("hasSize"): ("size",), t.pmk("hasPose"): ("pose",),
            t.pmk("hasGraspPart"): ("grasp",), t.pmk("hasPushRegion"): ("push",), t.pmk("hasPlacementRegion"): ("placement", "regions"),
            t.pmk("hasMaterial"): ("material",), t.pmk("mountPose"): ("mount",), t.LABEL: ("label",), f"<{t.RDFS}comment>": ("comment",)}


def snake(name: str) -> str:
    return re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", name).lower()


@dataclass
class Origins:
    view: View
    _docs: dict[str, object] = field(default_factory=dict)
    _texts: dict[str, list[str] | None] = field(default_factory=dict)
    _found: dict[Triple, dict[str, object]] = field(default_factory=dict)

    def of(self, fact: Triple, src: str | None) -> dict[str, object]:
        if fact not in self._found:
            self._found[fact] = self._of(fact, src)
        return self._found[fact]

    def _of(self, fact: Triple, src: str | None) -> dict[str, object]:
        v = self.view
        if fact in v.asserted:
            return self._asserted(fact, v.asserted_src.get(fact, src or ""))
        if fact in v.ontology:
            return self._ontology(fact, src or "")
        return {"kind": "closure", "text": "held by the knowledge base's closure"}

    # ---- scenes and streams ---------------------------------------------------------------
    def _individual(self, src: str) -> str | None:
        found = self.view.store.lookup(src)
        return found[0] if found else None

    def _asserted(self, fact: Triple, src: str) -> dict[str, object]:
        v = self.view
        x = self._individual(src) or fact[0]
        pose = min(v.objects(x, t.pmk("hasPose")), default=None)
        perceived = min(v.objects(pose, ORIGIN), default=None) if pose else None
        if perceived:
            out: dict[str, object] = {"kind": "perception", "message": t.value(perceived)}
            stamp = min(v.objects(pose, t.pmk("stamp")), default=None) if pose else None
            if stamp:
                out["stamp"] = t.number(stamp)
            sensor = min(v.objects(pose, t.pmk("observedBy")), default=None) if pose else None
            if sensor:
                out["sensor"] = t.local_name(sensor)
            return out
        where = min(v.objects(x, ASSERTED_IN), default=None)
        if where is None:
            return {"kind": "scene", "object": src}
        file, _, index = str(t.value(where)).rpartition("#")
        out = {"kind": "scene", "file": file, "object": src}
        keys = self._scene_keys(fact, x)
        line = self._scene_line(file, int(index) if index.isdigit() else -1, t.local_name(x), keys)
        if isinstance(line, str):
            out["note"] = line
        elif line is not None:
            out["line"] = line
            if keys and not self._has_key(file, int(index), keys):
                out["note"] = f"not in the file: {'.'.join(keys)} is not given, so the default"
        return out

    def _scene_keys(self, fact: Triple, x: str) -> tuple[str, ...]:
        s, p, _o = fact
        if s == x:
            return SCENE_KEYS.get(p, ())
        return NODE_KEYS.get(t.local_name(p), ())

    def _doc(self, file: str):
        if file not in self._docs:
            from pmk_cli.lab.document import load

            try:
                self._docs[file] = load(file, Path(file).read_bytes())
            except OSError:
                self._docs[file] = None
        return self._docs[file]

    def _scene_line(self, file: str, index: int, name: str, keys: tuple[str, ...]) -> int | str | None:
        doc = self._doc(file)
        if doc is None:
            return f"{file} cannot be read here: no line"
        objects = doc.data.get("objects") if isinstance(doc.data, dict) else None  # type: ignore[attr-defined]
        if not isinstance(objects, list) or not (0 <= index < len(objects)) or objects[index].get("id") != name:
            return f"{file} has changed since it was asserted: no line"
        if keys and keys[0] == "pose" and "rpy" in (objects[index].get("pose") or {}) and keys[-1] == "orientation":
            keys = ("pose", "rpy")
        return doc.line(("objects", index, *keys)) or doc.line(("objects", index))

    def _has_key(self, file: str, index: int, keys: tuple[str, ...]) -> bool:
        doc = self._doc(file)
        entry = doc.data["objects"][index]  # type: ignore[union-attr,index]
        for k in keys:
            if not isinstance(entry, dict) or (k not in entry and not (k == "orientation" and "rpy" in entry)):
                return False
            entry = entry.get(k, {})
        return True

    # ---- ontologies and labs ----------------------------------------------------------------
    def _source(self, name: str) -> tuple[dict[str, object], Path | None]:
        listing = [dict(k) for k in (self.view.store.meta("ontologies", []) or [])]  # type: ignore[union-attr]
        entry = next((k for k in listing if k.get("name") == name), {"name": name})
        if not entry.get("bundled"):
            return entry, Path(name)
        import importlib.resources

        root = Path(str(importlib.resources.files("pmk_cli.ontology")))
        if entry.get("kind") == "lab":
            found = [p for p in (root / "labs").glob(f"{name}.*") if p.suffix in (".yaml", ".yml", ".json")]
            return entry, found[0] if found else None
        return entry, root / name

    def _ontology(self, fact: Triple, name: str) -> dict[str, object]:
        entry, path = self._source(name)
        kind = "lab" if entry.get("kind") == "lab" else "ontology"
        out: dict[str, object] = {"kind": kind, "file": str(path) if path else name}
        if path is None:
            return out
        if kind == "lab":
            line = self._lab_line(str(path), fact)
        else:
            line = self._text_line(str(path), fact, dict(entry.get("prefixes") or {}))  # type: ignore[arg-type]
        if fact[1] == t.SUBCLASS and t.is_bnode(fact[2]) and self.view.one(fact[2], f"<{t.OWL}hasValue>") is not None:
            out["note"] = "a class default"  # a lab's class values compile to hasValue restrictions (lab-format.md)
        if line:
            out["line"] = line
            if kind == "lab" and t.local_name(fact[1]) in ("qx", "qy", "qz", "qw") and not self._lab_has_orientation(str(path), fact[0]):
                out["note"] = "not in the file: no orientation is given, so the identity"
        elif not path.is_file():
            out["note"] = f"{path} cannot be read here: no line"
        return out

    def _lab_line(self, file: str, fact: Triple) -> int | None:
        doc = self._doc(file)
        if doc is None or not doc.lines:
            return None
        s, p, o = fact
        owner, key = self._lab_subject(s), None
        node = s if t.is_bnode(s) else o if t.is_bnode(o) else None
        if node:  # a class default's restriction: _:<prefix>_<Class>_<prop>_<n>
            names = self._lab_names(doc)
            parts = node[2:].split("_")
            owner = next((part for part in parts if part in names and part[:1].isupper()), owner)
            prop = next((part for part in parts[1:] if part and part[0].islower()), None)
            key = snake(prop) if prop else None
            key = {"has_size": "size", "has_grasp_part": "grasp", "has_push_region": "push", "has_placement_region": "placement",
                   "has_material": "material"}.get(key or "", key)
        elif t.local_name(s).endswith("Size") and t.local_name(p) in ("dx", "dy", "dz"):
            key = "size"
        wanted = (key,) if key else LAB_KEYS.get(p, (snake(t.local_name(p)),))
        paths = [path for path in doc.lines if owner in path]
        for want in wanted:
            hits = sorted((path for path in paths if path[-1] == want), key=len)
            if hits:
                return doc.lines[hits[0]]
        suffixed = [(owner.rsplit(sep, 1)) for sep in ("_",) if owner and sep in owner]
        if not paths and suffixed:  # yumi_pose, tray01_size: the entry's own key
            base, key2 = suffixed[0]
            hits = sorted((path for path in doc.lines if base in path and path[-1] == key2), key=len)
            if hits:
                return doc.lines[hits[0]]
        return doc.lines[min(paths, key=len)] if paths else None

    def _lab_has_orientation(self, file: str, node: str) -> bool:
        doc = self._doc(file)
        base, _, kind = t.local_name(node).rpartition("_")
        return any(base in path and kind in path and path[-1] == "orientation" for path in (doc.lines if doc else ()))

    def _lab_names(self, doc) -> set[str]:
        return {str(part) for path in doc.lines for part in path}

    def _lab_subject(self, s: str) -> str:
        name = t.local_name(s) if not t.is_bnode(s) else s[2:]
        for suffix in ("Size",):  # a class's default size node: WineglassSize -> classes.Wineglass.size
            if name.endswith(suffix) and name[: -len(suffix)][:1].isupper():
                return name[: -len(suffix)]
        return name

    def _text_line(self, file: str, fact: Triple, prefixes: dict[str, str]) -> int | None:
        if file not in self._texts:
            try:
                self._texts[file] = Path(file).read_text(encoding="utf-8", errors="replace").splitlines()
            except OSError:
                self._texts[file] = None
        lines = self._texts[file]
        if not lines:
            return None
        s, p, o = fact
        subject = self._forms(s, prefixes)
        if not subject:  # a blank node's triple: the line of what it says
            return _first(lines, 0, len(lines), self._forms(p, prefixes), self._forms(o, prefixes))
        starts = [k for k, line in enumerate(lines) if _starts(line, subject)]
        for k in starts:
            end = next((j for j in range(k + 1, len(lines)) if _starts(lines[j], None)), len(lines))
            if t.is_bnode(o):  # an axiom with a class expression: the line that writes the expression
                groups = self._restriction_forms(o, prefixes)
                hit = next((j + 1 for j in range(k, end) if all(any(f in f" {lines[j]} " for f in g) for g in groups)), None)
                hit = hit or _first(lines, k, end, groups[0] if groups else [], [])
            else:
                hit = _first(lines, k, end, self._forms(p, prefixes), self._forms(o, prefixes))
            if hit:
                return hit
        return starts[0] + 1 if starts else None

    def _forms(self, term: str, prefixes: dict[str, str]) -> list[str]:
        if t.is_bnode(term):
            return []
        if t.is_literal(term):
            return [t.lexical(term)]
        iri = t.iri_value(term)
        out = [f"<{iri}>"]
        out += [f"{p}:{iri[len(ns):]}" for p, ns in {**t.PREFIXES, **prefixes}.items() if iri.startswith(ns) and iri != ns]
        if term == t.TYPE:
            out.append(" a ")
        local = t.local_name(term)
        out += [f'"#{local}"', f'#{local}"', f' rdf:resource="{iri}"', f'rdf:about="{iri}"', f"<{local}", f":{local}"]
        return out

    def _restriction_forms(self, node: str, prefixes: dict[str, str]) -> list[list[str]]:
        """Groups of words a line that writes the class expression ``node`` holds: one of each."""
        out: list[list[str]] = []
        for _s, p, o in self.view.structure(node):
            if not t.is_bnode(o) and p != t.TYPE and p not in (f"<{t.RDF}rest>",):
                forms = self._forms(o, prefixes)
                if t.is_literal(o):
                    forms += [t.lexical(o).rstrip("0").rstrip(".")] if "." in t.lexical(o) else []
                out.append(forms)
        return out[:2]


def _starts(line: str, forms: list[str] | None) -> bool:
    """A line that starts a subject's description (Turtle) or element (RDF/XML)."""
    stripped = line.lstrip()
    if forms is None:
        return bool(stripped) and line[:1] not in (" ", "\t", "#", "@", "]", ")") or 'rdf:about="' in line or "rdf:ID=" in line
    if line[:1] in (" ", "\t") and "rdf:about" not in line and "rdf:ID" not in line:
        return False
    return any(stripped.startswith(f) or f'rdf:about="{f.strip("<>")}"' in line or f"rdf:about={f}" in line
               or (f.startswith('"#') and f"rdf:about={f}" in line) for f in forms)


def _first(lines: list[str], start: int, end: int, predicate: list[str], obj: list[str]) -> int | None:
    for k in range(start, end):
        line = f" {lines[k]} "
        if any(f in line for f in predicate) and (not obj or any(f in line for f in obj)):
            return k + 1
    return None

