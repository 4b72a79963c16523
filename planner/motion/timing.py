"""Time parameterization of a joint path under velocity, acceleration and jerk limits (ruckig).

Each segment of the planned (piecewise-linear, collision-checked) path becomes one rest-to-rest
ruckig profile with phase synchronization, so every joint moves along that straight segment
exactly: the trajectory never leaves the path OMPL checked. Paths are short after
simplification, so the stops at the few vertices cost little.
"""

from __future__ import annotations

import math
from typing import Sequence

from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

from stamp.sim.types import JointTrajectory

Config = tuple[float, ...]


def _segment(a: Config, b: Config, vmax: Sequence[float], amax: Sequence[float], jmax: Sequence[float]) -> Trajectory:
    n = len(a)
    otg = Ruckig(n)
    inp = InputParameter(n)
    inp.current_position = list(a)
    inp.target_position = list(b)
    inp.current_velocity = [0.0] * n
    inp.target_velocity = [0.0] * n
    inp.current_acceleration = [0.0] * n
    inp.target_acceleration = [0.0] * n
    inp.max_velocity = list(vmax)
    inp.max_acceleration = list(amax)
    inp.max_jerk = list(jmax)
    inp.synchronization = Synchronization.Phase
    traj = Trajectory(n)
    result = otg.calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise ValueError(f"ruckig could not time the segment {a} -> {b}: {result}")
    return traj


def time_parameterize(
    names: Sequence[str],
    path: Sequence[Sequence[float]],
    max_velocity: Sequence[float],
    max_acceleration: Sequence[float],
    dt: float = 0.02,
    jerk_factor: float = 10.0,
) -> JointTrajectory:
    """Sample a rest-to-rest, limit-respecting trajectory through ``path`` every ``dt`` seconds.

    :param names: joint names, one per coordinate.
    :param path: waypoints (the first is the current configuration).
    :param max_velocity: per-joint velocity limit (rad/s or m/s).
    :param max_acceleration: per-joint acceleration limit.
    :param jerk_factor: jerk limit = factor * acceleration limit (smooth, not instantaneous ramps).
    """
    pts = [tuple(float(v) for v in q) for q in path]
    if not pts:
        raise ValueError("empty path")
    jmax = [jerk_factor * a for a in max_acceleration]
    times = [0.0]
    positions = [pts[0]]
    t_offset = 0.0
    for a, b in zip(pts, pts[1:]):
        if max(abs(x - y) for x, y in zip(a, b)) < 1e-9:
            continue
        traj = _segment(a, b, max_velocity, max_acceleration, jmax)
        steps = max(1, int(math.ceil(traj.duration / dt)))
        for k in range(1, steps + 1):
            t = traj.duration * k / steps
            pos = traj.at_time(t)[0]
            times.append(t_offset + t)
            positions.append(tuple(float(v) for v in pos))
        positions[-1] = b  # land exactly on the checked vertex
        t_offset += traj.duration
    return JointTrajectory(tuple(names), tuple(times), tuple(positions))
