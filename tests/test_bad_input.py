"""Bad input on the command line: one line naming what was wrong and what would be valid, exit
status 2, never a traceback (the inputs a new user tried, issue "product reliability")."""

import contextlib
import io

import pytest
from helpers import SCENES

from delta_bt.cli import main

ROOT = SCENES.parents[1]
TREE = str(ROOT / "trees" / "tight_shelf.yaml")
SHELF = str(SCENES / "tight_shelf.yaml")


def _run(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own exit, after its one line
            code = exc.code
    return code, err.getvalue()


CASES = {
    "negative seed (run)": (["run", TREE, "--seed", "-1"], "argument --seed: expected a whole number >= 0, got -1"),
    "negative seed (compile)": (["compile", "Pick up the beaker.", "--scene", SHELF, "--seed", "-1"],
                                "argument --seed"),
    "negative seed (scene show)": (["scene", "show", SHELF, "--seed", "-1"], "argument --seed"),
    "a seed that is not a number": (["run", TREE, "--seed", "None"], "got 'None'"),
    "a log onto a folder": (["run", TREE, "--log", "{tmp}"], "is a folder; give a file name in it"),
    "a log under a file": (["run", TREE, "--log", "{tmp}/file.txt/run.jsonl"], "cannot create the folder"),
    "a database that is a folder": (["demo", "parse", "{tmp}", "--skill", "pick", "--db", "{tmp}"], "is a folder"),
    "an instruction of 10 000 characters": (["compile", "pour " * 2000, "--scene", SHELF], "at most 1000"),
    "a viewer option without --viz": (["run", TREE, "--port", "9000"], "argument --port: --port belongs to the live"),
    "a negative linger": (["run", TREE, "--viz", "--linger", "-3"], "argument --linger"),
    "a port past 65535": (["run", TREE, "--viz", "--port", "70000"], "expected a TCP port"),
    "an empty tree file": (["run", "{tmp}/empty.yaml"], "the file is empty; a tree file is what `delta-bt compile"),
    "a tree file that is not YAML": (["run", "{tmp}/broken.yaml"], "invalid YAML"),
    "no retries": (["compile", "Pick up the beaker.", "--scene", SHELF, "--retries", "0"], "a whole number >= 1"),
    "no trials": (["eval", "--trials", "0"], "argument --trials"),
    "an unknown command": (["fly"], "invalid choice: 'fly'"),
}


@pytest.mark.parametrize("argv, expected", CASES.values(), ids=CASES.keys())
def test_bad_input_is_one_line_and_exit_2(tmp_path, argv, expected):
    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "broken.yaml").write_text("scene: [1\n")
    (tmp_path / "file.txt").write_text("a file, not a folder")
    code, err = _run([a.replace("{tmp}", str(tmp_path)) for a in argv])
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1, err
    assert expected in lines[0] and "Traceback" not in err and len(lines[0]) < 400


def test_an_unexpected_error_is_one_line_and_a_crash_report(monkeypatch, tmp_path):
    from delta_bt import cli
    from delta_bt.user_data import ENVIRONMENT

    monkeypatch.setenv(ENVIRONMENT, str(tmp_path))

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(cli, "_scene_show", broken)
    import sys

    monkeypatch.setattr(sys, "tracebacklimit", 0, raising=False)  # as the pddl parser leaves it after an error
    code, err = _run(["scene", "show", SHELF])
    assert code == 3 and len(err.strip().splitlines()) == 1
    assert "internal error: ZeroDivisionError: a bug" in err
    report = next((tmp_path / "crashes").glob("crash-*.txt"))
    assert str(report) in err and "Traceback" in report.read_text() and "ZeroDivisionError" in report.read_text()


def test_the_unknown_object_suggestion_is_a_command_that_parses(tmp_path):
    shipped = ROOT / "trees" / "tight_shelf.yaml"
    tree = tmp_path / "tree.yaml"  # no entry of the tight shelf can be a mug
    tree.write_text(shipped.read_text().replace("beaker", "mug").replace("seed: 0", "seed: null"))
    code, err = _run(["run", str(tree)])
    assert code == 2 and "--seed None" not in err
    suggested = err[err.index("delta-bt compile"):].strip()
    import shlex

    argv = shlex.split(suggested)[1:]
    from delta_bt.cli import build_parser

    args = build_parser().parse_args(argv)  # it parses: a command the user can run
    assert args.command == "compile"


def test_version_and_python_dash_m():
    import subprocess
    import sys

    from delta_bt import __version__

    out = subprocess.run([sys.executable, "-m", "delta_bt", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"delta-bt {__version__}"
    text = (ROOT / "pyproject.toml").read_text()
    assert f'version = "{__version__}"' in text
