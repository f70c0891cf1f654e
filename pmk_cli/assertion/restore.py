"""`pmk kb import`: a `pmk kb export` backup into a new knowledge base, its situation recomputed
from the boxes (the export does not carry it). A new knowledge base, so a restore never
half-overwrites one."""

from __future__ import annotations

from pmk_cli.errors import UsageError
from pmk_cli.reasoning.tbox import load_tbox
from pmk_cli.results import Result, Table
from pmk_cli.situation.stored import store_situation
from pmk_cli.storage import backends
from pmk_cli.storage import terms as t
from pmk_cli.storage.backup import read_backup
from pmk_cli.storage.protocol import G

ONTOLOGY_SRC = "#ontology"


def import_kb(path: str | None, source: str, parents: bool = False) -> Result:
    """Restore an export into a new knowledge base at ``path`` (which must not exist)."""
    target = backends.kb_path(path)
    if backends.exists(path):
        raise UsageError(f"{target} already exists: import writes a new knowledge base", hint="choose another --kb, or move the old one away")
    backends.prepare_new(target, parents)
    backup = read_backup(source)
    rows = backup.rows
    with backends.create(path) as store:
        with store.transaction():
            for key, value in backup.meta.items():
                store.set_meta(key, value)
            store.insert(rows)
            srcs = sorted({src for g, _s, _p, _o, src in rows if g == G.ASSERTED and src})
            store.add_names([(src, iri, src) for src in srcs for iri in {s for g, s, _p, _o, x in rows if x == src and g == G.ASSERTED
                                                                          and t.local_name(s) == src}])
            tb = load_tbox(store)
            classes = set(tb.classes)  # the ontology's individuals are named, as an init names them
            store.add_names({(t.local_name(s), s, ONTOLOGY_SRC) for g, s, p, _o, _x in rows
                             if g in (G.ONTOLOGY, G.CLOSURE) and p == t.TYPE and t.is_iri(s) and s not in classes})
            store.add_episodes(backup.episodes)
            store_situation(store, tb)
        count = store.count()
    return Result({"kb": str(target), "triples": count, "asserted": len(srcs)},
                  [Table(["kb", "triples", "asserted individuals"], [[str(target), count, len(srcs)]])])
