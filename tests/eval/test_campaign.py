"""Campaign scheduling: worker processes and a local Ray instance, with scripted trial functions
(the real pipeline runs in test_eval_cli.py)."""

import os
from pathlib import Path

from eval_fakes import crashing_trial, scripted_trial

from delta_bt.eval.campaign import RESULTS, read_rows, run_campaign
from delta_bt.eval.outcome import category_of
from delta_bt.eval.trial import COLUMNS, specs

HERE = Path(__file__).resolve().parent


def test_trial_seeds_come_from_the_trial_not_the_worker():
    trials = specs(["tight_shelf", "chemical_lab"], [("ours", "none"), ("yodo", "none")], 3, 10)
    assert [(t.task, t.method, t.trial, t.seed) for t in trials[:4]] == [
        ("tight_shelf", "ours", 0, 10), ("tight_shelf", "ours", 1, 11), ("tight_shelf", "ours", 2, 12),
        ("tight_shelf", "yodo", 0, 10)]
    by = {(t.task, t.method, t.trial): t.planner_seed for t in trials}
    # Every row meets the same planner in the same trial of a task; tasks and trials differ.
    assert by["tight_shelf", "ours", 1] == by["tight_shelf", "yodo", 1]
    assert len({by["tight_shelf", "ours", i] for i in range(3)} | {by["chemical_lab", "ours", 0]}) == 4


def test_results_are_identical_for_1_and_2_workers(tmp_path):
    trials = specs(["tight_shelf", "grocery_stocking"], [("ours", "none")], 3, 4)
    one = run_campaign(trials, tmp_path / "one", workers=1, trial_fn=scripted_trial, progress=False)
    two = run_campaign(trials, tmp_path / "two", workers=2, trial_fn=scripted_trial, progress=False)
    assert [r.row() for r in one] == [r.row() for r in two]
    assert [(r.task, r.trial) for r in two] == [(t.task, t.trial) for t in trials]  # spec order, not finishing order
    assert (tmp_path / "one" / RESULTS).read_text() == (tmp_path / "two" / RESULTS).read_text()
    assert len(read_rows(tmp_path / "two" / RESULTS)) == 6


def test_a_crash_in_one_trial_is_recorded_and_the_campaign_goes_on(tmp_path):
    trials = specs(["tight_shelf"], [("ours", "none")], 4, 0)
    records = run_campaign(trials, tmp_path, workers=2, trial_fn=crashing_trial, progress=False)
    assert [r.trial for r in records] == [0, 1, 2, 3]
    raised, died = records[1], records[2]
    assert (raised.success, raised.failure_category, raised.failure_node) == (False, "execution", "crash")
    assert raised.failure_reason == "crash: RuntimeError: scripted crash in trial 1"
    assert died.failure_category == "execution" and "exit code 3" in died.failure_reason
    assert records[0] == scripted_trial(trials[0]) and records[3] == scripted_trial(trials[3])
    rows = read_rows(tmp_path / RESULTS)
    assert [r["trial"] for r in rows] == ["0", "1", "2", "3"] and list(rows[0]) == list(COLUMNS)


def test_results_merge_with_the_rows_already_written(tmp_path):
    shelf = specs(["tight_shelf"], [("ours", "none")], 2, 0)
    yodo = specs(["tight_shelf"], [("yodo", "none")], 2, 0)
    run_campaign(shelf, tmp_path, trial_fn=scripted_trial, progress=False)
    run_campaign(yodo, tmp_path, trial_fn=scripted_trial, progress=False)
    run_campaign(shelf[:1], tmp_path, trial_fn=scripted_trial, progress=False)  # a rerun replaces its row
    rows = read_rows(tmp_path / RESULTS)
    assert [(r["method"], r["trial"]) for r in rows] == [("ours", "0"), ("ours", "1"), ("yodo", "0"), ("yodo", "1")]


def test_a_local_ray_instance_gives_the_same_results(tmp_path, monkeypatch):
    # Ray's workers import the scripted trials from this folder.
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(HERE), os.environ.get("PYTHONPATH")])))
    trials = specs(["tight_shelf"], [("ours", "none")], 4, 0)
    local = run_campaign(trials, tmp_path / "local", workers=2, trial_fn=crashing_trial, progress=False)
    on_ray = run_campaign(trials, tmp_path / "ray", workers=2, ray_address="local", trial_fn=crashing_trial,
                          progress=False)
    assert [r.row() for r in on_ray if r.trial != 2] == [r.row() for r in local if r.trial != 2]
    assert on_ray[2].failure_node == "crash" and "Ray task failed" in on_ray[2].failure_reason


def test_failure_categories_follow_the_first_cause():
    leaf = "plan / (pick cola shelf) / retry (pick cola shelf) / skill (pick cola shelf)"
    assert category_of("plan / (pick cola shelf) / guard (pick cola shelf)", "unmet precondition (saved cola)") \
        == "planning"
    assert category_of(leaf, "lookfor cola: no pixels of 'cola' in view") == "perception"
    assert category_of(leaf, "view coaster: collision between 'gripper_base_link' and 'beaker'") == "execution"
    assert category_of(leaf, "pick cola: (0.0, 0.0): validate follow: 'finger' hits 'shelf'") == "motion"
    assert category_of(leaf, "pick cola: the gripper closed on nothing") == "execution"
    assert category_of(leaf, "face coaster: no arm configuration reaches the tool pose at (0.2, 0.3, 0.4) m") \
        == "motion"
    assert category_of(leaf, "initpose: RRTConnect found no collision-free path within 2 s") == "motion"
