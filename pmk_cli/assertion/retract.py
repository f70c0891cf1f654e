"""`pmk retract`: take asserted individuals out, with what was inferred from them, and update
the situation; one transaction."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pmk_cli.assertion.closure import close
from pmk_cli.errors import NotFoundError
from pmk_cli.reasoning.tbox import load_tbox
from pmk_cli.storage import backends
from pmk_cli.storage.protocol import G


@dataclass
class RetractResult:
    retracted: list[str]
    kb: str


def retract(path: str | None, ids: Sequence[str]) -> RetractResult:
    target = backends.kb_path(path)

    def attempt() -> None:
        store = backends.open_write(path)
        try:
            asserted = set(store.sources(G.ASSERTED))
            missing = [i for i in ids if i not in asserted]
            if missing:
                raise NotFoundError(f"not asserted: {', '.join(missing)}",
                                    hint="only individuals asserted by a scene can be retracted; ontology knowledge stays")
            with store.transaction():
                gone = {iri for i in ids for iri in store.lookup(i)}
                store.delete_src(G.ASSERTED, list(ids))
                store.delete_src(G.INFERRED, list(ids))
                store.delete_names(list(ids))
                engine = str((store.meta("reasoning", {}) or {}).get("engine", "incremental"))  # type: ignore[union-attr]
                close(store, load_tbox(store), {}, engine, [], gone)
        finally:
            store.close()

    backends.retrying(attempt)
    return RetractResult(sorted(set(ids)), str(target))
