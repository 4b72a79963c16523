"""Shared planning steps of the behaviors: joint queries, Cartesian straight moves, results.

A behavior produces :class:`MotionResult`: ordered :class:`Step` s (a joint trajectory, a gripper
command, a wait) plus its planning time, its collision checks and, on failure, the reason. Every
OMPL query is recorded as a :class:`Query` so the benchmark can report planner success rates.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Protocol, Sequence

from planner.motion.geometry import lerp, slerp
from planner.motion.ompl_backend import JointSpace, PathResult, PlanOptions, plan_joints
from planner.motion.timing import time_parameterize
from sim.types import JointTrajectory

Config = tuple[float, ...]

# failure reasons (the words; the state machine shows them)
NO_IK = "no IK solution"
NO_PATH = "no path within the time limit"
GOAL_COLLISION = "goal in collision"
NOT_HELD = "object not held"


@dataclass(frozen=True)
class Step:
    """One executable piece: ``move`` (a trajectory), ``open_hand``/``close_hand``, or ``wait``."""

    kind: str
    trajectory: JointTrajectory | None = None
    hand: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class Query:
    """One planner call: its status (exact, straight, timeout, ...), time and collision checks."""

    status: str
    seconds: float
    checks: int

    @property
    def ok(self) -> bool:
        return self.status in ("exact", "straight")


@dataclass(frozen=True)
class MotionResult:
    """What a behavior planned: ok, the steps to execute, planning time, reason, checks."""

    ok: bool
    behavior: str
    steps: tuple[Step, ...] = ()
    planning_time: float = 0.0
    reason: str = ""
    checks: int = 0
    queries: tuple[Query, ...] = ()
    candidates: int = 0  # goal candidates considered
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def trajectories(self) -> tuple[JointTrajectory, ...]:
        return tuple(s.trajectory for s in self.steps if s.trajectory is not None)

    @property
    def trajectory(self) -> JointTrajectory | None:
        """The first joint trajectory (most behaviors have one main motion)."""
        t = self.trajectories
        return t[0] if t else None

    @property
    def duration(self) -> float:
        return sum(s.trajectory.duration if s.trajectory else s.seconds for s in self.steps)


class Ctx(Protocol):
    """What behaviors need from the simulated robot (implemented over sim.world.World)."""

    def joint_positions(self, names: Sequence[str]) -> Config: ...
    def space(self, names: Sequence[str]) -> JointSpace: ...
    def velocity(self, names: Sequence[str]) -> tuple[float, ...]: ...
    def ik(self, hand: str, pos: Sequence[float], orn: Sequence[float] | None, seeds: Sequence[Sequence[float]] = (), use_waist: bool = False, quick: bool = False) -> Config | None: ...
    def tool_pose(self, hand: str) -> tuple[tuple[float, ...], tuple[float, ...]]: ...
    def shoulder(self, hand: str) -> tuple[float, ...]: ...
    def home(self, names: Sequence[str]) -> Config: ...
    def assume(self, names: Sequence[str], q: Sequence[float], holding: Mapping[str, str]) -> Any: ...
    def validity(self, names: Sequence[str], held: Sequence[str] = (), ignore: Sequence[str] = ()) -> Any: ...
    def tool_pose_at(self, hand: str, names: Sequence[str], q: Sequence[float]) -> tuple[tuple[float, ...], tuple[float, ...]]: ...
    def object_pose_at(self, name: str, hand: str, names: Sequence[str], q: Sequence[float]) -> tuple[tuple[float, ...], tuple[float, ...]]: ...


class Recorder:
    """Collects queries, checks and time while a behavior plans."""

    def __init__(self, behavior: str, opts: PlanOptions) -> None:
        self.behavior = behavior
        self.opts = opts
        self.t0 = time.perf_counter()
        self.queries: list[Query] = []
        self.checks = 0
        self.candidates = 0

    def add(self, res: PathResult) -> PathResult:
        self.queries.append(Query(res.status, res.planning_time, res.checks))
        self.checks += res.checks
        return res

    def fail(self, reason: str, **details: Any) -> MotionResult:
        return MotionResult(False, self.behavior, (), time.perf_counter() - self.t0, reason, self.checks,
                            tuple(self.queries), self.candidates, details)

    def done(self, steps: Sequence[Step], **details: Any) -> MotionResult:
        return MotionResult(True, self.behavior, tuple(steps), time.perf_counter() - self.t0, "", self.checks,
                            tuple(self.queries), self.candidates, details)


def plan_path(ctx: Ctx, rec: Recorder, names: Sequence[str], valid: Any, start: Config, goals: Sequence[Config], query: int = 0) -> PathResult:
    """One OMPL query (seeded per behavior and query index), recorded."""
    opts = rec.opts
    seeded = replace(opts, seed=opts.seed * 101 + query)
    with valid.preserved():
        return rec.add(plan_joints(ctx.space(names), valid, start, goals, seeded))


def check_segments(valid: Any, path: Sequence[Config], step: float = 0.01) -> bool:
    """Every segment of ``path`` collision-free at joint spacing ``step`` (rad)."""
    with valid.preserved():
        for a, b in zip(path, path[1:]):
            n = max(1, int(math.ceil(math.dist(a, b) / step)))
            for k in range(1, n + 1):
                if not valid(lerp(a, b, k / n)):
                    return False
    return True


def cartesian_path(ctx: Ctx, hand: str, names: Sequence[str], q0: Config, pose0: tuple[Sequence[float], Sequence[float]],
                   pose1: tuple[Sequence[float], Sequence[float]], n: int = 6, use_waist: bool = False) -> list[Config] | None:
    """Joint waypoints moving the tool on a straight line (and slerped orientation) pose0 -> pose1."""
    path = [q0]
    for k in range(1, n + 1):
        t = k / n
        pos = lerp(pose0[0], pose1[0], t)
        orn = slerp(pose0[1], pose1[1], t)
        q = ctx.ik(hand, pos, orn, seeds=[path[-1]], use_waist=use_waist)
        if q is None:
            return None
        if max(abs(a - b) for a, b in zip(q, path[-1])) > 0.6:  # a branch flip is not a straight move
            return None
        path.append(q)
    return path


def timed(ctx: Ctx, names: Sequence[str], path: Sequence[Config], vel: Sequence[float], acc_factor: float = 2.0, slow: float = 1.0) -> Step:
    """A move step: the path timed under the joints' velocity limits (scaled by ``slow``)."""
    v = [max(1e-3, x * slow) for x in vel]
    return Step("move", time_parameterize(names, path, v, [acc_factor * x for x in v]))
