"""Replaying an execution log (``delta-bt run --log``) in the viewer: ``delta-bt view run.jsonl``.

:class:`RunLog` checks the whole file up front (every line, with the line number and what would be
valid when one is wrong), keeps a small timeline entry per snapshot and where each line starts,
and reads a snapshot again from the file when the page asks for it, so that a long log does not
have to fit in memory twice. :class:`Replay` answers the page's ``/api/timeline`` and
``/api/snapshot`` and moves the 3D scene to the snapshot shown.
"""

from __future__ import annotations

import bisect
import json
from pathlib import Path

from delta_bt.bt.log_codec import PATCH_SCHEMA, apply
from delta_bt.bt.run_end import END_SCHEMA
from delta_bt.bt.snapshot import GEOMETRY_LAYERS, LOG_SCHEMA, SNAPSHOT_SCHEMA, STATUSES, TASK_CHECK_SCHEMA, VERSION
from delta_bt.errors import ConfigError, DeltaBTError
from delta_bt.viz.live import start_servers, stop_servers
from delta_bt.viz.meshcat_process import MeshcatProcess
from delta_bt.viz.scene_drawer import SceneState
from delta_bt.viz.server import ViewerServer
from delta_bt.viz.stream import LatestMessage

_SNAPSHOT_KEYS = ("tick", "t", "root", "status", "behaviours")
_HELP = "see the README, 'Watching a run', for the log's schema"


def _verdict(end: dict) -> dict | None:
    """The badge's verdict from a log's end record: the task check it carries, or the interruption."""
    if end.get("outcome") == "interrupted":
        halt = end.get("halt") or {}
        reason = f"interrupted by {halt.get('signal', 'a stop request')} after {end.get('t', 0):.1f} s"
        return {"success": False, "interrupted": True, "failure": {"node": "interrupted", "reason": reason}}
    return end.get("task_check")


class RunLogError(ConfigError):
    """An execution log that cannot be replayed: names the file, the line and the key."""


class RunLog:
    """An execution log: the header, a timeline entry per snapshot, snapshots read on demand.

    Args:
        path: the JSON Lines file ``delta-bt run --log`` wrote.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.offsets: list[int] = []
        #: For each snapshot, the index of the full snapshot (keyframe) its patches start from.
        self.keyframes: list[int] = []
        self.timeline: list[dict] = []
        self.layer_lines: dict[str, list[int]] = {layer: [] for layer in GEOMETRY_LAYERS}
        self.truncated = False
        self.task_check: dict | None = None  # the verdict a finished run's log ends with
        self.end: dict | None = None  # the log's end record: how the run ended
        try:
            with self.path.open("rb") as handle:
                self._read(handle)
        except OSError as exc:
            raise RunLogError(f"cannot read the log: {exc.strerror}", source=str(path)) from None
        if not self.offsets:
            raise self.error(2, None, "the log has a header but no snapshot (the run never ticked)")

    def _read(self, handle) -> None:
        first = handle.readline()
        if not first.strip():
            raise self.error(1, None, "the log is empty; `delta-bt run TREE --log FILE` writes a header line "
                                      "and one snapshot per tick")
        self.header = self._header(first)
        offset, previous, current, keyframe = len(first), {}, None, 0
        for number, line in enumerate(handle, start=2):
            start, offset = offset, offset + len(line)
            if not line.strip():
                continue
            try:
                snapshot = json.loads(line)
            except ValueError as exc:
                if not line.endswith(b"\n") and not handle.read(1):
                    self.truncated = True  # the run was interrupted mid-line: the lines before stand
                    return
                raise self.error(number, None, f"not JSON ({exc.msg}); each line after the header is one "
                                                "snapshot object") from None
            if isinstance(snapshot, dict) and snapshot.get("schema") == END_SCHEMA:
                self.end = snapshot
                self.task_check = _verdict(snapshot)
                continue
            if isinstance(snapshot, dict) and snapshot.get("schema") == TASK_CHECK_SCHEMA:  # logs before the end record
                self.task_check = snapshot
                continue
            if isinstance(snapshot, dict) and snapshot.get("schema") == PATCH_SCHEMA:
                if current is None or not isinstance(snapshot.get("patch"), dict):
                    raise self.error(number, "patch", "a patch needs a snapshot before it, and a 'patch' mapping")
                try:
                    snapshot = apply(current, snapshot["patch"])
                except (KeyError, TypeError, AttributeError):
                    raise self.error(number, "patch", "the patch does not fit the snapshot before it") from None
            else:
                keyframe = len(self.offsets)
            self._check(snapshot, number)
            current = snapshot
            self.offsets.append(start)
            self.keyframes.append(keyframe)
            self.timeline.append(self._entry(snapshot, previous, number))
            previous = {i: b["status"] for i, b in snapshot["behaviours"].items()}
            for layer in snapshot.get("scene", {}).get("geometry", {}):
                if layer in self.layer_lines:
                    self.layer_lines[layer].append(len(self.offsets) - 1)

    def error(self, line: int, key: str | None, message: str) -> RunLogError:
        return RunLogError(f"{message}; {_HELP}", source=str(self.path), line=line, key=key)

    def _header(self, line: bytes) -> dict:
        try:
            header = json.loads(line)
        except ValueError:
            header = None
        if not isinstance(header, dict) or header.get("schema") != LOG_SCHEMA:
            raise self.error(1, "schema", f"not an execution log: the first line must be a header object with "
                                           f"\"schema\": \"{LOG_SCHEMA}\" (logs from `delta-bt run --log`)")
        if header.get("version") != VERSION:
            raise self.error(1, "version", f"version {header.get('version')!r} is not supported (this is {VERSION})")
        scene = header.get("scene")
        if scene is not None and not (isinstance(scene, dict) and isinstance(scene.get("source"), str)):
            raise self.error(1, "scene", "expected null or {\"source\": SCENE_FILE, \"seed\": N or null, ...}")
        return header

    def _check(self, snapshot: object, line: int) -> None:
        if not isinstance(snapshot, dict) or snapshot.get("schema") != SNAPSHOT_SCHEMA:
            raise self.error(line, "schema", f"expected a snapshot object with \"schema\": \"{SNAPSHOT_SCHEMA}\"")
        for key in _SNAPSHOT_KEYS:
            if key not in snapshot:
                raise self.error(line, key, f"missing; a snapshot has {', '.join(_SNAPSHOT_KEYS)}")
        behaviours = snapshot["behaviours"]
        if not isinstance(behaviours, dict) or snapshot["root"] not in behaviours:
            raise self.error(line, "root", "the root id must be a key of 'behaviours'")
        for nid, node in behaviours.items():
            if not isinstance(node, dict) or node.get("status") not in STATUSES or not isinstance(
                    node.get("children", []), list):
                raise self.error(line, f"behaviours.{nid}", f"expected {{\"name\", \"status\" (one of "
                                  f"{', '.join(STATUSES)}), \"children\": [ids]}}")

    @staticmethod
    def _entry(snapshot: dict, previous: dict, line: int) -> dict:
        behaviours = snapshot["behaviours"]
        failed = [b["name"] for i, b in behaviours.items() if b["status"] == "FAILURE" and previous.get(i) != "FAILURE"
                  and not any(behaviours.get(c, {}).get("status") == "FAILURE" for c in b.get("children", []))]
        action = snapshot.get("action") or {}
        return {"tick": snapshot["tick"], "t": snapshot["t"], "status": snapshot["status"], "failed": failed,
                "action": action.get("name") and f"({' '.join([action['name'], *action.get('args', [])])})",
                "line": line}

    def __len__(self) -> int:
        return len(self.offsets)

    def snapshot(self, index: int) -> dict:
        """The snapshot at ``index`` (0-based, in file order); the last carries the log's verdict
        (``verdict``: the task check the run ended with), when it has one."""
        first = self.keyframes[index]
        with self.path.open("rb") as handle:
            handle.seek(self.offsets[first])
            snapshot = json.loads(handle.readline())
            for k in range(first + 1, index + 1):
                handle.seek(self.offsets[k])
                snapshot = apply(snapshot, json.loads(handle.readline())["patch"])
        if self.task_check is not None and index % len(self.offsets) == len(self.offsets) - 1:
            snapshot["verdict"] = self.task_check
        return snapshot

    def scene_at(self, index: int, snapshot: dict | None = None) -> SceneState | None:
        """The 3D scene at ``index`` (whose ``snapshot`` may be given): that snapshot's robot and
        objects, and each geometry layer from the last snapshot up to it that carried the layer."""
        snapshot = self.snapshot(index) if snapshot is None else snapshot
        if "scene" not in snapshot:
            return None
        state = SceneState()
        state.merge(snapshot["scene"], index)
        for layer, lines in self.layer_lines.items():
            k = bisect.bisect_right(lines, index) - 1
            if k >= 0 and lines[k] != index:
                state.layers[layer] = (lines[k], self.snapshot(lines[k])["scene"]["geometry"][layer])
        return state


class Replay:
    """What the page of ``delta-bt view`` asks: the timeline and the snapshot at an index; each
    snapshot shown also moves the 3D scene (through ``publisher``, when there is one)."""

    def __init__(self, log: RunLog, publisher=None) -> None:
        self.log, self.publisher = log, publisher

    @property
    def count(self) -> int:
        return len(self.log)

    def timeline(self) -> dict:
        return {"count": len(self.log), "truncated": self.log.truncated, "entries": self.log.timeline}

    def seek(self, index: int) -> dict:
        snapshot = self.log.snapshot(index)
        if self.publisher is not None:
            state = self.log.scene_at(index, snapshot)
            if state is not None:
                self.publisher.submit(state)
        scene = snapshot.get("scene")
        if scene is not None and "geometry" in scene:
            snapshot["scene"] = {k: v for k, v in scene.items() if k != "geometry"}
        return snapshot


class ReplayViewer:
    """The page of ``delta-bt view``: an execution log with a timeline, and its 3D scene.

    Args:
        log: the checked log.
        host, port, allow_remote: where to serve (port 0 picks a free one).
        scene: whether to show the 3D scene (needs the log's scene file and robot).
    """

    def __init__(self, log: RunLog, host: str = "127.0.0.1", port: int = 0, allow_remote: bool = False,
                 scene: bool = True) -> None:
        self.log = log
        self.world = _world(log) if scene and log.header.get("scene") is not None else None
        self.replay = Replay(log)
        self.info = {"mode": "replay", "title": f"{log.path.name}: {log.header.get('instruction', '')}",
                     "meshcat_port": None, "header": log.header}
        self.server = ViewerServer(LatestMessage(), self.info, host, port, allow_remote, self.replay)
        self.meshcat = MeshcatProcess(host, allow_remote) if self.world is not None else None

    def start(self) -> ReplayViewer:
        self.replay.publisher = start_servers(self.server, self.meshcat, self.info)
        if self.replay.publisher is not None:
            self.replay.publisher.set_scene(*self.world)
        return self

    @property
    def url(self) -> str:
        return self.server.url

    def close(self) -> None:
        stop_servers(self.server, self.replay.publisher, self.meshcat, 0.0)


def _world(log: RunLog):
    """(scene, robot) of the log's header; a file that cannot be loaded names the header's key."""
    from delta_bt.world.robot_config import Robot
    from delta_bt.world.scene import load_scene

    header = log.header
    try:
        logged = header["scene"]
        scene = load_scene(logged["source"], logged.get("seed"), objects=logged.get("objects"))
    except ConfigError as exc:
        raise log.error(1, "scene.source", f"the logged run's scene cannot be loaded ({exc})") from None
    directory = (header.get("robot") or {}).get("directory") or scene.robot_dir
    try:
        robot = Robot(directory)
    except DeltaBTError as exc:
        raise log.error(1, "robot.directory", f"the logged run's robot cannot be loaded ({exc})") from None
    return scene, robot
