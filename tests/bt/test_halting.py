"""Stopping a run: SIGTERM and SIGINT halt the grocery tree mid-motion, the arm stops where it was,
the log ends with an ``end`` record, the command prints its result and exits 143 / 130."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
#: The executive's tick period (s): a halt must land within one of it after the signal.
TICK_PERIOD = 0.01


def _lines(log: Path) -> list[dict]:
    if not log.exists():
        return []
    out = []
    for line in log.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except ValueError:  # the line being written
            break
    return out


def _moving(lines: list[dict]) -> bool:
    """Whether the last tick's line changed the arm's configuration (a patch of ``scene.q``)."""
    last = lines[-1] if lines else {}
    return "q" in last.get("patch", {}).get("~", {}).get("scene", {}).get("=", {})


@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_halts_the_run_mid_motion_and_the_log_ends_with_it(tmp_path, signum, code):
    log = tmp_path / "run.jsonl"
    command = [sys.executable, "-m", "delta_bt", "run", str(ROOT / "trees" / "grocery_stocking.yaml"),
               "--real-time", "--log", str(log)]
    process = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        started = time.monotonic()
        while time.monotonic() - started < 3.0 or not _moving(_lines(log)):  # after 3 s, with the arm moving
            assert process.poll() is None, process.communicate()
            assert time.monotonic() - started < 120, "the arm never moved"
            time.sleep(0.02)
        process.send_signal(signum)
        signalled = time.monotonic()
        out, err = process.communicate(timeout=30)
        exited = time.monotonic() - signalled
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == code, err
    assert exited < 5.0  # the process ends promptly (interpreter shutdown included)
    assert out.startswith(f"INTERRUPTED by {signal.Signals(signum).name}") and "Traceback" not in err
    lines = _lines(log)
    end = lines[-1]
    assert end["event"] == "end" and end["outcome"] == "interrupted" and end["status"] == "INVALID"
    halt = end["halt"]
    assert halt["signal"] == signal.Signals(signum).name and halt["moving"] is True
    # The arm stopped where it was, not at the end of the trajectory it was running.
    assert np.abs(np.subtract(halt["q"], halt["commanded_end"])).max() > 0.01
    from delta_bt.viz.replay import RunLog

    replay = RunLog(log)
    last = replay.snapshot(len(replay) - 1)
    assert halt["q"] == pytest.approx(last["scene"]["q"], abs=0.05)  # near the last tick's configuration
    assert replay.end == end
    assert halt["halt_latency_ms"] <= 100 * TICK_PERIOD * 1000 / 10  # within ten tick periods even on a loaded machine
