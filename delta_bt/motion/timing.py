"""Time parameterisation of joint paths within velocity and acceleration limits.

Each segment of a piecewise-linear joint path is run with a synchronised trapezoidal velocity
profile that starts and ends at rest: the path is followed exactly (no corner cutting), every
joint stays within ``velocity_fraction`` of its velocity limit and within the acceleration limit.
"""

from __future__ import annotations

import itertools

import numpy as np

from delta_bt.types import JointTrajectory

#: The Gen3's joint acceleration limit used when none is given (rad/s^2). The published
#: kinematic table has none; 2 rad/s^2 reaches the 0.87 rad/s limit in 0.44 s.
DEFAULT_ACCELERATION = 2.0


def _segment_profile(length: float, v_max: float, a_max: float) -> tuple[float, float, float]:
    """(accel time, cruise time, peak speed) of a rest-to-rest trapezoid over ``length``."""
    t_acc = v_max / a_max
    if a_max * t_acc**2 >= length:  # triangle: never reaches v_max
        t_acc = np.sqrt(length / a_max)
        return t_acc, 0.0, a_max * t_acc
    return t_acc, (length - a_max * t_acc**2) / v_max, v_max


def time_parameterize(path: np.ndarray, velocity_limits: np.ndarray, acceleration: float = DEFAULT_ACCELERATION,
                      velocity_fraction: float = 0.9, dt: float = 0.01) -> JointTrajectory:
    """Rest-to-rest trapezoidal timing of ``path`` (K, dof; rad), sampled every ``dt`` (s)."""
    path = np.asarray(path, dtype=float)
    times, samples = [0.0], [path[0]]
    t0 = 0.0
    for a, b in itertools.pairwise(path):
        delta = b - a
        span = np.abs(delta)
        if span.max() < 1e-12:
            continue
        # Scale the path parameter s in [0, 1]: joint j moves span_j * s.
        v_s = float(np.min(velocity_fraction * velocity_limits[span > 0] / span[span > 0]))
        a_s = float(np.min(acceleration / span[span > 0]))
        t_acc, t_cruise, v_peak = _segment_profile(1.0, v_s, a_s)
        duration = 2 * t_acc + t_cruise
        n = max(2, int(np.ceil(duration / dt)) + 1)
        for t in np.linspace(0.0, duration, n)[1:]:
            if t < t_acc:
                s = 0.5 * a_s * t**2
            elif t < t_acc + t_cruise:
                s = 0.5 * a_s * t_acc**2 + v_peak * (t - t_acc)
            else:
                r = duration - t
                s = 1.0 - 0.5 * a_s * r**2
            times.append(t0 + t)
            samples.append(a + min(1.0, s) * delta)
        t0 += duration
    if len(times) == 1:  # nothing moves: hold for one sample
        times.append(dt)
        samples.append(path[-1])
    return JointTrajectory(np.array(times), np.array(samples))


def simplify_path(path: np.ndarray, tolerance: float = 0.002) -> np.ndarray:
    """Drop waypoints (K, dof) that lie within ``tolerance`` (rad, per joint) of the straight joint
    line between their neighbours kept (Douglas-Peucker), so timing stops only at real corners."""
    path = np.asarray(path, dtype=float)
    if len(path) <= 2:
        return path
    keep = np.zeros(len(path), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(path) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        s = np.linspace(0.0, 1.0, j - i + 1)[1:-1, None]
        deviation = np.abs(path[i + 1:j] - (path[i] + s * (path[j] - path[i]))).max(axis=1)
        k = int(np.argmax(deviation))
        if deviation[k] > tolerance:
            keep[i + 1 + k] = True
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return path[keep]
