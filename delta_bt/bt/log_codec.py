"""Compact execution logs: a full snapshot now and then, and between them only what changed.

A log line after the header is either a full snapshot (``"schema": "delta-bt.snapshot"``, a
*keyframe*: the first one, then every :data:`KEYFRAME_EVERY` ticks) or a patch
(``{"schema": "delta-bt.snapshot-patch", "patch": P}``) that turns the previous tick's snapshot
into this one's. A patch ``P`` is ``{"=": {key: new value}, "~": {key: P'}, "-": [removed keys]}``
(each part only when not empty): ``=`` replaces a value, ``~`` patches a mapping in place of the
key, ``-`` removes keys. Applying the patches from the last keyframe gives each tick's snapshot
exactly (:func:`apply`), so ``delta-bt view`` replays what the run saw.
"""

from __future__ import annotations

import json

PATCH_SCHEMA = "delta-bt.snapshot-patch"
#: Ticks between full snapshots: a replay seeks from the keyframe before the tick it shows.
KEYFRAME_EVERY = 500


def diff(old: dict, new: dict) -> dict:
    """The patch that turns mapping ``old`` into ``new`` (empty when they are equal)."""
    replace, nested = {}, {}
    for key, value in new.items():
        if key not in old:
            replace[key] = value
            continue
        before = old[key]
        if before is value:
            continue
        if isinstance(before, dict) and isinstance(value, dict):
            inner = diff(before, value)
            if inner:
                nested[key] = inner
        elif before != value or type(before) is not type(value):
            replace[key] = value
    removed = [key for key in old if key not in new]
    patch = {}
    if replace:
        patch["="] = replace
    if nested:
        patch["~"] = nested
    if removed:
        patch["-"] = removed
    return patch


def apply(old: dict, patch: dict) -> dict:
    """``old`` with ``patch`` applied (a new mapping; ``old`` is not changed)."""
    new = {key: value for key, value in old.items() if key not in set(patch.get("-", ()))}
    new.update(patch.get("=", {}))
    for key, inner in patch.get("~", {}).items():
        new[key] = apply(old[key], inner)
    return new


class SnapshotWriter:
    """Writes one snapshot per tick to an open log file: keyframes and patches (module docstring)."""

    def __init__(self, handle, keyframe_every: int | None = None) -> None:
        self.handle = handle
        self.keyframe_every = keyframe_every or KEYFRAME_EVERY
        self._previous: dict | None = None
        self._count = 0

    def write(self, snapshot: dict) -> None:
        """Append ``snapshot`` (not modified afterwards by its maker: see ``Snapshotter``)."""
        if self._previous is None or self._count % self.keyframe_every == 0:
            line = snapshot
        else:
            line = {"schema": PATCH_SCHEMA, "patch": diff(self._previous, snapshot)}
        self.handle.write(json.dumps(line) + "\n")
        self._previous = snapshot
        self._count += 1
