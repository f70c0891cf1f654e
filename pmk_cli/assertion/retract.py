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
                from pmk_cli.storage.reader import close_names

                nearest = sorted({c for i in missing for c in close_names(i, sorted(asserted))})
                hint = ("only individuals asserted by a scene can be retracted; ontology knowledge stays"
                        + (f"; did you mean {' or '.join(nearest)}?" if nearest else "; `pmk list objects` lists them (from: scene)"))
                raise NotFoundError(f"not asserted: {', '.join(missing)}", hint=hint)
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
