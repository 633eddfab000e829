"""Recovery by replanning: when an action exhausts its retries, plan again from the current
blackboard state and continue with the new plan, a bounded number of times."""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Access, Status

from delta_bt.bt.behaviours import STATE
from delta_bt.planning.domain import Atom
from delta_bt.types import GroundAction

Replanner = Callable[[frozenset[Atom]], "tuple[tuple[GroundAction, ...] | None, str]"]


class ReplanningExecutive(py_trees.decorators.Decorator):
    """Ticks the current plan's tree; on its failure asks ``replan(state)`` for a new plan (or
    ``None`` and a reason), compiles it with ``build`` and goes on, at most ``max_replans`` times.

    Args:
        tree: the first plan's tree.
        build: plan -> tree (the compiler with its skill factory).
        replan: state atoms -> (plan or None, reason).
        observe: state atoms -> the state as the robot knows it (:func:`delta_bt.bt.belief.observed_state`:
            a failed action may have changed the world); the replan starts from it, and so does the
            blackboard's state. Default: the state as it is.
    """

    def __init__(self, tree: py_trees.behaviour.Behaviour, build: Callable[[tuple[GroundAction, ...]],
                 py_trees.behaviour.Behaviour], replan: Replanner, max_replans: int = 2, name: str = "executive",
                 observe: Callable[[frozenset[Atom]], frozenset[Atom]] | None = None):
        super().__init__(name, tree)
        self.build, self.replan, self.max_replans = build, replan, max_replans
        self.observe = observe
        self.replans = 0
        self.board = self.attach_blackboard_client(name=name)
        self.board.register_key(STATE, access=Access.WRITE)
        self.failures: list[str] = []

    def update(self) -> Status:
        status = self.decorated.status
        if status != Status.FAILURE:
            return status
        failing = _failing_leaf(self.decorated)
        self.failures.append(failing)
        if self.replans >= self.max_replans:
            self.feedback_message = f"failed after {self.replans} replan(s): {failing}"
            return Status.FAILURE
        state = self.board.get(STATE)
        if self.observe is not None:
            state = self.observe(state)
            self.board.set(STATE, state)
        plan, reason = self.replan(state)
        if plan is None:
            self.feedback_message = f"replanning failed: {reason} (after: {failing})"
            return Status.FAILURE
        self.replans += 1
        new = self.build(plan)
        new.setup_with_descendants()
        self.decorated.stop(Status.INVALID)
        new.parent = self
        self.decorated = new
        self.children = [new]
        self.feedback_message = f"replanned ({self.replans}/{self.max_replans}) after: {failing}"
        return Status.RUNNING


def _failing_leaf(root: py_trees.behaviour.Behaviour) -> str:
    """'path/to/leaf: feedback' of the deepest failed node."""
    found = root.name
    for node in root.iterate():
        if node.status == Status.FAILURE and not node.children:
            path, parent = [node.name], node.parent
            while parent is not None and parent is not root.parent:
                path.append(parent.name)
                parent = parent.parent
            found = " / ".join(reversed(path)) + (f": {node.feedback_message}" if node.feedback_message else "")
    return found
