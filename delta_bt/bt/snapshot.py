"""Snapshots of a running tree and of its simulated scene, as JSON-ready messages.

One snapshot per tick feeds the execution log (``delta-bt run --log``), the browser viewer and the
terminal view. The schema is documented in the README ("Watching a run"); it follows
py_trees_js's snapshot where that fits (``behaviours`` keyed by id, with ``children`` ids,
``colour`` and a ``data`` table; ``visited_path``; ``blackboard.data`` and
``blackboard.behaviours``) and adds the tick, the run time, the running path, the current action
and the scene (robot configuration, true and estimated object poses, and the motion geometry:
collision boxes, demonstrated and retargeted waypoints, planned path, perceived cloud).
"""

from __future__ import annotations

import time

import numpy as np
import py_trees
from py_trees.common import Status

from delta_bt import geometry as geo
from delta_bt.bt.behaviours import ApplyEffects, Declared, Guard, RetryWithPerturbation, Skill
from delta_bt.bt.replan import ReplanningExecutive

SNAPSHOT_SCHEMA = "delta-bt.snapshot"
LOG_SCHEMA = "delta-bt.run-log"
#: The record ``delta-bt run --log`` ends a finished run's log with: the task check's verdict.
TASK_CHECK_SCHEMA = "delta-bt.task-check"
VERSION = 1
STATUSES = tuple(s.name for s in Status)
#: Most points of the perceived cloud a snapshot carries (evenly subsampled).
CLOUD_POINTS = 4000
#: The scene's motion-geometry layers; a snapshot carries a layer only when it changed.
GEOMETRY_LAYERS = ("collision_boxes", "waypoints", "path", "cloud", "contact")

#: (class, kind, colour) of the node kinds, most specific first; colours as py_trees_js's by type.
_KINDS = (
    (ReplanningExecutive, "executive", "#FF00FF"),
    (RetryWithPerturbation, "retry", "#DDDDDD"),
    (Guard, "guard", "#555555"),
    (Skill, "skill", "#555555"),
    (ApplyEffects, "effects", "#555555"),
    (py_trees.composites.Sequence, "sequence", "#FFA500"),
    (py_trees.composites.Selector, "selector", "#00FFFF"),
    (py_trees.composites.Parallel, "parallel", "#FFFF00"),
    (py_trees.decorators.Decorator, "decorator", "#DDDDDD"),
)
_MISSING = object()
#: The part of an action's template (guard, retried skill, effects) -> the phase it names.
_PHASES = {"guard": "guard", "retry": "skill", "skill": "skill", "effects": "effects"}


def kind_of(node: py_trees.behaviour.Behaviour) -> tuple[str, str]:
    """(kind, colour) of a behaviour: executive, retry, guard, skill, effects, sequence, ... or behaviour."""
    for cls, kind, colour in _KINDS:
        if isinstance(node, cls):
            return kind, colour
    return "behaviour", "#555555"


def json_value(value: object) -> object:
    """A blackboard value as JSON: sets of atoms become sorted lists of lists, arrays lists,
    anything else without a JSON form its ``str``."""
    if isinstance(value, (frozenset, set)):
        return sorted(json_value(v) for v in value)
    if isinstance(value, (tuple, list)):
        return [json_value(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): json_value(v) for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def pose(T: np.ndarray) -> dict[str, list[float]]:
    """A 4x4 transform as ``{"position": [x, y, z] (m), "quat_wxyz": [w, x, y, z]}``."""
    q = geo.matrix_to_quat(T[:3, :3])
    q = -q if q[0] < 0 else q
    return {"position": [round(float(v), 5) for v in T[:3, 3]], "quat_wxyz": [round(float(v), 5) for v in q]}


def _preorder(root: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """The tree's nodes, each before its children (the order of a tick)."""
    nodes, stack = [], [root]
    while stack:
        node = stack.pop()
        nodes.append(node)
        stack.extend(reversed(node.children))
    return nodes


def _is_template(node: py_trees.behaviour.Behaviour) -> bool:
    """An action's template: a sequence whose first child is its guard (see ``compiler``)."""
    return isinstance(node, py_trees.composites.Sequence) and bool(node.children) and isinstance(
        node.children[0], Guard)


class Snapshotter:
    """Builds the snapshot of each tick; remembers the previous one, to mark what changed and to
    carry each motion-geometry layer only in the snapshot where it changed.

    Node ids are short strings, unique within the run (``"1"``, ``"2"``, ...; a replanned tree's
    nodes get new ones). A node whose status, feedback and links did not change keeps the same
    (unchanged) entry object from one snapshot to the next: snapshots must not be modified.

    Args:
        skills: the run's :class:`delta_bt.bt.robot_skills.RobotSkills` (its simulator and memory
            give the scene section), or ``None`` for a tree without a simulated robot.
    """

    def __init__(self, skills=None) -> None:
        self.skills = skills
        self._ids: dict[py_trees.behaviour.Behaviour, str] = {}
        self._entries: dict[py_trees.behaviour.Behaviour, dict] = {}
        self._board: dict[str, tuple[object, object]] = {}  # key -> (value, its JSON form)
        self._poses: dict[tuple[str, str], tuple[bytes, dict]] = {}
        self._geometry: dict[str, object] = {}
        self._action: tuple[str, int, float] | None = None  # (template id, tick, t) when it started

    def _id(self, node: py_trees.behaviour.Behaviour) -> str:
        nid = self._ids.get(node)
        if nid is None:
            nid = self._ids[node] = str(len(self._ids) + 1)
        return nid

    def _entry(self, node: py_trees.behaviour.Behaviour, root: py_trees.behaviour.Behaviour) -> tuple[dict, bool]:
        """(the node's entry, whether it changed since the previous snapshot)."""
        status, feedback = node.status.name, node.feedback_message
        children = [self._id(c) for c in node.children]
        parent = self._id(node.parent) if node.parent is not None and node is not root else None
        attempt = node.failures if isinstance(node, py_trees.decorators.Retry) else None
        old = self._entries.get(node)
        if old is not None and old["status"] == status and old["data"]["Feedback"] == feedback and \
                old["children"] == children and old["parent"] == parent and old.get("attempt") == attempt:
            return old, False
        kind, colour = kind_of(node)
        data = {"Type": f"{type(node).__module__}.{type(node).__qualname__}", "Feedback": feedback}
        entry = {"id": self._id(node), "name": node.name, "status": status, "kind": kind, "colour": colour,
                 "children": children, "parent": parent, "data": data}
        action = getattr(node, "action", None)
        if action is not None and hasattr(action, "args"):
            entry["action"] = [action.name, *action.args]
        if attempt is not None:
            entry["attempt"], entry["attempts"] = attempt, node.num_failures
        if isinstance(node, Declared) and (node.reads or node.writes):
            access = {k: "r" for k in node.reads} | {k: "w" for k in node.writes}
            entry["access"] = access
            data["Blackboard"] = [f"{k} ({a})" for k, a in access.items()]
        self._entries[node] = entry
        return entry, True

    def take(self, root: py_trees.behaviour.Behaviour, tick: int, t: float) -> dict:
        """The snapshot of ``root`` after tick number ``tick``, ``t`` s into the run."""
        nodes = _preorder(root)
        behaviours, visited, changed = {}, [], len(nodes) != len(self._entries)
        for node in nodes:
            entry, new = self._entry(node, root)
            behaviours[entry["id"]] = entry
            changed |= new
            if entry["status"] == "RUNNING" or (new and entry["status"] != "INVALID"):
                visited.append(entry["id"])
        if len(self._entries) > len(nodes):  # a replanned tree: forget the nodes that left
            live = set(nodes)
            self._entries = {n: e for n, e in self._entries.items() if n in live}
        running = self._running_path(root)
        snapshot = {
            "schema": SNAPSHOT_SCHEMA, "version": VERSION, "tick": tick, "t": round(t, 4),
            "timestamp": round(time.time(), 4), "changed": changed, "root": self._id(root),
            "status": root.status.name, "feedback": root.feedback_message,
            "replans": getattr(root, "replans", 0), "failures": list(getattr(root, "failures", ())),
            "behaviours": behaviours, "visited_path": visited, "running_path": running,
            "action": self._current_action(root, nodes, running, tick, t),
            "blackboard": {"data": self._board_data(),
                           "behaviours": {e["id"]: e["access"] for e in behaviours.values() if "access" in e}},
        }
        if self.skills is not None:
            snapshot["scene"] = self._scene()
        return snapshot

    def _board_data(self) -> dict:
        data = {}
        for key, value in py_trees.blackboard.Blackboard.storage.items():
            cached = self._board.get(key)
            if cached is None or cached[0] is not value:
                cached = self._board[key] = (value, json_value(value))
            data[key] = cached[1]
        return data

    def _pose(self, group: str, name: str, T: np.ndarray) -> dict:
        key = T.tobytes()
        cached = self._poses.get((group, name))
        if cached is None or cached[0] != key:
            cached = self._poses[(group, name)] = (key, pose(T))
        return cached[1]

    def _running_path(self, root: py_trees.behaviour.Behaviour) -> list[str]:
        path, node = [], root
        while node is not None and node.status == Status.RUNNING:
            path.append(self._id(node))
            node = next((c for c in node.children if c.status == Status.RUNNING), None)
        return path

    def _current_action(self, root, nodes: list, running: list[str], tick: int, t: float) -> dict | None:
        """The running action, or when none runs the last failed one."""
        by_id = {self._id(n): n for n in nodes}
        template = next((by_id[i] for i in reversed(running) if _is_template(by_id[i])), None)
        if template is None:
            failed = [n for n in nodes if _is_template(n) and n.status == Status.FAILURE]
            template = failed[-1] if failed else None
        if template is None:
            return None
        guard = template.children[0]
        phase = next((c for c in template.children if c.status in (Status.RUNNING, Status.FAILURE)), None)
        deepest = phase
        while deepest is not None and deepest.children:
            deepest = next((c for c in deepest.children if c.status != Status.INVALID), deepest.children[0])
        retry = next((c for c in template.children if isinstance(c, py_trees.decorators.Retry)), None)
        tid = self._id(template)
        if self._action is None or self._action[0] != tid:
            self._action = (tid, tick, t)
        return {"node": tid, "name": guard.action.name, "args": list(guard.action.args),
                "parameters": dict(guard.binding), "status": template.status.name,
                "phase": _PHASES.get(kind_of(phase)[0]) if phase is not None else None,
                # the attempt running, or after the last failure the last one (never past the count)
                "attempt": min(retry.failures, retry.num_failures - 1) if retry is not None else 0,
                "attempts": retry.num_failures if retry is not None else 1,
                "feedback": deepest.feedback_message if deepest is not None else template.feedback_message,
                "since_tick": self._action[1], "since_t": round(self._action[2], 4)}

    def _scene(self) -> dict:
        skills = self.skills
        arm = skills.arm
        scene = {
            "q": [round(float(v), 5) for v in arm.joint_positions()],
            "gripper_width": round(float(arm.gripper_width()), 5),
            "held": skills.memory.held,
            # where the robot holds it: its pose in the tool frame (its estimate is where it was picked)
            "held_in_tool": None if skills.memory.T_tool_held is None else self._pose(
                "held", "tool", skills.memory.T_tool_held),
            "estimated": {n: self._pose("estimated", n, T) for n, T in list(skills.memory.poses.items())},
        }
        geometry = {}
        sources = {"collision_boxes": skills.last_map, "waypoints": skills.last_waypoints,
                   "path": skills.last_trajectory, "cloud": skills.memory.cloud, "contact": skills.last_contact}
        for layer, value in sources.items():
            if self._geometry.get(layer, _MISSING) is not value:
                self._geometry[layer] = value
                geometry[layer] = None if value is None else _ENCODERS[layer](value, skills)
        if geometry:
            scene["geometry"] = geometry
        return scene


def _boxes(cmap, skills) -> list[dict]:
    return [{"center": [round(float(v), 4) for v in b.center], "size": [round(float(v), 4) for v in b.size]}
            for b in cmap.boxes]


def _waypoints(value, skills) -> dict:
    demonstrated, retargeted = value
    return {"demonstrated": [pose(T) for T in demonstrated],
            "retargeted": None if retargeted is None else [pose(T) for T in retargeted]}


def _path(trajectory, skills) -> list[list[float]]:
    robot = skills.robot
    tool = robot.link_poses_batch(trajectory.positions)[robot.config.tool_frame][:, :3, 3]
    return np.round(tool, 4).tolist()


def _cloud(points: np.ndarray, skills) -> list[list[float]]:
    if len(points) > CLOUD_POINTS:
        points = points[np.linspace(0, len(points) - 1, CLOUD_POINTS).astype(int)]
    return np.round(points, 3).tolist()


_ENCODERS = {"collision_boxes": _boxes, "waypoints": _waypoints, "path": _path, "cloud": _cloud,
             "contact": lambda contact, skills: contact}


def log_header(tree_path: str, instruction: str, scene, robot, world: str, stack) -> dict:
    """The first line of an execution log: what ran, in which scene (variation), world and with which
    robot and perception stack (``truth``: the stages that read a simulator's truth, if any)."""
    return {"schema": LOG_SCHEMA, "version": VERSION, "tree_file": str(tree_path), "instruction": instruction,
            "scene": {"source": scene.source, "name": scene.name, "seed": scene.seed,
                      "objects": None if scene.bound is None else list(scene.bound)},
            "world": world,
            "perception": stack.spec.to_dict() | {"truth": stack.spec.truth_stages, "mesh_of": dict(stack.mesh_names)},
            "robot": {"directory": str(robot.directory), "joints": list(robot.config.arm_joints)},
            "started": round(time.time(), 3)}


def task_check_record(success: bool, failure: dict | None) -> dict:
    """The task check's verdict (what ``delta-bt run`` printed), as its log and viewer carry it."""
    return {"schema": TASK_CHECK_SCHEMA, "version": VERSION, "success": success, "failure": failure}


