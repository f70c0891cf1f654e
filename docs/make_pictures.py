"""Draw the README's pictures of the case study into docs/pictures/ (needs the show extra):

    python docs/make_pictures.py [FOLDER]      # default: docs/pictures

Each is `pmk show` on a fresh knowledge base of one bundled scene, so the pictures change only
when pmk's answers or drawing do.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PICTURES = ROOT / "docs" / "pictures"
PMK = [sys.executable, "-m", "pmk_cli"]
SHOTS = [  # (scene, picture, pmk show's options)
    ("serve-wineglass", "serve-wineglass-plan.png", ["--plan", "serve", "wineglass01", "--to", "PR5"]),
    ("serve-wineglass", "serve-wineglass-front.png", ["--view", "front"]),
    ("serve-coffee", "serve-coffee-plan.png", ["--plan", "serve", "cup01", "--to", "PR5"]),
]


def main(folder: Path = PICTURES) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        for scene, name, options in SHOTS:
            kb = Path(work) / f"{scene}.kb"
            if not kb.exists():
                subprocess.run([*PMK, "assert", str(ROOT / "scenes" / f"{scene}.yaml"), "--kb", str(kb)], check=True, capture_output=True)
            subprocess.run([*PMK, "show", *options, "--out", str(folder / name), "--kb", str(kb)], check=True, capture_output=True)
            print(folder / name)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else PICTURES)
