"""The README runs as written (issue 17): its first command (the part after `pip install .`,
which CI has done) and its tour, line by line, from a copy of the repository, each line
exiting 0 as the README says. A file the tour names and the repository lacks fails here."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
BIN = Path(sys.executable).parent  # the environment pmk is installed in: `pmk` on the PATH


def blocks(after: str = "") -> list[str]:
    text = README[README.index(after):] if after else README
    return re.findall(r"```sh\n(.*?)```", text, re.S)


def lines(block: str) -> list[str]:
    return [line for line in block.splitlines() if line.strip() and not line.lstrip().startswith("#")]


@pytest.fixture
def repo(tmp_path) -> Path:
    copy = tmp_path / "repo"
    shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns(".git", ".venv", "*.kb", "*.kb.*", "__pycache__", "*.egg-info", "build"))
    return copy


def shell(line: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PMK_KB", "PMK_LAB")}  # as on a fresh machine
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run(["bash", "-o", "pipefail", "-c", line], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def test_the_first_command(repo):
    first = lines(blocks()[0])[0]
    assert first.startswith("pip install . && ")
    done = shell(first.removeprefix("pip install . && "), repo)
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in done.stdout.splitlines()]
    assert ["wineglass01", "inside", "box01"] in rows and any(r[:2] == ["1", "pick"] for r in rows)


def test_the_tour_line_by_line(repo):
    tour = lines(blocks("## A short tour")[0])
    assert len(tour) >= 20
    for line in tour:
        done = shell(line, repo)
        assert done.returncode == 0, f"{line}\n{done.stderr}"
        assert "Traceback" not in done.stderr and "bug in pmk" not in done.stderr, line
    # what the comments promise
    assert (repo / "backup.nq").stat().st_size > 0 and (repo / "domain.pddl").read_text().startswith("(define (domain")
    mug = shell("pmk feasible mug01 --json", repo)
    assert '"feasible": true' in mug.stdout
    assert shell("pmk list objects --json", repo).stdout.count('"mug02"') == 0  # retracted


def test_your_own_lab_line_by_line(repo):
    """The README's lab section: a KB of the shelf lab alone (no YuMi), and its lab written back."""
    for line in lines(blocks("## Your own lab")[0]):
        done = shell(line, repo)
        assert done.returncode == 0, f"{line}\n{done.stderr}"
        assert "Traceback" not in done.stderr, line
    robots = shell("pmk list robots --kb shelf.kb", repo).stdout
    assert "panda" in robots and "yumi" not in robots


def test_goals_line_by_line(repo):
    """The README's goals section, on the example tidy lab."""
    for line in lines(blocks("## Goals")[0]):
        done = shell(line, repo)
        assert done.returncode == 0, f"{line}\n{done.stderr}"
        assert "Traceback" not in done.stderr, line
    assert "(:goal (and (at mug1" in (repo / "goal.pddl").read_text()


def test_every_file_the_readme_names_is_there():
    named = set(re.findall(r"(?<![\w/.-])((?:examples|scenes|docs|bench|tests)/[\w./-]+\.\w+)", README))
    missing = sorted(n for n in named if not (ROOT / n).exists())
    assert not missing


def test_the_docs_cover_what_users_need():
    """The contracts users get, in the project's own words: every relation, every exit code,
    every scene key, every environment variable pmk reads."""
    docs = ROOT / "docs"
    relations = (docs / "relations.md").read_text()
    for name in ("on", "inside", "left", "right", "above", "below", "behind", "in_front_of", "contains"):
        assert f"`{name}(A, B)`" in relations
    cli = (docs / "cli.md").read_text()
    for code in ("| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 130 |"):
        assert code in cli
    scene = (docs / "scene-format.md").read_text()
    for key in ("pmk:", "scene:", "frame:", "stamp:", "objects:", "id:", "class:", "position:", "orientation:", "rpy:", "size:",
                "mass:", "filled:", "tag:"):
        assert key in scene
    import pmk_cli

    read = {name for path in Path(pmk_cli.__file__).parent.rglob("*.py") for name in re.findall(r"\"(PMK_[A-Z_]+)\"", path.read_text())}
    assert {"PMK_KB", "PMK_LOCK_TIMEOUT"} <= read
    assert not sorted(v for v in read if v not in cli)


def test_errors_point_at_the_docs(run, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("pmk: 1\nobjects:\n  - id: x\n    class: Cup\n    pose: {positon: [0, 0, 0]}\n")
    done = run("assert", str(bad))
    assert done.exit_code == 2 and "docs/scene-format.md" in done.stderr
    assert (ROOT / "docs" / "scene-format.md").exists()
