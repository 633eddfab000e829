"""A simulated run's terminal view and execution log, and the log read back for replay."""

import contextlib
import io
import json

import pytest

from delta_bt.bt.run_end import END_SCHEMA
from delta_bt.bt.snapshot import GEOMETRY_LAYERS, LOG_SCHEMA
from delta_bt.cli import main
from delta_bt.viz.replay import Replay, RunLog


@pytest.fixture(scope="module")
def cli_run(short_tree, tmp_path_factory):
    """``delta-bt run TREE --tui --log LOG`` (stderr is not a terminal: plain frames)."""
    log = tmp_path_factory.mktemp("run") / "run.jsonl"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["run", str(short_tree), "--tui", "--log", str(log)])
    return code, err.getvalue(), log


def test_the_terminal_view_shows_the_tree_with_statuses(cli_run):
    code, err, _ = cli_run
    assert code == 1  # the tree succeeds; looking is not the tight-shelf task
    frames = err.split("\n\n")
    assert len(frames) >= 2
    assert frames[0].startswith("RUNNING") and "▶ skill (face shelf home)" in frames[0]
    final = [f for f in frames if f.startswith("SUCCESS")][-1]
    assert "✔ (face shelf home)" in final and "✔ (lookfor beaker shelf)" in final
    assert "\x1b[" not in err  # no cursor movement or colour when stderr is not a terminal


def test_the_log_has_a_header_and_a_snapshot_per_tick_with_the_scene(cli_run):
    _, _, log = cli_run
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    header, verdict = lines[0], lines[-1]
    replay = RunLog(log)  # after the first snapshot, lines are patches of the one before
    snapshots = [replay.snapshot(i) for i in range(len(replay))]
    snapshots[-1].pop("verdict")
    assert lines[1]["schema"] == "delta-bt.snapshot" and lines[2]["schema"] == "delta-bt.snapshot-patch"
    assert verdict["schema"] == END_SCHEMA and verdict["event"] == "end" and verdict["outcome"] == "failure"
    check = verdict["task_check"]  # the tree succeeded; the task check is what the command printed
    assert verdict["status"] == "SUCCESS"
    assert check["success"] is False and check["failure"]["node"] == "task"
    assert header["schema"] == LOG_SCHEMA and header["scene"]["name"] == "tight_shelf"
    assert [s["tick"] for s in snapshots] == list(range(1, len(snapshots) + 1))
    assert snapshots[-1]["status"] == "SUCCESS"
    scene = snapshots[-1]["scene"]
    assert len(scene["q"]) == len(header["robot"]["joints"])
    assert "beaker" in scene["estimated"] and "objects" not in scene  # the log holds no truth
    assert header["world"] == "kinematic" and header["perception"]["truth"] == []
    carried = {layer for s in snapshots for layer in s["scene"].get("geometry", {})}
    assert carried == set(GEOMETRY_LAYERS)  # the first snapshot carries every layer
    # A layer is carried again when it changes (the face's path may already be in the first).
    carried = [s["scene"]["geometry"] for s in snapshots if "geometry" in s["scene"]]
    assert len(carried) >= 2 and any(g.get("cloud") for g in carried) and any(g.get("path") for g in carried)


def test_a_log_read_back_gives_the_timeline_and_the_scene_at_any_snapshot(cli_run):
    _, _, path = cli_run
    log = RunLog(path)
    assert len(log) == len(path.read_text().splitlines()) - 2 and not log.truncated  # the header, the verdict
    assert log.task_check["success"] is False
    assert log.timeline[-1]["status"] == "SUCCESS"
    # the last snapshot carries the verdict (the viewer's badge shows it), the others do not
    assert log.snapshot(len(log) - 1)["verdict"] == log.task_check and "verdict" not in log.snapshot(0)
    last = log.scene_at(len(log) - 1)
    # Every layer comes from the last snapshot up to the end that carried it.
    for layer, lines in log.layer_lines.items():
        assert last.layers[layer][0] == lines[-1]
    snapshot = Replay(log).seek(len(log) - 1)
    assert snapshot["status"] == "SUCCESS" and "geometry" not in snapshot["scene"]


def test_a_log_cut_off_mid_line_replays_up_to_the_cut(cli_run, tmp_path):
    _, _, path = cli_run
    text = path.read_text()
    cut = tmp_path / "cut.jsonl"
    cut.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 40])  # 40 characters into the last line
    log = RunLog(cut)
    assert log.truncated and len(log) == len(text.splitlines()) - 2


def test_the_failures_of_a_log_are_marked_on_its_timeline(failure_log):
    log = RunLog(failure_log)
    failed = [e for e in log.timeline if e["failed"]]
    assert failed and all(names == [f"skill {e['action']}"] for e in failed for names in [e["failed"]])
    assert all("lookfor" in e["action"] for e in failed)
    assert log.timeline[-1]["status"] == "SUCCESS" and log.scene_at(0) is None


@pytest.mark.parametrize(("text", "where", "what"), [
    ("", ":1", "the log is empty"),
    ('{"schema": "something else"}\n', ":1: key 'schema'", "not an execution log"),
    ("HEADER\n{not json}\n", ":2", "not JSON"),
    ('HEADER\n{"schema": "delta-bt.snapshot", "tick": 1}\n', ":2: key 't'", "missing; a snapshot has tick, t"),
    ('HEADER\n{"schema": "delta-bt.snapshot", "tick": 1, "t": 0, "root": "1", "status": "RUNNING", '
     '"behaviours": {"1": {"name": "x", "status": "DONE", "children": []}}}\n', ":2: key 'behaviours.1'",
     "SUCCESS, FAILURE, RUNNING, INVALID"),
    ("HEADER\n", ":2", "no snapshot"),
])
def test_view_of_a_bad_log_is_bad_input_naming_the_line(tmp_path, capsys, text, where, what):
    header = json.dumps({"schema": LOG_SCHEMA, "version": 1, "scene": None})
    log = tmp_path / "bad.jsonl"
    log.write_text(text.replace("HEADER", header))
    assert main(["view", str(log), "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert f"{log}{where}" in err and what in err and "Watching a run" in err and "Traceback" not in err


def test_view_of_a_missing_log_is_bad_input(tmp_path, capsys):
    assert main(["view", str(tmp_path / "nothing.jsonl")]) == 2
    assert "cannot read the log" in capsys.readouterr().err


def test_the_compact_log_replays_every_snapshot_exactly_as_the_run_saw_it(short_tree, tmp_path, monkeypatch):
    from delta_bt.bt import log_codec
    from delta_bt.bt.executive import run_tree
    from delta_bt.bt.snapshot import Snapshotter

    monkeypatch.setattr(log_codec, "KEYFRAME_EVERY", 7)  # keyframes and patches both, in a short run
    live: list[str] = []
    take = Snapshotter.take

    def recording(self, root, tick, t):
        snapshot = take(self, root, tick, t)
        live.append(json.dumps(snapshot))  # as the run saw it, at that tick
        return snapshot

    monkeypatch.setattr(Snapshotter, "take", recording)
    log_path = tmp_path / "run.jsonl"
    run_tree(short_tree, max_seconds=120, log_path=log_path)
    lines = [json.loads(line) for line in log_path.read_text().splitlines()]
    kinds = [line["schema"] for line in lines[1:-1]]
    assert kinds.count("delta-bt.snapshot") == -(-len(live) // 7) and "delta-bt.snapshot-patch" in kinds
    log = RunLog(log_path)
    assert len(log) == len(live) > 7
    for index, text in enumerate(live):
        replayed = log.snapshot(index)
        replayed.pop("verdict", None)
        assert replayed == json.loads(text), index
    full, compact = sum(len(text) + 1 for text in live), log_path.stat().st_size
    assert compact < full / 3  # even this short run's log is a fraction of the full snapshots
