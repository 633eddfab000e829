"""The truth firewall: the robot side reaches the world only through ``world/interfaces.py``.

Statically, import-linter's contracts (``pyproject.toml``, also run by ``make lint``) keep
``delta_bt.sim`` out of the robot side's imports. Dynamically, a whole run is made on a world whose
arm, gripper and camera answer only the methods the interfaces declare: a skill that reads anything
else of the simulator (its objects, its render's truth, which object it holds) fails the run.
The log and the blackboard of a run carry no truth either.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import py_trees
import pytest
from helpers import SCENES
from py_trees.common import Status

from delta_bt.bt.executive import run_tree
from delta_bt.cli import main
from delta_bt.world.backends import open_world
from delta_bt.world.interfaces import CameraInterface, RobotInterface, World

ROOT = Path(__file__).resolve().parents[1]
#: Words that name the simulator's truth in a log or on the blackboard.
TRUTH_KEYS = {"objects", "truth", "upright", "true_depth", "instance", "transparent", "spilled_ml", "liquid"}


class InterfaceOnly:
    """``target`` seen through ``interface``: any other attribute is an error naming it."""

    def __init__(self, target, interface) -> None:
        self._target = target
        self._names = {n for n in dir(interface) if not n.startswith("_")}
        self.used: set[str] = set()

    def __getattr__(self, name):
        if name not in self._names:
            raise AttributeError(f"the robot side read '{name}', which {type(self._target).__name__} has but the "
                                 f"interface does not declare")
        self.used.add(name)
        return getattr(self._target, name)


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


def test_the_layer_contracts_hold():
    lint = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    assert lint is not None, "import-linter is a dev dependency (pip install -e '.[dev]')"
    done = subprocess.run([lint], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:]
    assert "0 broken" in done.stdout


def test_a_run_uses_nothing_but_the_interfaces_and_logs_no_truth(tmp_path):
    tree = tmp_path / "pick.yaml"
    assert main(["compile", "Pick up the beaker.", "--scene", str(SCENES / "tight_shelf.yaml"),
                 "-o", str(tree)]) == 0
    seen: dict[str, InterfaceOnly] = {}

    def strict(scene, seed):
        world = open_world("kinematic", scene, seed).world  # its truth handle is dropped here
        seen["robot"] = InterfaceOnly(world.robot, RobotInterface)
        seen["camera"] = InterfaceOnly(world.camera, CameraInterface)
        return World(seen["robot"], seen["camera"], "strict")

    log = tmp_path / "run.jsonl"
    result = run_tree(tree, max_seconds=120, world=strict, log_path=log)
    assert result.status == Status.SUCCESS, result.failure
    assert {"execute", "close_gripper", "joint_positions"} <= seen["robot"].used
    assert seen["camera"].used == {"capture"}
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert lines[0]["world"] == "strict" and lines[0]["perception"]["truth"] == []

    def keys(value):
        if isinstance(value, dict):
            for k, v in value.items():
                yield k
                yield from keys(v)
        elif isinstance(value, list):
            for v in value:
                yield from keys(v)

    from delta_bt.viz.replay import RunLog

    replay = RunLog(log)
    snapshots, end = [replay.snapshot(i) for i in range(len(replay))], lines[-1]
    for line in snapshots:
        assert not TRUTH_KEYS & set(keys(line.get("scene") or {})), line["scene"].keys()
        assert set(line["blackboard"]["data"]) <= {"/plan/state", "/motion/attempt"}
    assert snapshots[-1]["scene"]["held"] == "beaker"  # what the robot believes it holds
    assert end["event"] == "end" and end["outcome"] == "success" and "task_check" not in end  # nobody judged it


def test_the_default_stack_reads_no_truth_and_the_log_says_which_it_used(tmp_path, capsys):
    tree = tmp_path / "pick.yaml"
    assert main(["compile", "Pick up the beaker.", "--scene", str(SCENES / "tight_shelf.yaml"),
                 "-o", str(tree)]) == 0
    log = tmp_path / "run.jsonl"
    main(["run", str(tree), "--json", "--log", str(log), "--segmenter", "oracle"])
    header = json.loads(log.read_text().splitlines()[0])
    assert header["perception"]["segmenter"] == "oracle" and header["perception"]["truth"] == ["segmenter"]
    capsys.readouterr()
    for flag, value, kind in (("--world", "mujoko", "world"), ("--segmenter", "sam9", "segmenter")):
        assert main(["run", str(tree), flag, value]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and f"unknown {kind} '{value}'" in err and "known:" in err
