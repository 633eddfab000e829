"""The robot side's hold on the arm: every command passes a cancel token's check, and a halt
stops a running motion at once.

:class:`GuardedArm` wraps a world's :class:`RobotInterface`. While bound to a piece of work's
:class:`delta_bt.cancel.CancelToken`, cancelling that token calls the arm's ``stop()`` in the
cancelling thread (a running ``execute`` returns at its next state) and refuses every later
command of that work, so a skill that is still computing when it is halted never moves the arm.
It also keeps what a halt report needs: whether a motion is running, the end of the last
commanded trajectory, and when the last motion ended.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from delta_bt.cancel import CancelToken
from delta_bt.types import ExecutionResult, GripperResult, JointTrajectory
from delta_bt.world.interfaces import RobotInterface

HALTED = "halted"


class GuardedArm(RobotInterface):
    """``arm`` with cancellation (see the module docstring)."""

    def __init__(self, arm: RobotInterface) -> None:
        self.inner = arm
        self._token: CancelToken | None = None
        self._idle = threading.Condition()
        self._moving = False
        self._frozen = False
        #: Whether a motion was running when the arm was frozen (None: not frozen).
        self.frozen_moving: bool | None = None
        #: The last commanded trajectory's final configuration (rad), None before the first.
        self.commanded_end: np.ndarray | None = None
        #: ``time.perf_counter()`` when the last motion ended (returned), None before the first.
        self.motion_ended: float | None = None

    # -- binding -------------------------------------------------------------------------------
    def bind(self, token: CancelToken) -> Callable[[], None]:
        """Guard the commands with ``token`` until the returned function is called."""
        self._token = token
        forget = token.on_cancel(self.stop)

        def unbind() -> None:
            forget()
            if self._token is token:
                self._token = None
        return unbind

    def freeze(self) -> None:
        """Stop now and refuse every later command (a halted run: Ctrl-C, SIGTERM); the first
        freeze records whether a motion was running (:attr:`frozen_moving`)."""
        with self._idle:
            if not self._frozen:
                self.frozen_moving = self._moving
            self._frozen = True
        self.stop()

    @property
    def halted(self) -> bool:
        """Whether commands are refused: the bound work was cancelled, or the arm is frozen."""
        return self._frozen or (self._token is not None and self._token.is_set())

    @property
    def moving(self) -> bool:
        """Whether an ``execute`` is running."""
        return self._moving

    def wait_still(self, timeout: float) -> bool:
        """Block until no motion runs or ``timeout`` (s) passed; whether the arm is still."""
        with self._idle:
            return self._idle.wait_for(lambda: not self._moving, timeout)

    # -- RobotInterface --------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return self.inner.joint_positions()

    def gripper_width(self) -> float:
        return self.inner.gripper_width()

    def execute(self, trajectory: JointTrajectory) -> ExecutionResult:
        with self._idle:
            if self.halted:
                return ExecutionResult(False, f"{HALTED}: the trajectory was not started")
            self._moving = True
            self.commanded_end = np.array(trajectory.positions[-1], dtype=float)
        try:
            if self.halted:  # cancelled between the check and the start: stop() may have come first
                return ExecutionResult(False, f"{HALTED}: the trajectory was not started")
            return self.inner.execute(trajectory)
        finally:
            with self._idle:
                self._moving = False
                self.motion_ended = time.perf_counter()
                self._idle.notify_all()

    def stop(self) -> None:
        # Only a motion that runs or is starting is stopped: the world's stop() may also end the
        # next execute when it comes before that one starts (the kinematic simulator's does).
        with self._idle:
            if self._moving:
                self.inner.stop()

    def open_gripper(self, width: float | None = None) -> GripperResult:
        if self.halted:
            return GripperResult(self.inner.gripper_width(), False, f"{HALTED}: the gripper was not opened")
        return self.inner.open_gripper(width)

    def close_gripper(self) -> GripperResult:
        if self.halted:
            return GripperResult(self.inner.gripper_width(), False, f"{HALTED}: the gripper was not closed")
        return self.inner.close_gripper()
