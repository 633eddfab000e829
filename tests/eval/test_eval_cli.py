"""``delta-bt eval``: a small real campaign through the whole pipeline, and bad input."""

import contextlib
import io

import pytest
from helpers import SCENES

from delta_bt.cli import main
from delta_bt.eval.campaign import RESULTS, read_rows
from delta_bt.eval.outcome import CATEGORIES
from delta_bt.world.scene import load_scene


@pytest.fixture(scope="module")
def small_eval(tmp_path_factory):
    """Two real tight-shelf trials of ours on two workers (plan, compile, run, task check)."""
    out = tmp_path_factory.mktemp("eval")
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["eval", "--task", "tight_shelf", "--trials", "2", "--workers", "2", "--out", str(out)])
    return code, out, stdout.getvalue(), stderr.getvalue()


def test_a_small_eval_produces_the_table_and_the_chart(small_eval):
    code, out, stdout, stderr = small_eval
    assert code == 0, stderr
    rows = read_rows(out / RESULTS)
    assert [(r["task"], r["method"], r["ablation"], r["trial"], r["seed"]) for r in rows] == [
        ("tight_shelf", "ours", "none", "0", "0"), ("tight_shelf", "ours", "none", "1", "1")]
    for row in rows:
        assert row["instruction"] == load_scene(SCENES / "tight_shelf.yaml", int(row["seed"])).instruction()
        if row["success"] == "True":
            assert row["failure_category"] == ""
        else:  # the task failed in the simulator: recorded with its category, node and reason
            assert row["failure_category"] in CATEGORIES and row["failure_node"] and row["failure_reason"]
        assert int(row["vlm_iterations"]) >= 1 and float(row["total_s"]) >= float(row["plan_s"]) > 0
    successes = sum(r["success"] == "True" for r in rows)
    table = (out / "results.md").read_text()
    assert "| Method | Depth | 6D pose | Collision checking | Plan refinement | Plan search | Task 1: tight shelf |" \
        in table
    assert f"| **Ours** | ✓ | ✓ | ✓ | ✓ | ✓ | {50 * successes} % ({successes}/2) | 100/80/70 |" in table
    assert table.split("\n", 2)[2] == stdout.split("wrote ")[0]  # the table is printed too
    png = (out / "results.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    from matplotlib.image import imread

    assert imread(out / "results.png").shape[0] > 200
    assert "eval [" in stderr and "2/2 trials" in stderr  # the progress bar
    assert (out / "commands.txt").read_text().startswith("delta-bt eval --task tight_shelf --method ours")


def test_the_report_and_the_readme_section_are_rewritten_from_the_results(small_eval, tmp_path, capsys):
    _, out, _, _ = small_eval
    readme = tmp_path / "README.md"
    readme.write_text("# project\n\n## Status\n\ntext\n\n## Commands\n\nmore\n")
    assert main(["eval", "--report-only", "--out", str(out), "--readme", str(readme)]) == 0
    first = readme.read_text()
    assert first.index("## Status") < first.index("## Results") < first.index("## Commands")
    assert "delta-bt eval --task tight_shelf --method ours" in first and "| **Ours** |" in first
    assert main(["eval", "--report-only", "--out", str(out), "--readme", str(readme)]) == 0
    assert readme.read_text() == first


@pytest.mark.parametrize(("argv", "message"), [
    (["--method", "yodo", "--ablation", "raw_depth"], "the ablation 'raw_depth' is an ablation of ours, not of 'yodo'"),
    (["--ablation", "refine_only", "--planner", "rules"], "the rules parser makes no planning errors"),
    (["--method", "all", "--ablation", "raw_depth"], "--method all already runs every ablation"),
    (["--trials", "0"], "argument --trials: expected a whole number >= 1, got 0"),
    (["--workers", "0"], "argument --workers: expected a whole number >= 1"),
])
def test_bad_combinations_are_bad_input(tmp_path, capsys, argv, message):
    assert main(["eval", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / RESULTS).exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["--task", "kitchen"], "invalid choice: 'kitchen'"),
    (["--method", "clear_grasp"], "invalid choice: 'clear_grasp'"),
    (["--ablation", "no_depth"], "invalid choice: 'no_depth'"),
    (["--planner", "replay"], "invalid choice: 'replay'"),
    (["--variation", "medium"], "invalid choice: 'medium'"),
])
def test_unknown_names_list_the_choices(tmp_path, capsys, argv, message):
    assert main(["eval", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "choose from" in err and len(err.strip().splitlines()) == 1


def test_an_unwritable_out_and_bad_results_are_bad_input(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["eval", "--task", "tight_shelf", "--trials", "1", "--out", str(blocker / "results")]) == 2
    err = capsys.readouterr().err
    assert f"{blocker / 'results'}: key '--out': cannot write results there" in err and "Traceback" not in err
    assert blocker.read_text() == "not a folder"
    assert main(["eval", "--report-only", "--out", str(tmp_path / "empty")]) == 2
    assert "no results to report" in capsys.readouterr().err
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / RESULTS).write_text("task,trial\ntight_shelf,0\n")
    assert main(["eval", "--report-only", "--out", str(tmp_path / "bad")]) == 2
    assert f"{tmp_path / 'bad' / RESULTS}:1: not a results file of delta-bt eval" in capsys.readouterr().err


def test_the_wide_variation_runs_its_own_scene_files(monkeypatch):
    from delta_bt.errors import UnknownNameError
    from delta_bt.eval import trial
    from delta_bt.eval.methods import task_scene

    assert task_scene("chemical_lab", "wide") == SCENES / "wide" / "chemical_lab.yaml"
    with pytest.raises(UnknownNameError, match="unknown variation 'medium'; known: narrow, wide"):
        task_scene("chemical_lab", "medium")
    loaded = []
    monkeypatch.setattr("delta_bt.world.scene.load_scene", lambda path, seed: loaded.append(path) or 1 / 0)
    spec = trial.TrialSpec("grocery_stocking", "ours", "none", 0, 5, planner="rules", variation="wide")
    with pytest.raises(ZeroDivisionError):
        trial.run_trial(spec)
    assert loaded == [SCENES / "wide" / "grocery_stocking.yaml"]


def test_a_campaign_of_another_variation_is_refused_its_out(tmp_path, capsys):
    # results.csv does not record the variation: merging a wide campaign into a narrow one's
    # results would mix them unseen; the folder's commands say which it holds
    (tmp_path / "commands.txt").write_text("delta-bt eval --task all --method ours --trials 2 --seed 0 "
                                           "--planner rules --workers 1 --out x\n")
    (tmp_path / RESULTS).write_text("kept\n")
    assert main(["eval", "--variation", "wide", "--trials", "1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "key '--out': holds the results of --variation narrow; give --variation wide its own --out" in err
    assert len(err.strip().splitlines()) == 1 and (tmp_path / RESULTS).read_text() == "kept\n"
