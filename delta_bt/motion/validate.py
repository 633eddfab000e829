"""Pre-execution validation: nothing reaches a robot without passing these checks.

Joint position limits; velocity and acceleration limits (finite differences of the samples);
the start state within ``START_TOLERANCE`` of the robot's current state; a held container within
the checker's carry tilt; and a collision check of the time-parameterised trajectory against the
collision map, interpolated so that no point of the arm moves more than ``resolution`` (m) between
checked states (the tilt is checked at the same states).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt.motion.checker import REACH, RESOLUTION, MotionChecker
from delta_bt.motion.timing import DEFAULT_ACCELERATION
from delta_bt.types import Contact, JointTrajectory

START_TOLERANCE = 0.01  # rad
VELOCITY_SLACK = 0.01
ACCELERATION_SLACK = 0.05


@dataclass(frozen=True)
class Violation:
    """One reason a trajectory must not run: ``kind`` is position, velocity, acceleration, start, tilt
    or collision; ``index`` the sample (or, for tilts and collisions, the trajectory time in s)."""

    kind: str
    detail: str
    index: float = 0.0
    #: For a collision: the configuration (rad) where it touches and the contact (a viewer shows them).
    q: tuple[float, ...] | None = None
    contact: Contact | None = None


def validate(trajectory: JointTrajectory, checker: MotionChecker, q_current: np.ndarray,
             acceleration: float = DEFAULT_ACCELERATION, resolution: float = RESOLUTION) -> list[Violation]:
    """Every violation found (empty: the trajectory may be executed)."""
    robot = checker.robot
    names = robot.config.arm_joints
    P, t = trajectory.positions, trajectory.times
    found: list[Violation] = []
    deviation = float(np.abs(P[0] - q_current).max())
    if deviation > START_TOLERANCE:
        found.append(Violation("start", f"starts {deviation:.4f} rad from the current state (at most "
                                        f"{START_TOLERANCE} rad)"))
    below, above = robot.lower - 1e-9 > P, robot.upper + 1e-9 < P
    if below.any() or above.any():
        i, j = np.argwhere(below | above)[0]
        found.append(Violation("position", f"{names[j]} = {P[i, j]:.4f} rad outside "
                                           f"[{robot.lower[j]:.4f}, {robot.upper[j]:.4f}]", int(i)))
    dt = np.diff(t)
    velocity = np.diff(P, axis=0) / dt[:, None]
    over = np.abs(velocity) / robot.velocity_limits
    if over.max() > 1.0 + VELOCITY_SLACK:
        i, j = np.unravel_index(int(np.argmax(over)), over.shape)
        found.append(Violation("velocity", f"{names[j]} at {abs(velocity[i, j]):.3f} rad/s over its "
                                           f"{robot.velocity_limits[j]:.4f} rad/s limit", int(i)))
    if len(P) > 2:
        accel = np.diff(velocity, axis=0) / ((dt[1:] + dt[:-1]) / 2)[:, None]
        if np.abs(accel).max() > acceleration * (1.0 + ACCELERATION_SLACK):
            i, j = np.unravel_index(int(np.argmax(np.abs(accel))), accel.shape)
            found.append(Violation("acceleration", f"{names[j]} at {abs(accel[i, j]):.2f} rad/s^2 over the "
                                                   f"{acceleration:.2f} rad/s^2 limit", int(i) + 1))
    states = densify(trajectory.positions, trajectory.times, resolution)
    tipped = first_tipped(states, checker)
    if tipped is not None:
        time, tilt = tipped
        found.append(Violation("tilt", f"the held object tilts {np.degrees(tilt):.0f} deg at t = {time:.3f} s (at "
                                       f"most {np.degrees(checker.carry_tilt):.0f} deg carrying it)", time))
    hit = first_collision(states, checker)
    if hit is not None:
        time, contact, q = hit
        found.append(Violation("collision", f"'{contact.body_a}' hits '{contact.body_b}' at t = {time:.3f} s", time,
                               tuple(float(v) for v in q), contact))
    return found


def densify(positions: np.ndarray, times: np.ndarray, resolution: float = RESOLUTION) -> tuple[np.ndarray, np.ndarray]:
    """Interpolated states such that no joint moves more than ``resolution / REACH`` rad between them."""
    step = resolution / REACH
    counts = np.maximum(1, np.ceil(np.abs(np.diff(positions, axis=0)).max(axis=1) / step).astype(int))
    Q = [positions[:1]]
    T = [times[:1]]
    for i, n in enumerate(counts):
        f = (np.arange(1, n + 1) / n)[:, None]
        Q.append(positions[i] + f * (positions[i + 1] - positions[i]))
        T.append(times[i] + f[:, 0] * (times[i + 1] - times[i]))
    return np.vstack(Q), np.concatenate(T)


def first_tipped(states: tuple[np.ndarray, np.ndarray], checker: MotionChecker):
    """(time in s, tilt in rad) of the first of the interpolated ``states`` (configurations, times:
    :func:`densify`) where the held object tilts past the checker's carry tilt, or None (always
    None without one)."""
    if checker.carry_tilt is None:
        return None
    for q, time in zip(*states):
        tilt = checker.held_tilt(q)
        if tilt > checker.carry_tilt:
            return float(time), tilt
    return None


def first_collision(states: tuple[np.ndarray, np.ndarray], checker: MotionChecker):
    """(time in s, contact, configuration) of the first colliding one of the interpolated ``states``
    (configurations, times: :func:`densify`), or None (states outside the joint limits are reported by the position
    check)."""
    for q, time in zip(*states):
        if not checker.robot.within_limits(q):
            continue
        contacts = checker.contacts(q)
        if contacts:
            return float(time), contacts[0], q
    return None
