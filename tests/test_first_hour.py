"""Issue 17, the first hour of a new user: the version, short help, help text that keeps its
brackets, shell completion, CSV/TSV, names found in any case or suggested, `pmk list`."""

import csv
import io
import os
import subprocess

import pytest

from conftest import PMK


def pmk(*args: str, cwd=None, env=None, input: str | None = None) -> subprocess.CompletedProcess:
    """The installed command itself: what a user runs (the help escaping happens in main())."""
    return subprocess.run([PMK, *args], capture_output=True,
                          text=True, cwd=cwd, env={**os.environ, "COLUMNS": "200", **(env or {})}, input=input, timeout=120)


def test_version_and_short_help():
    import pmk_cli

    done = pmk("--version")
    assert done.returncode == 0 and done.stdout == f"pmk {pmk_cli.__version__}\n"
    short, long = pmk("-h"), pmk("--help")
    assert short.returncode == 0 and short.stdout == long.stdout
    assert "Exit codes:" in long.stdout and "PMK_KB" in long.stdout and "PMK_LOCK_TIMEOUT" in long.stdout
    assert pmk("query", "spatial", "-h").returncode == 0


def test_help_keeps_square_brackets():
    """rich reads [...] as markup; every help text is escaped once in main()."""
    out = pmk("query", "spatial", "--help").stdout
    assert "[default: ./pmk.kb]" in out.replace("\n", " ").replace("│", " ").replace("  ", " ") or "./pmk.kb]" in out
    assert "[default: 0.01]" in out
    assert 'pmk-cli[fd]' in pmk("plan", "--help").stdout


def test_every_command_has_an_example():
    import typer.main

    from pmk_cli.cli import app

    def walk(cmd, path):
        subs = getattr(cmd, "commands", None)
        if subs:
            for name, sub in subs.items():
                yield from walk(sub, [*path, name])
        else:
            yield path, cmd

    missing = [" ".join(p) for p, cmd in walk(typer.main.get_command(app), []) if "Example:" not in (cmd.help or "")]
    assert not missing


def test_shell_completion_scripts_and_names(kb, scene_file):
    for shell in ("bash", "zsh", "fish"):
        done = pmk("--show-completion", shell, env={"_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION": "1"})
        assert done.returncode == 0 and "_PMK_COMPLETE" in done.stdout, (shell, done.stderr)
    assert pmk("assert", scene_file("serve-wineglass"), "--kb", str(kb)).returncode == 0
    env = {"_PMK_COMPLETE": "complete_bash", "COMP_WORDS": "pmk plan serve wineglass01 --to P", "COMP_CWORD": "5", "PMK_KB": str(kb)}
    assert pmk(env=env).stdout.split() == ["PR1", "PR2", "PR3", "PR4", "PR5", "PR6"]
    env = {"_PMK_COMPLETE": "complete_bash", "COMP_WORDS": "pmk feasible wi", "COMP_CWORD": "2", "PMK_KB": str(kb)}
    assert pmk(env=env).stdout.split() == ["wineglass01"]


def test_csv_and_tsv(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    rows = list(csv.reader(io.StringIO(run("query", "spatial", "--relation", "inside", "--csv").stdout)))
    assert rows == [["subject", "relation", "object"], ["wineglass01", "inside", "box01"]]
    tsv = run("feasible", "can01", "--tsv").stdout.splitlines()
    assert tsv[0].split("\t") == ["action", "feasible", "arms", "reasons", "figures"] and tsv[2].startswith("push\tyes\t")
    both = run("reach", "can01", "--json", "--csv")
    assert both.exit_code == 2 and "one output format" in both.stderr


@pytest.mark.parametrize(("args", "hint"), [
    (["plan", "serve", "wineglas01", "--to", "PR5"], "did you mean wineglass01?"),
    (["reach", "--arm", "yumi_left", "--placement"], "did you mean yumi_left_arm?"),
    (["query", "perception", "--without", "fixdCam"], "did you mean fixedCam?"),
    (["plan", "sreve", "wineglass01", "--to", "PR5"], "did you mean Serve?"),
    (["feasible", "can01", "--robot", "yumu"], "did you mean yumi?"),
    (["query", "task", "serveWin"], "did you mean serveWine"),
    (["plan", "serve", "wineglass01", "--to", "PR55"], "did you mean PR5?"),
])
def test_a_close_miss_is_suggested(run, scene_file, args, hint):
    run("assert", scene_file("serve-wineglass"))
    done = run(*args)
    assert done.exit_code == 2 and hint in done.stderr, done.stderr
    assert "pmk list" in done.stderr


def test_another_letter_case_is_taken(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    lower, mixed = (run.json("plan", "serve", obj, "--to", to) for obj, to in (("wineglass01", "pr5"), ("WineGlass01", "PR5")))
    assert lower["plan"] == mixed["plan"] and lower["object"] == "wineglass01" and len(lower["plan"]) == 5
    assert run.json("reach", "--arm", "YUMI_LEFT_ARM", "--placement")["arm"] == "yumi_left_arm"
    without = run.json("query", "perception", "--object", "wineglass01", "--without", "fixedcam")
    assert "fixedCam" not in [s["sensor"] for s in without["sensors"]]


def test_list_every_kind(run, scene_file):
    run("assert", scene_file("serve-wineglass"))
    objects = {o["id"]: o for o in run.json("list", "objects")}
    assert {"can01", "wineglass01", "box01", "mainTable"} <= set(objects)
    assert objects["can01"]["from"] == "scene" and objects["can01"]["class"] == "Can"
    assert [r["id"] for r in run.json("list", "regions")] == ["PR1", "PR2", "PR3", "PR4", "PR5", "PR6"]
    assert [a["id"] for a in run.json("list", "arms")] == ["yumi_left_arm", "yumi_right_arm"]
    assert [r["id"] for r in run.json("list", "robots")] == ["yumi"]
    assert {"fixedCam", "attachedCam"} <= {s["id"] for s in run.json("list", "sensors")}
    assert {"serveWine", "serveCan"} <= {s["id"] for s in run.json("list", "tasks")}
    assert run("list", "regions").stdout.splitlines()[0].split()[:2] == ["id", "class"]
    assert run("list", "cups").exit_code == 2


def test_list_follows_the_ontology(run, scene_file, tmp_path):
    """A robot described in a file is listed (and suggested) with no code change."""
    from conftest import PREFIXES

    extra = tmp_path / "extra.ttl"
    extra.write_text(PREFIXES + "ioc:tiago2 a pmk:Robot ; pmk:hasArm ioc:tiago2_arm .\nioc:tiago2_arm a pmk:Arm ; pmk:armOf ioc:tiago2 .\n")
    run("assert", scene_file("serve-wineglass"), "--ontology", str(extra))
    assert "tiago2" in [r["id"] for r in run.json("list", "robots")]
    assert "did you mean tiago2?" in run("reach", "can01", "--robot", "tiago").stderr
