"""Running a campaign of trials in parallel: worker processes on this machine, or a Ray cluster.

Every trial runs in a fresh process (a spawned child, or a Ray worker that exits after one task),
so that process-wide state (OMPL's random generator, py_trees' blackboard) never carries from
one trial to the next: a trial's result depends on its seeds only, not on the number of workers
or the order trials finish in. A trial that raises, or whose process dies, is recorded as a
failed trial (category ``execution``) and the campaign goes on. Results are written to
``results.csv`` after every trial (atomically, merged with the rows already there), so an
interrupted campaign keeps what it finished.
"""

from __future__ import annotations

import csv
import io
import multiprocessing as mp
import sys
import time
from collections.abc import Callable
from multiprocessing.connection import wait
from pathlib import Path

from delta_bt.errors import ConfigError, DeltaBTError
from delta_bt.eval.methods import STUDY, TASKS
from delta_bt.eval.trial import COLUMNS, TrialRecord, TrialSpec, failed, run_trial
from delta_bt.files import write_text_atomic

TrialFn = Callable[[TrialSpec], TrialRecord]
#: Wall time a trial's process may take beyond its execution budget (start-up, planning) (s).
TRIAL_MARGIN_S = 300.0
RESULTS = "results.csv"


def guarded(trial_fn: TrialFn, spec: TrialSpec) -> TrialRecord:
    """``trial_fn(spec)``, with an exception turned into the trial's failure."""
    try:
        return trial_fn(spec)
    except Exception as exc:  # a crash of one trial must not end the campaign
        return failed(spec, "execution", "crash", f"crash: {type(exc).__name__}: {exc}")


def _child(trial_fn: TrialFn, spec: TrialSpec, connection) -> None:
    connection.send(guarded(trial_fn, spec))
    connection.close()


def run_local(specs: list[TrialSpec], workers: int, on_record: Callable[[int, TrialRecord], None],
              trial_fn: TrialFn = run_trial) -> None:
    """Run ``specs`` in fresh spawned processes, at most ``workers`` at a time; ``on_record(index,
    record)`` is called in this process as each trial ends."""
    context = mp.get_context("spawn")
    pending = list(enumerate(specs))
    running: dict = {}  # connection -> (index, process, deadline)
    try:
        while pending or running:
            while pending and len(running) < workers:
                index, spec = pending.pop(0)
                parent, child = context.Pipe(duplex=False)
                process = context.Process(target=_child, args=(trial_fn, spec, child), daemon=False,
                                          name=f"trial {spec.task}/{spec.method}/{spec.ablation}/{spec.trial}")
                process.start()
                child.close()  # the parent's copy: the pipe reads EOF when the child dies
                running[parent] = (index, process, time.monotonic() + spec.max_seconds + TRIAL_MARGIN_S)
            for connection in wait(list(running), timeout=5.0):
                index, process, _ = running.pop(connection)
                try:
                    record = connection.recv()
                except EOFError:
                    process.join(timeout=10)
                    record = failed(specs[index], "execution", "crash",
                                    f"crash: the trial's process ended with exit code {process.exitcode}")
                process.join(timeout=10)
                connection.close()
                on_record(index, record)
            now = time.monotonic()
            for connection, (index, process, deadline) in list(running.items()):
                if now > deadline:
                    process.terminate()
                    process.join(timeout=10)
                    del running[connection]
                    connection.close()
                    budget = specs[index].max_seconds + TRIAL_MARGIN_S
                    on_record(index, failed(specs[index], "execution", "timeout",
                                            f"the trial's process ran past its budget of {budget:.0f} s"))
    finally:
        for _, process, _ in running.values():
            process.terminate()
            process.join(timeout=10)


def run_ray(specs: list[TrialSpec], address: str, workers: int, on_record: Callable[[int, TrialRecord], None],
            trial_fn: TrialFn = run_trial) -> None:
    """Run ``specs`` as Ray tasks; ``address='local'`` starts a local instance with ``workers`` CPUs,
    anything else is the address of a running cluster (every node needs delta-bt installed)."""
    try:
        import ray
    except ImportError:
        raise DeltaBTError("--ray needs the ray package: pip install 'delta-bt[ray]'") from None
    options = {"num_cpus": workers} if address == "local" else {"address": address}
    try:
        ray.init(include_dashboard=False, log_to_driver=False, **options)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise DeltaBTError(f"cannot start or reach the Ray cluster at '{address}': {exc}") from None
    try:
        # One task per worker process (max_calls=1): no process state carries between trials. A
        # crashed trial is recorded, not retried: it would crash again.
        remote = ray.remote(num_cpus=1, max_calls=1, max_retries=0)(guarded)
        refs = {remote.remote(trial_fn, spec): index for index, spec in enumerate(specs)}
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                index = refs.pop(ref)
                try:
                    record = ray.get(ref)
                except ray.exceptions.RayError as exc:
                    record = failed(specs[index], "execution", "crash", f"crash: the Ray task failed: {exc}")
                on_record(index, record)
    finally:
        ray.shutdown()


class ProgressBar:
    """A one-line progress bar over trials, on stderr."""

    def __init__(self, total: int, stream=None, width: int = 30) -> None:
        self.total, self.width, self.done, self.succeeded = total, width, 0, 0
        self.stream = stream if stream is not None else sys.stderr
        self.started = time.monotonic()
        self._show()

    def update(self, record: TrialRecord) -> None:
        """Count a finished trial."""
        self.done += 1
        self.succeeded += bool(record.success)
        self._show()

    def _show(self) -> None:
        filled = self.width * self.done // max(self.total, 1)
        elapsed = int(time.monotonic() - self.started)
        print(f"\reval [{'#' * filled}{'-' * (self.width - filled)}] {self.done}/{self.total} trials, "
              f"{self.succeeded} succeeded, {elapsed // 60}m{elapsed % 60:02d}s", end="" if self.done < self.total
              else "\n", file=self.stream, flush=True)


def _key(row: dict) -> tuple:
    return row["task"], row["method"], row["ablation"], row["planner"], str(row["trial"])


def _order(row: dict) -> tuple:
    tasks, study = list(TASKS), list(STUDY)
    pair = (row["method"], row["ablation"])
    return (tasks.index(row["task"]) if row["task"] in tasks else len(tasks), row["task"],
            study.index(pair) if pair in study else len(study), row["planner"], int(row["trial"]))


def read_rows(path: Path) -> list[dict]:
    """The rows of a results file (strings, as written), or none when it does not exist yet."""
    if not path.exists():
        return []
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read the results: {exc.strerror}", source=str(path)) from None
    reader = csv.DictReader(io.StringIO(text))
    missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
    if missing:
        raise ConfigError(f"not a results file of delta-bt eval: no column(s) {', '.join(missing)}", source=str(path),
                          line=1)
    rows = list(reader)
    for number, row in enumerate(rows, start=2):
        if not str(row["trial"]).isdigit() or row["success"] not in ("True", "False"):
            raise ConfigError("a trial number and success True/False are expected", source=str(path), line=number)
    return rows


def write_rows(path: Path, rows: list[dict]) -> Path:
    """Write rows (sorted: task, row of the study, planner, trial) atomically."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(COLUMNS), extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(sorted(rows, key=_order))
    return write_text_atomic(path, buffer.getvalue())


def run_campaign(specs: list[TrialSpec], out: str | Path, workers: int = 1, ray_address: str | None = None,
                 trial_fn: TrialFn = run_trial, progress: bool = True) -> list[TrialRecord]:
    """Run every trial of ``specs`` and merge the records into ``out/results.csv``.

    Returns:
        The records, in the order of ``specs``.
    """
    path = Path(out) / RESULTS
    merged = {_key(row): row for row in read_rows(path)}
    records: list[TrialRecord | None] = [None] * len(specs)
    bar = ProgressBar(len(specs)) if progress else None

    def on_record(index: int, record: TrialRecord) -> None:
        records[index] = record
        row = record.row()
        merged[_key(row)] = row
        write_rows(path, list(merged.values()))
        if bar is not None:
            bar.update(record)

    if ray_address:
        run_ray(specs, ray_address, workers, on_record, trial_fn)
    else:
        run_local(specs, workers, on_record, trial_fn)
    return [r for r in records if r is not None]
