"""Grounded plan -> py_trees behaviour tree, one fixed template per action:

    Sequence(action) = [ Guard(preconditions), RetryWithPerturbation(n, skill subtree), ApplyEffects ]

The skill subtree of each action comes from a factory (the real perception and motion skills, or
scripted ones in tests). The plan is a memory sequence of these templates.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees

from delta_bt.bt.behaviours import ApplyEffects, Guard, RetryWithPerturbation
from delta_bt.planning.domain import Domain
from delta_bt.types import GroundAction

SkillFactory = Callable[[GroundAction], py_trees.behaviour.Behaviour]


def action_template(action: GroundAction, domain: Domain, skill: py_trees.behaviour.Behaviour,
                    retries: int = 3) -> py_trees.composites.Sequence:
    """The guarded, retried subtree of one ground action."""
    schema = domain.actions[action.name]
    return py_trees.composites.Sequence(str(action), memory=True, children=[
        Guard(action, schema), RetryWithPerturbation(f"retry {action}", skill, retries), ApplyEffects(action, schema)])


def compile_plan(plan: tuple[GroundAction, ...], domain: Domain, skills: SkillFactory,
                 retries: int = 3) -> py_trees.composites.Sequence:
    """The tree of a grounded plan."""
    templates = []
    for action in plan:
        skill = skills(action)
        skill.action = action  # the skill subtree's action, for the YAML form
        templates.append(action_template(action, domain, skill, retries))
    return py_trees.composites.Sequence("plan", memory=True, children=templates)
