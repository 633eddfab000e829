"""Scripted trial functions for the campaign tests (importable by the worker processes): each
result is a function of the trial's spec only, and trials finish out of order."""

from __future__ import annotations

import os
import time
import zlib

from delta_bt.eval.trial import TrialRecord, TrialSpec


def _draw(spec: TrialSpec) -> int:
    return zlib.crc32(f"{spec.task}/{spec.method}/{spec.ablation}/{spec.seed}/{spec.planner_seed}".encode())


def scripted_trial(spec: TrialSpec) -> TrialRecord:
    """Succeeds or fails by a hash of the spec; the first trials take longest."""
    time.sleep(0.05 * (4 - spec.trial % 4))
    draw = _draw(spec)
    success = draw % 3 != 0
    category = "" if success else ("motion", "perception", "spill")[draw % 7 % 3]
    return TrialRecord(spec.task, spec.method, spec.ablation, spec.trial, spec.seed, success, category,
                       "" if success else "plan / (pick x shelf)", "" if success else f"scripted {draw % 1000}",
                       spec.planner, 1 + draw % 4, draw % 2, 6, 0.5, 0.1, 1.0 + spec.trial, 2.0, 3.0, 3.7,
                       "Place the x from the shelf onto the coaster.")


def crashing_trial(spec: TrialSpec) -> TrialRecord:
    """Trial 1 raises, trial 2's process dies; the others are scripted."""
    if spec.trial == 1:
        raise RuntimeError("scripted crash in trial 1")
    if spec.trial == 2:
        os._exit(3)
    return scripted_trial(spec)


def echo_instruction_trial(spec: TrialSpec) -> TrialRecord:
    """Succeeds when the instruction it was asked names a cup; records the instruction it ran."""
    success = "cup" in (spec.instruction or "")
    return TrialRecord(spec.task, spec.method, spec.ablation, spec.trial, spec.seed, success,
                       "" if success else "motion", "" if success else "plan / (pick x l)",
                       "" if success else "scripted", spec.planner, 1, 0, 2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.5,
                       spec.instruction or "")


def juice_fails_trial(spec: TrialSpec) -> TrialRecord:
    """Fails when the instruction names the juice bottle (a motion failure, a long reason), else succeeds."""
    success = "juice" not in (spec.instruction or "")
    reason = "" if success else "13 tries failed: " + "finger_right_link hits shelf/divider_1 " * 8
    return TrialRecord(spec.task, spec.method, spec.ablation, spec.trial, spec.seed, success,
                       "" if success else "motion", "" if success else "plan / (pick juice_bottle l)",
                       reason, spec.planner, 1, 0, 2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.5 + spec.seed % 3,
                       spec.instruction or "")
