"""OMPL behind one module (the only ompl importer): joint-space and SE(2) path planning.

The planner sees only a validity function and bounds (STYLE.md §5). Joint spaces are
``RealVectorStateSpace`` over the joints of a robot group (one arm, both arms, with or without the
waist); the base is an ``SE2StateSpace``. Each query reseeds OMPL's RNG first, so a trial is
repeatable (OMPL logs that reseeding is "not deterministic"; measured here it is, so its log is
silenced for that call). Paths come back as plain tuples.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

Config = tuple[float, ...]
Validity = Callable[[Sequence[float]], bool]

ou.setLogLevel(ou.LOG_NONE)


@dataclass(frozen=True)
class JointSpace:
    """The joints one planning query moves and their limits."""

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    @property
    def extent(self) -> float:
        return math.sqrt(sum((u - lo) ** 2 for lo, u in zip(self.lower, self.upper)))


@dataclass(frozen=True)
class PlanOptions:
    """How to plan: planner, budget, straight-line try, simplification, check resolution."""

    planner: str = "rrtconnect"  # a key of PLANNERS
    time_limit: float = 0.5  # s, the planner's budget for one query on an unloaded machine (see max_checks)
    max_checks: int = 0  # the budget in validity checks (0: time_limit x CHECKS_PER_S); stops the planner
    straight_first: bool = True  # try the straight segment start -> goal before sampling
    simplify: str = "reduce"  # none | reduce (reduceVertices) | shortcut (+ shortcutPath) | full
    resolution: float = 0.0025  # motion check step as a fraction of the space's extent
    seed: int = 0
    cost_threshold: float = 0.0  # RRT*: stop once the path is at most this long (0 = run the budget)


@dataclass(frozen=True)
class PathResult:
    """A planning outcome: ``status`` is exact, straight, start_invalid, start_off_limits, goal_invalid or timeout."""

    ok: bool
    path: tuple[Config, ...]
    planning_time: float
    status: str
    checks: int

    @property
    def reason(self) -> str:
        return {
            "start_invalid": "start in collision",
            "start_off_limits": "start outside the joint limits",
            "goal_invalid": "goal in collision",
            "timeout": "no path within the time limit",
        }.get(self.status, "")


# A sampling planner stops after a number of validity checks, not after a number of seconds: on a
# loaded machine a time limit cut the same seeded query short (a trial failed in a batch and
# passed alone). The checks a second buys here unloaded turn time limits into check budgets; the
# wall clock still stops a query at WALL_FACTOR x its time limit, so nothing hangs.
CHECKS_PER_S = 4000
WALL_FACTOR = 6.0
# A joint the sim holds against its limit reads a hair past it (right_j4 at 2.5 + 1e-5 after a
# relocation); OMPL drops a start outside the space's bounds without a word and times out at once.
# A start this near the limits is planned from as if on them; one further off is said to be off.
LIMIT_SLACK_RAD = 0.02


def check_budget(opts: "PlanOptions") -> int:
    """The validity checks a sampling planner may spend on one query."""
    return opts.max_checks if opts.max_checks > 0 else max(50, int(opts.time_limit * CHECKS_PER_S))


def _solve(ss: og.SimpleSetup, counter: "_Counter", opts: "PlanOptions") -> None:
    budget = check_budget(opts)
    spent = ob.PlannerTerminationCondition(lambda: counter.n >= budget)
    wall = ob.timedPlannerTerminationCondition(opts.time_limit * WALL_FACTOR)
    ss.solve(ob.plannerOrTerminationCondition(spent, wall))


def _rrtconnect(si: ob.SpaceInformation) -> ob.Planner:
    return og.RRTConnect(si)


def _rrtstar(si: ob.SpaceInformation) -> ob.Planner:
    return og.RRTstar(si)


def _rrt(si: ob.SpaceInformation) -> ob.Planner:
    return og.RRT(si)


PLANNERS: dict[str, Callable[[ob.SpaceInformation], ob.Planner]] = {
    "rrtconnect": _rrtconnect,
    "rrtstar": _rrtstar,
    "rrt": _rrt,
}


def seed(value: int) -> None:
    """Seed OMPL's RNG (call before creating planners); its reseed warning is silenced."""
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(value) + 1)  # OMPL treats seed 0 as "pick one"


class _Counter:
    """Counts validity calls and turns OMPL states into plain tuples for the user's function."""

    def __init__(self, valid: Validity, to_tuple: Callable[[ob.State], Config]) -> None:
        self.valid = valid
        self.to_tuple = to_tuple
        self.n = 0

    def __call__(self, state: ob.State) -> bool:
        self.n += 1
        return bool(self.valid(self.to_tuple(state)))


def _check_straight(valid: Validity, a: Config, b: Config, step: float, counter: list[int]) -> bool:
    """Check the segment a-b at spacing ``step``, coarse-to-fine (bisection order) to fail fast."""
    dist = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    n = max(1, int(math.ceil(dist / step)))
    order: list[int] = []
    seen = set()
    k = n
    while k >= 1:
        for i in range(k, n, k):
            if i not in seen:
                seen.add(i)
                order.append(i)
        k //= 2
    for i in order or []:
        t = i / n
        counter[0] += 1
        if not valid(tuple(x + (y - x) * t for x, y in zip(a, b))):
            return False
    return True


def _simplify(ss: og.SimpleSetup, path: og.PathGeometric, how: str, budget: float) -> None:
    if how == "none":
        return
    if how == "full":
        ss.simplifySolution(budget)
        return
    ps = og.PathSimplifier(ss.getSpaceInformation())
    ps.reduceVertices(path)
    if how == "shortcut":
        ps.ropeShortcutPath(path)


def plan_joints(
    space: JointSpace, valid: Validity, start: Sequence[float], goals: Sequence[Sequence[float]], opts: PlanOptions
) -> PathResult:
    """Plan a collision-free joint path from ``start`` to the first reachable of ``goals``.

    With ``straight_first`` each goal's straight segment is checked first (in the given order);
    otherwise, or when none is free, one planner run samples towards all valid goals at once.
    """
    t0 = time.perf_counter()
    n = len(space.names)
    a = tuple(float(v) for v in start)
    counted = [0]
    if not valid(a):
        return PathResult(False, (), time.perf_counter() - t0, "start_invalid", 1)
    counted[0] += 1
    free_goals: list[Config] = []
    for g in goals:
        gt = tuple(float(v) for v in g)
        counted[0] += 1
        if valid(gt):
            free_goals.append(gt)
    if not free_goals:
        return PathResult(False, (), time.perf_counter() - t0, "goal_invalid", counted[0])
    step = opts.resolution * space.extent
    if opts.straight_first:
        for g in free_goals:
            if _check_straight(valid, a, g, step, counted):
                return PathResult(True, (a, g), time.perf_counter() - t0, "straight", counted[0])
    inside = tuple(min(max(v, lo), hi) for v, lo, hi in zip(a, space.lower, space.upper))
    if max(abs(v - w) for v, w in zip(a, inside)) > LIMIT_SLACK_RAD:
        return PathResult(False, (), time.perf_counter() - t0, "start_off_limits", counted[0])
    seed(opts.seed)
    rv = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i, (lo, hi) in enumerate(zip(space.lower, space.upper)):
        bounds.setLow(i, lo)
        bounds.setHigh(i, hi)
    rv.setBounds(bounds)
    ss = og.SimpleSetup(rv)
    counter = _Counter(valid, lambda s: tuple(s[i] for i in range(n)))
    ss.setStateValidityChecker(counter)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(opts.resolution)
    s = rv.allocState()
    for i, v in enumerate(inside):
        s[i] = v
    ss.setStartState(s)
    goal = ob.GoalStates(si)
    for g in free_goals:
        gs = rv.allocState()
        for i, v in enumerate(g):
            gs[i] = v
        goal.addState(gs)
    ss.setGoal(goal)
    ss.setPlanner(PLANNERS[opts.planner](si))
    _solve(ss, counter, opts)
    if not ss.haveExactSolutionPath():
        return PathResult(False, (), time.perf_counter() - t0, "timeout", counted[0] + counter.n)
    path = ss.getSolutionPath()
    _simplify(ss, path, opts.simplify, opts.time_limit)
    out = tuple(tuple(path.getState(k)[i] for i in range(n)) for k in range(path.getStateCount()))
    return PathResult(True, (a, *out[1:]), time.perf_counter() - t0, "exact", counted[0] + counter.n)


def _unwrap(path: Sequence[Config]) -> tuple[Config, ...]:
    """Make yaw continuous along the path, so linear interpolation follows OMPL's shortest turn."""
    out = [path[0]]
    for x, y, yaw in path[1:]:
        prev = out[-1][2]
        d = (yaw - prev + math.pi) % (2 * math.pi) - math.pi
        out.append((x, y, prev + d))
    return tuple(out)


def plan_se2(
    xy_bounds: tuple[float, float, float, float],
    valid: Validity,
    start: Sequence[float],
    goal: Sequence[float],
    opts: PlanOptions,
) -> PathResult:
    """Plan the base (x, y, yaw) from ``start`` to ``goal`` in SE(2); RRT* by default.

    :param xy_bounds: (xmin, ymin, xmax, ymax) of the map.
    """
    t0 = time.perf_counter()
    a = (float(start[0]), float(start[1]), float(start[2]))
    b = (float(goal[0]), float(goal[1]), float(goal[2]))
    counted = [2]
    if not valid(a):
        return PathResult(False, (), time.perf_counter() - t0, "start_invalid", 1)
    if not valid(b):
        return PathResult(False, (), time.perf_counter() - t0, "goal_invalid", 2)
    extent = math.hypot(xy_bounds[2] - xy_bounds[0], xy_bounds[3] - xy_bounds[1]) + math.pi
    if opts.straight_first:
        bb = _unwrap((a, b))[1]
        if _check_straight(valid, a, bb, opts.resolution * extent, counted):
            return PathResult(True, (a, bb), time.perf_counter() - t0, "straight", counted[0])
    seed(opts.seed)
    se2 = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, xy_bounds[0])
    bounds.setLow(1, xy_bounds[1])
    bounds.setHigh(0, xy_bounds[2])
    bounds.setHigh(1, xy_bounds[3])
    se2.setBounds(bounds)
    ss = og.SimpleSetup(se2)
    counter = _Counter(valid, lambda s: (s.getX(), s.getY(), s.getYaw()))
    ss.setStateValidityChecker(counter)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(opts.resolution)
    sa, sb = se2.allocState(), se2.allocState()
    for st, v in ((sa, a), (sb, b)):
        st.setX(v[0])
        st.setY(v[1])
        st.setYaw(v[2])
    ss.setStartAndGoalStates(sa, sb)
    if opts.cost_threshold > 0:
        obj = ob.PathLengthOptimizationObjective(si)
        obj.setCostThreshold(ob.Cost(opts.cost_threshold))
        ss.setOptimizationObjective(obj)
    ss.setPlanner(PLANNERS[opts.planner](si))
    _solve(ss, counter, opts)
    if not ss.haveExactSolutionPath():
        return PathResult(False, (), time.perf_counter() - t0, "timeout", counted[0] + counter.n)
    path = ss.getSolutionPath()
    _simplify(ss, path, opts.simplify if opts.simplify != "full" else "shortcut", opts.time_limit)
    raw = [(path.getState(k).getX(), path.getState(k).getY(), path.getState(k).getYaw()) for k in range(path.getStateCount())]
    return PathResult(True, _unwrap(raw), time.perf_counter() - t0, "exact", counted[0] + counter.n)
