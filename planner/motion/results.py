"""What a behavior returns: the steps to execute, or a failure as data the task planner can read.

A behavior produces a :class:`MotionResult`: ordered :class:`Step` s (a joint trajectory, a gripper
command, a handover, a wait) plus its planning time, its collision checks and, on failure, a
:class:`MotionFailure`: its kind and the bodies that blocked it. The system manager turns the
failure into facts for the task planner (rules/README.md, "Failure feedback"), so the rules can
decide what follows. Every OMPL query is recorded as a :class:`Query` for the benchmarks.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

from stamp.sim.types import JointTrajectory

# failure reasons (the words the trace shows)
NO_IK = "no IK solution"
NO_PATH = "no path within the time limit"
GOAL_COLLISION = "goal in collision"
NOT_HELD = "object not held"

# failure kinds (the second argument of motion_failure/2 in rules/README.md)
UNREACHABLE = "unreachable"  # no candidate within the arm's reach from where the base stands
BLOCKED = "blocked"  # candidates in reach, every one meets something (the blockers)
NO_WAY = "no_way"  # goals free, no path to them found within the budget
NO_PLACE = "no_place"  # nowhere to put the object down
NO_STANCE = "no_stance"  # no base pose on the floor map from which the next arm action works
UNSUPPORTED = "unsupported"  # the message lacks what the behavior needs (no target, not held, no such part)

KIND_OF_REASON = {NO_IK: UNREACHABLE, GOAL_COLLISION: BLOCKED, NO_PATH: NO_WAY, NOT_HELD: UNSUPPORTED}


@dataclass(frozen=True)
class Step:
    """One executable piece: ``move`` (a trajectory), ``open_hand``/``close_hand``, ``handover`` or ``wait``."""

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
class MotionFailure:
    """Why a behavior found no motion, as data: a kind, what it concerns, what was in the way.

    :param kind: one of the kinds above (``blocked``, ``unreachable``, ...).
    :param subject: the object the failed motion was about (the one to grasp, to put down, ...).
    :param blockers: scene bodies the rejected candidates touched, most often first (the subject
        itself and what it stands on are left out).
    :param hand: the hand that was to act.
    :param stance: where the base stood (x, y, yaw) when an arm motion failed; or, for a base move,
        the pose it could not reach.
    """

    kind: str
    subject: str = ""
    blockers: tuple[str, ...] = ()
    hand: str = ""
    stance: tuple[float, float, float] | None = None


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
    failure: MotionFailure | None = None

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


class Recorder:
    """Collects queries, checks, candidates, what blocked them and time while a behavior plans.

    :param budget: collision checks the behavior's sampling may spend (0: no bound of its own).
    """

    def __init__(self, behavior: str, opts: Any, budget: int = 0) -> None:
        self.behavior = behavior
        self.opts = opts
        self.t0 = time.perf_counter()
        self.queries: list[Query] = []
        self.checks = 0
        self.candidates = 0
        self.budget = budget
        self.hits: Counter[str] = Counter()
        self._valids: list[Any] = []
        self.rejected: Counter[str] = Counter()  # why candidates were turned down, by stage

    def add(self, res: Any, valid: Any = None) -> Any:
        """Record one OMPL query's outcome (a ``PathResult``) made with ``valid``: a watched validity
        function counts its own checks; a plain function's (the floor map's) are added here."""
        self.queries.append(Query(res.status, res.planning_time, res.checks))
        if valid is not None and hasattr(valid, "checks"):
            self.watch(valid)
        else:
            self.checks += res.checks
        return res

    def watch(self, valid: Any) -> Any:
        """Count the checks and the hits of a validity function used by this behavior."""
        if all(v is not valid for v in self._valids):
            self._valids.append(valid)
        return valid

    def spent(self) -> int:
        """Collision checks so far (queries' and watched validity functions')."""
        return self.checks + sum(getattr(v, "checks", 0) for v in self._valids)

    def reject(self, why: str) -> None:
        """Note why a candidate was turned down (a stage: "pre-grasp in collision", "lift blocked", ...)."""
        self.rejected[why] += 1

    def over_budget(self) -> bool:
        return self.budget > 0 and self.spent() >= self.budget

    def absorb(self, other: MotionResult) -> None:
        """Count a sub-behavior's work (a relocation's grasp and put-down) as this one's."""
        self.queries += list(other.queries)
        self.checks += other.checks
        self.candidates += other.candidates
        self.rejected.update(other.details.get("rejected", {}))
        if other.failure is not None:
            self.hits.update({b: 1 for b in other.failure.blockers})

    def blockers(self, exclude: Iterable[str] = ()) -> tuple[str, ...]:
        """The bodies the rejected candidates touched most often (what blocked), ``exclude`` left out."""
        hits = Counter(self.hits)
        for v in self._valids:
            hits.update(getattr(v, "hits", {}))
        skip = set(exclude) | {"self", "tilt"}
        return tuple(n for n, _ in hits.most_common() if n not in skip)[:3]

    def _checks(self) -> int:
        return self.spent()

    def fail(self, reason: str, kind: str = "", subject: str = "", hand: str = "", exclude: Sequence[str] = (),
             stance: tuple[float, float, float] | None = None, blockers: Sequence[str] = (), **details: Any) -> MotionResult:
        found = tuple(blockers) + tuple(b for b in self.blockers([subject, *exclude]) if b not in blockers)
        failure = MotionFailure(kind or KIND_OF_REASON.get(reason, UNSUPPORTED), subject, found[:3], hand, stance)
        if self.rejected:
            details = {**details, "rejected": dict(self.rejected.most_common())}
        return MotionResult(False, self.behavior, (), time.perf_counter() - self.t0, reason, self._checks(),
                            tuple(self.queries), self.candidates, details, failure)

    def done(self, steps: Sequence[Step], **details: Any) -> MotionResult:
        if self.rejected:
            details = {**details, "rejected": dict(self.rejected.most_common())}
        return MotionResult(True, self.behavior, tuple(steps), time.perf_counter() - self.t0, "", self._checks(),
                            tuple(self.queries), self.candidates, details)
