"""Ontology closures kept for the next knowledge base: the metaontology's and each bundled
lab's, shipped with pmk (`ontology/closures/`, written by `python -m pmk_cli.lab.shipped`, and
checked by a test against a fresh owlrl run), and every other one in the user's cache
(`$XDG_CACHE_HOME/pmk`, else `~/.cache/pmk`), keyed by the files' contents and the engine
version. A new knowledge base then costs a file read instead of an owlrl closure (seconds).

A closure is kept with the source triples as they were parsed: the blank nodes of its
restrictions are labelled as in that parse, and a fresh parse would label them anew.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import json
import os
import tempfile
from pathlib import Path

from pmk_cli.reasoning.tbox import TBox

SHIPPED = "closures"  # ontology/closures/<key>.json: the closures that ship (python -m pmk_cli.lab.shipped)
FORMAT = 1


def key_of(shas: list[str], engine_version: str) -> str:
    digest = hashlib.sha256(f"pmk-closure {FORMAT} {engine_version}".encode())
    for sha in sorted(shas):
        digest.update(sha.encode())
    return digest.hexdigest()


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pmk" / "closures"


def load(key: str) -> dict | None:
    """The closure kept under ``key`` (shipped with pmk, or in the user's cache), or None. A
    damaged cache entry is a miss, never an error: the closure is recomputed."""
    for place in (importlib.resources.files("pmk_cli.ontology") / SHIPPED / f"{key}.json", cache_dir() / f"{key}.json"):
        try:
            data = json.loads(place.read_bytes())
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and data.get("key") == key:
            return data
    return None


def save(key: str, data: dict) -> None:
    """Keep a closure for the next knowledge base, if the cache can be written (a read-only
    home only costs the next one its owlrl run)."""
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as out:
            json.dump({**data, "key": key}, out, separators=(",", ":"))
        os.replace(out.name, folder / f"{key}.json")
    except OSError:
        return


def pack(by_sha: dict[str, list[tuple[str, str, str]]], inferred: list[tuple[str, str, str]], tbox: TBox,
         errors: list[str], seconds: float, findings: list[dict[str, object]] | None = None) -> dict:
    out = {"format": FORMAT, "source": {sha: [list(tr) for tr in triples] for sha, triples in by_sha.items()},
           "inferred": [list(tr) for tr in inferred], "tbox": tbox.to_json(), "errors": errors, "seconds": seconds}
    if findings:  # the errors with their rules and nodes (a closure kept without them: from its messages)
        out["findings"] = findings
    return out


