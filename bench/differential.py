"""The differential tests' longer run: pmk's OWL 2 RL engine and knowledge base against rdflib +
owlrl on many more random ontologies, ABoxes and assert / move / re-class / retract sequences
than the suite draws (tests/test_differential*.py). Prints how many were compared and how long
it took; a disagreement fails with hypothesis's example, to be pinned as a test.

    python bench/differential.py              # 3,000 engine examples x 2 generators, 10 KB sequences per ontology
    python bench/differential.py --engine 500 --kb 3
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", type=int, default=3000, help="examples per engine-level generator")
    parser.add_argument("--kb", type=int, default=10, help="random sequences per KB-level ontology")
    args = parser.parse_args()
    env = dict(os.environ, PMK_DIFF_EXAMPLES=str(args.engine), PMK_DIFF_KB_EXAMPLES=str(args.kb))
    start = time.perf_counter()
    code = subprocess.call([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                            "tests/test_differential.py", "tests/test_differential_kb.py"], cwd=ROOT, env=env)
    print(f"differential: {2 * args.engine} engine examples, {3 * args.kb} KB sequences: "
          f"{'all equal to owlrl' if code == 0 else 'DISAGREEMENT (see above)'} in {time.perf_counter() - start:.0f} s")
    return code


if __name__ == "__main__":
    sys.exit(main())
