"""Behaviours of the executive, following py_trees' lifecycle: ``setup`` once (heavy work),
``initialise`` per run, ``update`` per tick, ``terminate`` exactly once when a run ends.

Blackboard keys (each behaviour declares what it reads and writes, and :func:`check_keys`
verifies a tree against them before its first tick):

* ``/plan/state``: frozenset of PDDL atoms, the symbolic robot and world state;
* ``/motion/attempt``: the current attempt (0, 1, ...) of the action being retried, which picks
  the object-pose perturbation of the motion planner.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future

import py_trees
from py_trees.common import Access, Status

from delta_bt.cancel import CancelToken
from delta_bt.planning.domain import ActionSchema, atom_text, substitute
from delta_bt.types import GroundAction

STATE = "/plan/state"
ATTEMPT = "/motion/attempt"


class Declared(py_trees.behaviour.Behaviour):
    """A behaviour with declared blackboard keys (``reads``, ``writes``)."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.board = self.attach_blackboard_client(name=name)
        for key in self.reads:
            self.board.register_key(key, access=Access.READ)
        for key in self.writes:
            self.board.register_key(key, access=Access.WRITE)


class Guard(Declared):
    """SUCCESS when the action's preconditions hold in ``/plan/state``, else FAILURE naming them."""

    reads = (STATE,)

    def __init__(self, action: GroundAction, schema: ActionSchema) -> None:
        super().__init__(f"guard {action}")
        self.action, self.schema = action, schema
        self.binding = dict(zip((p for p, _ in schema.parameters), action.args))

    def update(self) -> Status:
        state = self.board.get(STATE)
        needed = (substitute(t, self.binding) for t in self.schema.precondition)
        unmet = [atom for atom in needed if atom not in state]
        if unmet:
            self.feedback_message = "unmet precondition " + ", ".join(atom_text(a) for a in unmet)
            return Status.FAILURE
        self.feedback_message = "preconditions hold"
        return Status.SUCCESS


class ApplyEffects(Declared):
    """Applies the action's effects to ``/plan/state``."""

    reads = (STATE,)
    writes = (STATE,)

    def __init__(self, action: GroundAction, schema: ActionSchema) -> None:
        super().__init__(f"effects {action}")
        self.action, self.schema = action, schema
        self.binding = dict(zip((p for p, _ in schema.parameters), action.args))

    def update(self) -> Status:
        state = self.board.get(STATE)
        delete = {substitute(t, self.binding) for t in self.schema.delete}
        add = {substitute(t, self.binding) for t in self.schema.add}
        self.board.set(STATE, frozenset((state - delete) | add))
        self.feedback_message = f"applied the effects of {self.action}"
        return Status.SUCCESS


class Skill(Declared):
    """A leaf whose work (perception, planning, motion) runs off the tick thread.

    ``work(cancelled, attempt)`` returns ``(ok, reason)``; ``cancelled`` is a
    :class:`delta_bt.cancel.CancelToken` that :meth:`terminate` sets when the leaf is halted, and the
    work should return early once it is set (the robot skills stop the arm at once).
    ``update`` returns RUNNING until the work is done, so a tick never blocks on it.
    """

    reads = (ATTEMPT,)

    def __init__(self, name: str, work: Callable[[CancelToken, int], tuple[bool, str]]) -> None:
        super().__init__(name)
        self.work = work
        self._future: Future | None = None
        self._cancel = CancelToken()
        self._running = False
        self.terminations = 0

    def initialise(self) -> None:
        self._running = True
        self._cancel = CancelToken()
        attempt = self.board.get(ATTEMPT) if self.board.exists(ATTEMPT) else 0
        self._future = _in_thread(self.name, self.work, self._cancel, attempt)

    def update(self) -> Status:
        if not self._future.done():
            self.feedback_message = "working"
            return Status.RUNNING
        try:
            ok, reason = self._future.result()
        except Exception as exc:  # a skill's failure must not crash the executive
            ok, reason = False, f"{type(exc).__name__}: {exc}"
        self.feedback_message = reason
        return Status.SUCCESS if ok else Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if not self._running:  # a reset after the run already ended: not a second end of that run
            return
        self._running = False
        self.terminations += 1
        if new_status == Status.INVALID:  # interrupted: stop the work (and with it any motion)
            self._cancel.set()


def _in_thread(name: str, work: Callable, *args) -> Future:
    """``work(*args)`` in a new daemon thread: a halted skill that is still computing (its motion
    already stopped, its commands refused) never keeps the process from exiting."""
    future: Future = Future()
    future.set_running_or_notify_cancel()

    def run() -> None:
        try:
            future.set_result(work(*args))
        except BaseException as exc:  # handed to update(), which reports it as the leaf's failure
            future.set_exception(exc)

    threading.Thread(target=run, name=name, daemon=True).start()
    return future


class RetryWithPerturbation(py_trees.decorators.Retry):
    """py_trees' Retry that also counts attempts on ``/motion/attempt``, so that every retry plans
    with the next object-pose perturbation."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, num_failures: int) -> None:
        super().__init__(name, child, num_failures)
        self.board = self.attach_blackboard_client(name=name)
        self.board.register_key(ATTEMPT, access=Access.WRITE)

    def initialise(self) -> None:
        super().initialise()
        self.board.set(ATTEMPT, 0)

    def update(self) -> Status:
        status = super().update()
        if self.decorated.status == Status.FAILURE and status == Status.RUNNING:
            self.board.set(ATTEMPT, self.failures)
        return status


def check_keys(root: py_trees.behaviour.Behaviour, initial: set[str]) -> list[str]:
    """Problems with the tree's declared keys: a key read before anything (or the initial
    blackboard) provides it."""
    available = set(initial)
    problems = []
    for node in root.iterate():
        for key in getattr(node, "reads", ()):
            if key not in available and key != ATTEMPT:
                problems.append(f"'{node.name}' reads '{key}', which nothing before it writes")
        available |= set(getattr(node, "writes", ()))
        if isinstance(node, RetryWithPerturbation):
            available.add(ATTEMPT)
    return problems
