"""The viewer's page in headless Chromium: a live simulated run, and the replay of logs."""

import re
import subprocess
import sys

import pytest
from conftest import save_artifact

from delta_bt.viz.replay import ReplayViewer, RunLog

#: Bound on each wait in the page (ms): a failure detector, not a speed check.
PATIENCE_MS = 120_000


@pytest.fixture(scope="module")
def live_run(short_tree, tmp_path_factory):
    """``delta-bt run TREE --viz --port 0 --wait-viewer --log LOG`` in its own process; yields the
    page's address, then the process (stopped if it outlived the test) and the log."""
    log = tmp_path_factory.mktemp("live") / "run.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "delta_bt.cli", "run", str(short_tree), "--viz", "--port", "0",
                             "--wait-viewer", "--log", str(log)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    url = None
    for line in proc.stderr:  # the address comes first, before the run starts
        found = re.search(r"viewer: (http://127\.0\.0\.1:\d+/)", line)
        if found:
            url = found.group(1)
            break
    try:
        assert url is not None, "the run printed no viewer address"
        yield url, proc, log
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


def test_the_live_page_shows_statuses_changing_and_the_final_status(browser, live_run, tmp_path):
    url, proc, _ = live_run
    page = browser.new_page()
    page.goto(url)
    # The run starts once the page is open: a skill is seen running, then the run's end.
    # (the look, perception and its views, lasts longer than a tick; the face may not)
    page.wait_for_selector('.row[data-name="skill (lookfor beaker shelf)"][data-status="RUNNING"]',
                           state="attached", timeout=PATIENCE_MS)
    page.wait_for_selector('body[data-ended="1"]', state="attached", timeout=PATIENCE_MS)
    assert proc.wait(timeout=PATIENCE_MS / 1000) == 1  # the tree succeeded; looking is not the task
    # the badge says what the command says (its task check), the tree's rows what the tree did
    page.wait_for_selector('#run-status[data-status="FAILURE"]', timeout=PATIENCE_MS)
    assert page.inner_text("#run-status") == "FAILED at task"
    assert "unmet goal (holding beaker)" in page.get_attribute("#run-status", "title")
    assert page.get_attribute('.row[data-name="(lookfor beaker shelf)"]', "data-status") == "SUCCESS"
    stats = page.locator("#stats")
    assert int(stats.get_attribute("data-status-changes")) > 0
    assert {"RUNNING", "SUCCESS"} <= set(stats.get_attribute("data-seen").split())
    assert "(saved beaker)" in page.inner_text("#blackboard")
    assert page.frame_locator("#scene").locator("canvas").count() >= 1  # meshcat's WebGL view
    page.wait_for_timeout(1000)  # let meshcat draw the last scene before the picture
    shot = save_artifact(page, tmp_path, "viewer-live.png")
    assert shot.stat().st_size > 10_000
    page.close()


def test_the_replay_page_scrubs_steps_and_jumps_to_failures(browser, failure_log, tmp_path):
    log = RunLog(failure_log)
    failures = [i for i, e in enumerate(log.timeline) if e["failed"]]
    assert failures[0] > 0
    viewer = ReplayViewer(log).start()
    try:
        page = browser.new_page()
        page.goto(viewer.url)
        page.wait_for_selector("#timeline:not([hidden])", timeout=PATIENCE_MS)
        assert page.get_attribute("#scrubber", "max") == str(len(log) - 1)
        assert page.locator("#markers .marker").count() == len(failures)
        page.click("#next-failure")
        page.wait_for_function(f"document.getElementById('scrubber').value === '{failures[0]}'", timeout=PATIENCE_MS)
        failed_skill = log.timeline[failures[0]]["failed"][0]
        page.wait_for_selector(f'.row[data-name="{failed_skill}"][data-status="FAILURE"]', state="attached",
                               timeout=PATIENCE_MS)
        assert "failed: " + failed_skill in page.inner_text("#position")
        page.click("#step-forward")
        page.wait_for_function(f"document.getElementById('scrubber').value === '{failures[0] + 1}'",
                               timeout=PATIENCE_MS)
        page.click("#last")
        page.wait_for_selector('#run-status[data-status="SUCCESS"]', timeout=PATIENCE_MS)
        page.click("#prev-failure")
        page.wait_for_function(f"document.getElementById('scrubber').value === '{failures[-1]}'",
                               timeout=PATIENCE_MS)
        save_artifact(page, tmp_path, "viewer-replay.png")
        page.close()
    finally:
        viewer.close()


def test_the_replay_of_a_simulated_run_shows_its_scene(browser, live_run, tmp_path):
    _, proc, log_path = live_run
    proc.wait(timeout=PATIENCE_MS / 1000)
    viewer = ReplayViewer(RunLog(log_path)).start()
    try:
        page = browser.new_page()
        page.goto(viewer.url)
        page.wait_for_selector("#timeline:not([hidden])", timeout=PATIENCE_MS)
        page.click("#last")  # the log ends with the task check: its verdict, as the command printed it
        page.wait_for_selector('#run-status[data-status="FAILURE"]', timeout=PATIENCE_MS)
        assert page.inner_text("#run-status") == "FAILED at task"
        assert "beaker" in page.inner_text("#objects")
        assert page.frame_locator("#scene").locator("canvas").count() >= 1
        assert viewer.replay.publisher.flush(PATIENCE_MS / 1000) and viewer.replay.publisher.error == ""
        page.close()
    finally:
        viewer.close()
