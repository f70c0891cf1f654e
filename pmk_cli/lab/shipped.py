"""Write the closures that ship with pmk (ontology/closures/): the metaontology alone (every new
knowledge base) and with each bundled lab (the case study's first assert), computed by owlrl,
the reference; and each bundled lab compiled (lab-<digest>.json). Run after changing ontology/pmk.ttl or a bundled lab:

    python -m pmk_cli.lab.shipped

tests/test_closure_cache.py recomputes them and compares.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from pmk_cli.lab.files import bundled_lab, bundled_labs, compiled, compiled_name, source
from pmk_cli.reasoning import cache
from pmk_cli.reasoning import ontology as onto


def shipped_sets() -> list[list[onto.Source]]:
    meta = onto.bundled_sources()
    return [meta] + [meta + [bundled_lab(name)] for name in bundled_labs()]


def main() -> int:
    folder = Path(__file__).resolve().parents[2] / "ontology" / cache.SHIPPED
    folder.mkdir(exist_ok=True)
    for old in folder.glob("*.json"):
        old.unlink()
    for name in bundled_labs():  # compiled now, from the YAML (bundled_lab would read the old compiled form)
        lab = bundled_lab(name)
        fresh = source(name, lab.data, bundled=True)
        (folder / compiled_name(lab.data)).write_text(compiled(fresh))
        print(f"{name}: {len(fresh.triples or ())} compiled triples -> {compiled_name(lab.data)[:16]}.json")
    for sources in shipped_sets():
        closure = onto.materialise(onto.parse_all(sources), engine="owlrl")
        key = cache.key_of([s.sha256 for s in sources], onto.ENGINE_VERSION)
        data = cache.pack({s.sha256: closure.source[s.name] for s in sources}, closure.inferred, closure.tbox,
                          closure.errors, closure.seconds)
        (folder / f"{key}.json").write_text(json.dumps({**data, "key": key}, separators=(",", ":"), sort_keys=True) + "\n")
        print(f"{' + '.join(s.name for s in sources)}: {len(closure.inferred)} entailed triples -> {key[:12]}.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
