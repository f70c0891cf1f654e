"""`pmk kb check`, `pmk kb export`, `pmk kb import`: verify a knowledge base, back it up as
N-Quads (or TriG), restore it.

The export is plain N-Quads that any RDF tool reads. Each scene individual's triples are in a
graph of their own (``.../graph/asserted/can01``) so that restoring knows what belongs to which
assertion (a re-assert replaces it); the situation is not exported but recomputed from the
boxes on import; the KB's bookkeeping (ontology list, compiled TBox) travels in a ``meta``
graph as JSON literals. Import writes a new file, so a restore never half-overwrites a KB.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

from pmk_cli.core import terms as t
from pmk_cli.core.errors import InputError, KBError, Problem, UsageError
from pmk_cli.core.results import Result, Table
from pmk_cli.core.store import GRAPH_IRI, SITUATION_SRC, G, Store, kb_path

BASE = "https://w3id.org/pmk/graph/"
META_GRAPH, META_NODE = f"<{BASE}meta>", "<urn:pmk:meta>"
EXPORTED = (G.ONTOLOGY, G.CLOSURE, G.ASSERTED, G.INFERRED)  # SITUATION is recomputed; TEMPORAL below
META_KEYS = ("ontologies", "tbox", "single_valued", "ontology_errors", "ontology_seconds")


def _graph_iri(g: int, src: str) -> str:
    base = GRAPH_IRI[G(g)]
    return f"<{base}/{_escape(src)}>" if src and G(g) in (G.ASSERTED, G.INFERRED) else f"<{base}>"


def _escape(src: str) -> str:
    return "".join(c if c.isalnum() or c in "-._~" else f"%{ord(c):02X}" for c in src)


def _unescape(text: str) -> str:
    import urllib.parse

    return urllib.parse.unquote(text)


def export_lines(store: Store):
    for key in META_KEYS:
        value = store.meta(key)
        if value is not None:
            yield f"{META_NODE} <urn:pmk:{key}> {t.string(json.dumps(value, sort_keys=True))} {META_GRAPH} .\n"
    # (rows of the situation's entailments, which schema 1 kept as quads, are recomputed on import)
    for g, s, p, o, src in store.conn.execute("SELECT g, s, p, o, src FROM quads WHERE g IN (?, ?, ?, ?) AND src != ? "
                                               "ORDER BY g, src, s, p, o", [*(int(g) for g in EXPORTED), SITUATION_SRC]):
        yield f"{s} {p} {o} {_graph_iri(g, src)} .\n"
    for s, p, o in store.episode_triples():
        yield f"{s} {p} {o} <{GRAPH_IRI[G.TEMPORAL]}> .\n"


def export_kb(path: str | None, out: str | None, fmt: str = "nquads") -> Result:
    if fmt not in ("nquads", "trig"):
        raise UsageError(f"unknown format '{fmt}'; choose nquads or trig")
    store = Store.open_read(kb_path(path), any_schema=True)  # an old KB can be exported, then imported
    try:
        text = "".join(export_lines(store))
    finally:
        store.close()
    if fmt == "trig":
        import warnings

        import rdflib

        with warnings.catch_warnings():  # rdflib's own deprecations, inside its TriG writer
            warnings.simplefilter("ignore", DeprecationWarning)
            dataset = rdflib.Dataset()
            dataset.parse(data=text, format="nquads")
            text = dataset.serialize(format="trig")
    lines = text.count("\n")
    if out and out != "-":
        target = Path(out)
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(target)  # a half-written backup never takes the place of a good one
        return Result({"kb": str(kb_path(path)), "file": str(target), "lines": lines},
                      [Table(["kb", "exported to", "lines"], [[str(kb_path(path)), str(target), lines]])])
    return Result({"kb": str(kb_path(path)), "lines": lines}, [], text=text)


def _parse_line(line: str, number: int, name: str) -> tuple[str, str, str, str]:
    from pmk_cli.core.terms import split_nquad

    try:
        return split_nquad(line)
    except ValueError as exc:
        raise InputError([Problem(name, f"line {number}", "", f"not an N-Quads line pmk exported: {exc}")],
                         hint="import restores files written by `pmk kb export` (N-Quads)") from None


def import_kb(path: str | None, source: str) -> Result:
    """Restore an export into a new knowledge base at ``path`` (which must not exist)."""
    from pmk_cli.core.individuals import KBContext
    from pmk_cli.core.kb import load_tbox
    from pmk_cli.core.situation import store_situation

    target = kb_path(path)
    if target.exists():
        raise UsageError(f"{target} already exists: import writes a new knowledge base", hint="choose another --kb, or move the old one away")
    try:
        text = Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError([Problem(source, "", "", f"cannot read it ({exc})")]) from None
    by_iri = {f"<{GRAPH_IRI[g]}>": g for g in G}
    meta: dict[str, object] = {}
    rows, episodes = [], {}
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        s, p, o, graph = _parse_line(line, number, source)
        if graph == META_GRAPH:
            meta[p[len("<urn:pmk:"):-1]] = json.loads(str(t.value(o)))
            continue
        if graph in by_iri:
            g, src = by_iri[graph], ""
        else:
            base, _, tail = graph[1:-1].rpartition("/")
            if f"<{base}>" not in by_iri:
                raise InputError([Problem(source, f"line {number}", "", f"graph {graph} is not one pmk exports")])
            g, src = by_iri[f"<{base}>"], _unescape(tail)
        if g == G.TEMPORAL:
            episodes.setdefault(s, {})[p] = o
        elif g in EXPORTED:
            rows.append((int(g), s, p, o, src))
    missing = [k for k in ("ontologies", "tbox", "single_valued") if k not in meta]
    if missing:
        raise InputError([Problem(source, "", "", f"no {', '.join(missing)} in its meta graph: not a pmk export")])
    with Store.create(target) as store:
        with store.transaction():
            for key, value in meta.items():
                store.set_meta(key, value)
            store.insert(rows)
            srcs = sorted({src for g, _s, _p, _o, src in rows if g == G.ASSERTED and src})
            store.add_names([(src, iri, src) for src in srcs for iri in {s for g, s, _p, _o, x in rows if x == src and g == G.ASSERTED
                                                                          and t.local_name(s) == src}])
            classes = set(load_tbox(store).classes)  # the ontology's individuals are named, as kb.init names them
            store.add_names({(t.local_name(s), s, "#ontology") for g, s, p, _o, _x in rows
                             if g in (G.ONTOLOGY, G.CLOSURE) and p == t.TYPE and t.is_iri(s) and s not in classes})
            _restore_episodes(store, episodes)
            store_situation(store, load_tbox(store), KBContext(store, set()))
        count = store.count()
    return Result({"kb": str(target), "triples": count, "asserted": len(srcs)},
                  [Table(["kb", "triples", "asserted individuals"], [[str(target), count, len(srcs)]])])


def _restore_episodes(store: Store, episodes: dict[str, dict[str, str]]) -> None:
    def num(v: str | None) -> float | None:
        return None if v is None else t.number(v)

    ordered = sorted(episodes.items(), key=lambda kv: int(kv[0].rsplit("-", 1)[-1].rstrip(">")) if kv[0].rsplit("-", 1)[-1].rstrip(">").isdigit() else 0)
    for _node, e in ordered:
        store.conn.execute('INSERT INTO episodes (s, p, o, start, "end") VALUES (?, ?, ?, ?, ?)',
                           (e[t.pmk("episodeSubject")], e[t.pmk("episodeRelation")], e[t.pmk("episodeObject")],
                            num(e.get(t.pmk("start"))), num(e.get(t.pmk("end")))))


def check_kb(path: str | None) -> Result:
    """Open, count, and verify: SQLite's integrity check, the schema, that every asserted
    individual has a type, a pose with x, y, z and a name, and that the packed situation
    decodes with in-range indexes. Answer False (exit 1) when something is wrong."""
    target = kb_path(path)
    store = Store.open_read(target)
    problems: list[str] = []
    try:
        try:
            integrity = store.conn.execute("PRAGMA integrity_check").fetchone()[0]
        except sqlite3.DatabaseError as exc:
            raise KBError(f"{target} is damaged: {exc}", hint="restore it from a `pmk kb export` backup") from None
        if integrity != "ok":
            problems.append(f"SQLite integrity check: {integrity}")
        counts = {g.name.lower(): store.count(g) for g in G}
        asserted = store.sources(G.ASSERTED)
        for src in asserted:
            iris = store.lookup(src)
            if not iris:
                problems.append(f"{src}: asserted but has no name entry")
                continue
            rows = store.rows_for_subjects(iris)
            if not any(p == t.TYPE for _g, _s, p, _o in rows):
                problems.append(f"{src}: no type")
            poses = [o for _g, _s, p, o in rows if p == t.pmk("hasPose")]
            if poses:
                keys = {p for _g, _s, p, _o in store.rows_for_subjects(poses)}
                if not {t.pmk("x"), t.pmk("y"), t.pmk("z")} <= keys:
                    problems.append(f"{src}: its pose lacks x, y or z")
        for g in (G.SITUATION, G.INFERRED):
            terms, flat = store.situation_ids(g)
            if flat and max(flat) >= len(terms):
                problems.append(f"the packed {g.name.lower()} part refers to term {max(flat)} of {len(terms)}")
            if len(flat) % 3:
                problems.append(f"the packed {g.name.lower()} part is truncated")
    finally:
        store.close()
    data = {"kb": str(target), "ok": not problems, "problems": problems, "asserted": len(asserted), "triples": counts}
    rows_ = [["graph " + k, v] for k, v in counts.items()] + [["asserted individuals", len(asserted)]]
    rows_ += [["problem", p] for p in problems] or [["problems", "none"]]
    return Result(data, [Table(["check", "value"], rows_, title=f"check of {target}")], answer=not problems)
