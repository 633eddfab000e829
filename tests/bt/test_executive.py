"""The executive on the simulated robot: the real skills (perception, retargeted demonstrations,
motion planning) behind a compiled tree."""

import json
from pathlib import Path

import py_trees
import pytest
from helpers import SCENES
from py_trees.common import Status

from delta_bt.bt.executive import run_tree
from delta_bt.cli import main
from delta_bt.eval.session import OpenedWorld


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


def test_a_compiled_pick_runs_on_the_simulated_robot(tmp_path):
    tree = tmp_path / "pick.yaml"
    assert main(["compile", "Pick up the beaker.", "--scene", str(SCENES / "tight_shelf.yaml"),
                 "-o", str(tree)]) == 0
    world = OpenedWorld()
    result = run_tree(tree, max_seconds=120, world=world)
    assert result.status == Status.SUCCESS, result.failure
    assert world.truth.sim.held_object == "beaker" and result.skills.memory.held == "beaker"
    assert [line.split(":")[0] for line in result.skills.log] == [
        "(face shelf home)", "(lookfor beaker shelf)", "(pick beaker shelf)"]
    assert not any(e.kind == "collision" for e in world.truth.sim.events)


def test_run_cli_reports_json_and_writes_a_log(tmp_path, capsys):
    import json

    tree = tmp_path / "pick.yaml"
    assert main(["compile", "Pick up the beaker.", "--scene", str(SCENES / "tight_shelf.yaml"),
                 "-o", str(tree)]) == 0
    capsys.readouterr()
    log = tmp_path / "run.jsonl"
    code = main(["run", str(tree), "--json", "--log", str(log)])
    report = json.loads(capsys.readouterr().out)
    # The run is judged by its own instruction's goal, (holding beaker), not by the tight shelf's task.
    assert code == 0 and report["success"] is True and report["task"] == "tight_shelf"
    assert report["failure"] is None
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    header, verdict = lines[0], lines[-1]  # the schema: README, "Watching a run"
    from delta_bt.viz.replay import RunLog

    replay = RunLog(log)
    snapshots = [replay.snapshot(i) for i in range(len(replay))]
    assert verdict["schema"] == "delta-bt.run-end" and verdict["event"] == "end" and verdict["outcome"] == "success"
    assert verdict["task_check"] == {"schema": "delta-bt.task-check", "version": 1, "success": True, "failure": None}
    assert header["schema"] == "delta-bt.run-log" and snapshots and "/plan/state" in snapshots[0]["blackboard"]["data"]
    assert {n["status"] for line in snapshots for n in line["behaviours"].values()} >= {"RUNNING", "SUCCESS"}


def test_a_tree_for_objects_its_scene_cannot_place_is_bad_input(capsys, tmp_path):
    from pathlib import Path

    shipped = Path(__file__).resolve().parents[2] / "trees" / "tight_shelf.yaml"
    tree = tmp_path / "tree.yaml"  # no entry of the tight shelf can be a mug
    text = shipped.read_text().replace("beaker", "mug")
    tree.write_text(text.replace("scene: config/", f"scene: {shipped.parents[1]}/config/"))
    assert main(["run", str(tree), "--seed", "0"]) == 2
    err = capsys.readouterr().err
    assert "key 'blackboard./plan/state'" in err and "compiled for mug" in err
    assert "delta-bt compile" in err and "--seed 0" in err and "Traceback" not in err


def test_a_tree_runs_from_any_working_folder(tmp_path, monkeypatch, capsys):
    """Its scene is found beside the tree file, else in the delta-bt folder; never in the working one."""
    import shutil

    import yaml

    shipped = Path(__file__).resolve().parents[2] / "trees" / "tight_shelf.yaml"
    data = yaml.safe_load(shipped.read_text())
    data["tree"]["children"] = data["tree"]["children"][:1]  # face the shelf: short
    elsewhere, beside = tmp_path / "trees", tmp_path / "mine"
    elsewhere.mkdir()
    beside.mkdir()
    (elsewhere / "tree.yaml").write_text(yaml.safe_dump(data, sort_keys=False))  # scene: config/scenes/...
    shutil.copy(SCENES / "tight_shelf.yaml", beside / "shelf.yaml")
    (beside / "tree.yaml").write_text(yaml.safe_dump(data | {"scene": "shelf.yaml"}, sort_keys=False))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for tree in (elsewhere / "tree.yaml", beside / "tree.yaml"):
        assert main(["run", str(tree), "--json"]) == 1  # it ran (facing the shelf is not the task)
        assert json.loads(capsys.readouterr().out)["outcome"] == "failure"
    (beside / "tree.yaml").write_text(yaml.safe_dump(data | {"scene": "nowhere.yaml"}, sort_keys=False))
    assert main(["run", str(beside / "tree.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{beside / 'tree.yaml'}: key 'scene': 'nowhere.yaml' not found (looked in {beside}" in err


def test_a_run_out_of_time_stops_its_skill_and_the_arm(tmp_path):
    import time

    shipped = Path(__file__).resolve().parents[2] / "trees" / "tight_shelf.yaml"
    world = OpenedWorld(real_time=True)  # a moving arm takes its time: the budget ends mid-run
    result = run_tree(shipped, max_seconds=1.5, world=world)
    assert result.status == Status.INVALID and result.failure == "timed out after 1.5 s"
    assert result.skills.arm.halted and result.halted is None  # stopped, not interrupted
    before = world.truth.sim.joint_positions()
    time.sleep(0.5)
    assert (world.truth.sim.joint_positions() == before).all()  # nothing moves the arm any more
