"""The YAML tree format (see ``trees/README.md``): a compiled tree, written out and read back.

Node types come from :data:`NODE_TYPES` (never imported by name from a file). A file names the
scene and databases it was compiled for, the blackboard's initial values and the tree::

    format: delta-bt tree
    version: 1
    instruction: Place the beaker from the shelf onto the coaster.
    scene: config/scenes/tight_shelf.yaml
    seed: null
    databases: {trajectories: default}
    blackboard: {/plan/state: [[facing, home], [handempty], ...]}
    tree:
      type: sequence
      name: plan
      children:
        - type: sequence
          name: (pick beaker shelf)
          children:
            - {type: guard, action: [pick, beaker, shelf]}
            - type: retry
              attempts: 3
              child: {type: skill, action: [pick, beaker, shelf]}
            - {type: effects, action: [pick, beaker, shelf]}
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import py_trees
import yaml

from delta_bt import config
from delta_bt.bt.behaviours import STATE, ApplyEffects, Guard, RetryWithPerturbation, Skill
from delta_bt.bt.skill_table import SKILLS, unskilled
from delta_bt.errors import ConfigError
from delta_bt.files import write_text_atomic
from delta_bt.planning.domain import RESULT_PREDICATES, Domain
from delta_bt.types import GroundAction

FORMAT = "delta-bt tree"
VERSION = 1


class TreeError(ConfigError):
    """A tree file that cannot be loaded: names the file, line and key."""


@dataclass
class TreeFile:
    """A tree with what it was compiled for."""

    tree: py_trees.behaviour.Behaviour
    instruction: str = ""
    scene: str = ""
    seed: int | None = None
    databases: dict = field(default_factory=dict)
    blackboard: dict = field(default_factory=dict)
    #: The perception stack the tree asks for (:class:`delta_bt.bt.perception_stack.PerceptionSpec`'s
    #: fields; those left out take their defaults, command-line options override them).
    perception: dict = field(default_factory=dict)
    #: The instruction's goal: the domain's atoms the planner backend gave with its skeleton, which
    #: a run is judged by (empty: the scene's task family judges it).
    goal: frozenset = frozenset()


def _action_of(node: py_trees.behaviour.Behaviour) -> list[str]:
    return [node.action.name, *node.action.args]


def to_data(node: py_trees.behaviour.Behaviour) -> dict:
    """The YAML form of a (sub)tree."""
    if isinstance(node, Guard):
        return {"type": "guard", "action": _action_of(node)}
    if isinstance(node, ApplyEffects):
        return {"type": "effects", "action": _action_of(node)}
    if isinstance(node, RetryWithPerturbation):
        return {"type": "retry", "attempts": node.num_failures, "child": to_data(node.decorated)}
    if isinstance(node, Skill):
        return {"type": "skill", "action": [node.action.name, *node.action.args]}
    if isinstance(node, py_trees.composites.Sequence):
        return {"type": "sequence", "name": node.name, "children": [to_data(c) for c in node.children]}
    raise TypeError(f"no YAML form for {type(node).__name__}")  # a programming error


def dump(tree_file: TreeFile, path: str | Path) -> Path:
    """Write a tree file (atomically)."""
    blackboard = {k: sorted(list(a) for a in v) if k == STATE else v for k, v in tree_file.blackboard.items()}
    data = {"format": FORMAT, "version": VERSION, "instruction": tree_file.instruction, "scene": tree_file.scene,
            "seed": tree_file.seed, **({"goal": sorted(list(a) for a in tree_file.goal)} if tree_file.goal else {}),
            "databases": tree_file.databases, "blackboard": blackboard, "tree": to_data(tree_file.tree)}
    if tree_file.perception:
        data = {**{k: v for k, v in data.items() if k != "tree"}, "perception": tree_file.perception,
                "tree": data["tree"]}
    return write_text_atomic(path, yaml.safe_dump(data, sort_keys=False, width=120, default_flow_style=None))


class _Loader:
    def __init__(self, doc: config.YamlDoc, domain: Domain, skills: Callable[[GroundAction], Skill]) -> None:
        self.doc, self.domain, self.skills = doc, domain, skills

    def error(self, path: tuple, message: str) -> TreeError:
        return self.doc.error(path, message, TreeError)

    def action(self, value: object, path: tuple) -> GroundAction:
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(path, "expected an action as a list of names, e.g. [pick, cola, shelf]")
        schema = self.domain.actions.get(value[0])
        if schema is None:
            raise self.error(path, f"unknown action '{value[0]}'; the domain's actions: "
                                   f"{', '.join(sorted(self.domain.actions))}")
        if len(value) - 1 != len(schema.parameters):
            raise self.error(path, f"'{value[0]}' takes {len(schema.parameters)} arguments "
                                   f"({', '.join(p for p, _ in schema.parameters)}), got {len(value) - 1}")
        return GroundAction(value[0], tuple(value[1:]))

    def node(self, data: object, path: tuple) -> py_trees.behaviour.Behaviour:
        if not isinstance(data, dict) or "type" not in data:
            raise self.error(path, f"expected a node with a 'type' (one of {', '.join(sorted(NODE_TYPES))})")
        kind = data["type"]
        if kind not in NODE_TYPES:
            raise self.error(path + ("type",), f"unknown node type '{kind}'; valid: {', '.join(sorted(NODE_TYPES))}")
        keys, build = NODE_TYPES[kind]
        unknown = [k for k in data if k not in keys and k != "type"]
        if unknown:
            raise self.error(path + (unknown[0],), f"unknown key for a {kind} node; valid: {', '.join(keys)}")
        missing = [k for k in keys if k not in data and k != "name"]
        if missing:
            raise self.error(path + (missing[0],), f"a {kind} node needs '{missing[0]}'")
        return build(self, data, path)


def _sequence(loader: _Loader, data: dict, path: tuple):
    children = data["children"]
    if not isinstance(children, list):
        raise loader.error(path + ("children",), "expected a list of nodes")
    nodes = [loader.node(c, path + ("children", i)) for i, c in enumerate(children)]
    return py_trees.composites.Sequence(str(data.get("name", "sequence")), memory=True, children=nodes)


def _guard(loader: _Loader, data: dict, path: tuple):
    action = loader.action(data["action"], path + ("action",))
    return Guard(action, loader.domain.actions[action.name])


def _effects(loader: _Loader, data: dict, path: tuple):
    action = loader.action(data["action"], path + ("action",))
    return ApplyEffects(action, loader.domain.actions[action.name])


def _retry(loader: _Loader, data: dict, path: tuple):
    attempts = data["attempts"]
    if isinstance(attempts, bool) or not isinstance(attempts, int) or attempts < 1:
        raise loader.error(path + ("attempts",), f"expected a positive integer, got {attempts!r}")
    child = loader.node(data["child"], path + ("child",))
    return RetryWithPerturbation(f"retry {getattr(child, 'action', child.name)}", child, attempts)


def _skill(loader: _Loader, data: dict, path: tuple):
    action = loader.action(data["action"], path + ("action",))
    if unskilled([action.name]):
        raise loader.error(path + ("action",), f"no robot skill carries out '{action.name}'; the actions with "
                                               f"skills: {', '.join(sorted(SKILLS))}")
    skill = loader.skills(action)
    skill.action = action
    return skill


#: type -> (keys, builder). Feeds the loader and its error messages.
NODE_TYPES: dict[str, tuple[tuple[str, ...], Callable]] = {
    "sequence": (("name", "children"), _sequence),
    "guard": (("action",), _guard),
    "effects": (("action",), _effects),
    "retry": (("attempts", "child"), _retry),
    "skill": (("action",), _skill),
}


def load(path: str | Path, domain: Domain, skills: Callable[[GroundAction], Skill]) -> TreeFile:
    """Read a tree file; errors name the file, line and key."""
    doc = config.read_yaml(path)
    data = doc.data
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise doc.error(("format",), f"not a tree file (expected format: {FORMAT})", TreeError)
    if data.get("version") != VERSION:
        raise doc.error(("version",), f"version {data.get('version')!r} is not supported (this is {VERSION})",
                        TreeError)
    valid = {"format", "version", "instruction", "scene", "seed", "goal", "databases", "blackboard", "perception",
             "tree"}
    unknown = [k for k in data if k not in valid]
    if unknown:
        raise doc.error((unknown[0],), f"unknown key; valid: {', '.join(sorted(valid))}", TreeError)
    if "tree" not in data:
        raise doc.error(("tree",), "missing the tree", TreeError)
    tree = _Loader(doc, domain, skills).node(data["tree"], ("tree",))
    blackboard = dict(data.get("blackboard") or {})
    if STATE in blackboard:
        try:
            blackboard[STATE] = frozenset(tuple(str(v) for v in atom) for atom in blackboard[STATE])
        except TypeError:
            raise doc.error(("blackboard", STATE), "expected a list of atoms, e.g. [[facing, home]]",
                            TreeError) from None
    return TreeFile(tree, str(data.get("instruction", "")), str(data.get("scene", "")), data.get("seed"),
                    dict(data.get("databases") or {}), blackboard, perception_block(doc), _goal(doc, domain))


def _goal(doc: config.YamlDoc, domain: Domain) -> frozenset:
    """The tree file's ``goal``: a list of the domain's atoms, each a list ``[predicate, arg, ...]``."""
    value = doc.data.get("goal")
    if value is None:
        return frozenset()
    example = "e.g. [[at, beaker, coaster], [handempty]]"
    if not isinstance(value, list):
        raise doc.error(("goal",), f"expected a list of atoms, {example}", TreeError)
    atoms = []
    for i, atom in enumerate(value):
        if not (isinstance(atom, list) and atom and all(isinstance(v, str) for v in atom)):
            raise doc.error(("goal", i), f"expected an atom [predicate, argument, ...], {example}", TreeError)
        arity = domain.predicates.get(atom[0], RESULT_PREDICATES.get(atom[0]))
        if arity is None:
            raise doc.error(("goal", i), f"unknown predicate '{atom[0]}'; the domain's: "
                            f"{', '.join(sorted(domain.predicates))}; result conditions: "
                            f"{', '.join(RESULT_PREDICATES)}", TreeError)
        if len(atom) - 1 != len(arity):
            raise doc.error(("goal", i), f"'{atom[0]}' takes {len(arity)} argument(s), not {len(atom) - 1}",
                            TreeError)
        atoms.append(tuple(atom))
    return frozenset(atoms)


def perception_block(doc: config.YamlDoc) -> dict:
    """A tree file's ``perception`` mapping, checked: every key a stage of the stack, every value one
    of that stage's names (errors name the file, line and key)."""
    from delta_bt.bt.perception_stack import PerceptionSpec
    from delta_bt.errors import UnknownNameError

    block = doc.data.get("perception") if isinstance(doc.data, dict) else None
    if block is None:
        return {}
    if not isinstance(block, dict):
        raise doc.error(("perception",), "expected a mapping, e.g. {depth: sim_learned_stereo, segmenter: "
                                         "sim_open_vocab}", TreeError)
    stages = [f.name for f in dataclasses.fields(PerceptionSpec)]
    for key, value in block.items():
        if key not in stages:
            raise doc.error(("perception", key), f"unknown stage; valid: {', '.join(stages)}", TreeError)
        try:
            PerceptionSpec(**{key: value})
        except (UnknownNameError, ValueError, TypeError) as exc:
            raise doc.error(("perception", key), str(exc), TreeError) from None
    return dict(block)


def same_tree(a: py_trees.behaviour.Behaviour, b: py_trees.behaviour.Behaviour) -> bool:
    """Whether two trees have the same structure, node types and parameters."""
    return to_data(a) == to_data(b)
