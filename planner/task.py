"""The task planner: multi-shot incremental ASP planning over ``rules/planning.lp``.

The base part (library instances, relevance, initial state) is grounded once; each horizon adds
``step(t)`` and ``check(t)`` and asks for the goal through ``#external query(t)``, as clingo's
``examples/clingo/multishot/inc.py``.  The first horizon with a model gives a shortest plan.
Horizons below the relaxed lower bound (``relaxed_ok(t)`` not derived) are not searched; the
relaxed levels (part ``relax(t)``) are grounded up to that bound only.
Single-threaded search, so the same input gives the same plan.

Limits are explicit (:class:`Limits`); hitting one is ``UNSOLVABLE_INCOMPLETELY``, while a goal
that relaxed reachability cannot reach is ``UNSOLVABLE_PROVEN``.
"""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import clingo

from stamp.planner.actions import ACTIONS_FILE, PLANNING_FILE, add_problem, file_version, rule_file, session as make_session
from stamp.planner.types import Action, PlanResult, PlanStatus, Step, TaskPlan


@dataclass(frozen=True)
class Limits:
    """Bounds of one planning call (defaults fit the household domain with room to spare)."""

    max_horizon: int = 40  # steps
    time_s: float = 30.0  # wall seconds for grounding + solving
    memory_mb: int = 4096  # peak resident memory of the process


def _fact(ctl: clingo.Control, sym: clingo.Symbol) -> bool:
    atom = ctl.symbolic_atoms[sym]
    return atom is not None and atom.is_fact


def _count(ctl: clingo.Control, name: str, arity: int) -> int:
    return sum(1 for _ in ctl.symbolic_atoms.by_signature(name, arity))


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


class _LiveSession:
    """The grounding of the last plan this process made, kept for its DecodePlan (one use).

    planning.lp instantiates the tree of every plannable instance, so decoding the plan just found
    needs only decompose.lp's part ``decode`` grounded on top (:mod:`stamp.planner.decompose`),
    not a session of its own that grounds the library again.  Only the last plan is kept (one
    clingo Control), and only while ``actions.lp`` is the file it was grounded from.
    """

    def __init__(self) -> None:
        self.plan: TaskPlan | None = None
        self.session: Any = None
        self.library: tuple[str, float] = ("", -1.0)

    def keep(self, plan: TaskPlan, session: Any, library: Path) -> None:
        self.plan, self.session, self.library = plan, session, file_version(library)

    def take(self, plan: TaskPlan, library: Path) -> Any:
        """The session that planned ``plan`` (this very object) from ``library`` as it is now, or None."""
        if self.plan is not plan:
            return None
        session, ok = self.session, self.library == file_version(library)
        self.plan, self.session = None, None  # used once (or stale): let the Control go
        return session if ok else None


_LIVE = _LiveSession()


def planning_session(plan: TaskPlan, library: Path) -> Any:
    """The live session in which ``plan`` was just planned (see :class:`_LiveSession`), taken once; else None.

    :param library: the ``actions.lp`` the decoding is to use (a file edited since gives None)
    """
    return _LIVE.take(plan, library)


class TaskPlanner:
    """Plans shortest sequences of plannable actions from states to goal atoms.

    :param rules: the rule folder (default: the project's rules/)
    :param limits: horizon, time and memory bounds
    """

    def __init__(self, rules: str | Path | None = None, limits: Limits = Limits()) -> None:
        self.rules = rules
        self.limits = limits

    def plan(self, init: Sequence[str], goal: Sequence[str], facts: Sequence[str] = ()) -> PlanResult:
        """Plan from ``init`` (state atoms) to ``goal`` (state atoms), with static ``facts``.

        :param init: the current states, e.g. ``["emptyHand(right_hand)", "on(obj_mug,obj_table)"]``
        :param goal: goal atoms, e.g. ``["graspedBy(obj_human,obj_cup)"]``
        :param facts: ontology and social facts the rules read (``isa/2``, ``suitable/2``, ...)
        """
        t_start = time.perf_counter()
        first = self._plan(init, goal, facts, True, t_start)
        if first.solved or not first.stats.get("may_retry"):
            return first
        # object relevance pruned too much (or the goal needs an unrelated object): plan completely
        second = self._plan(init, goal, facts, False, t_start)
        return PlanResult(second.status, second.plan, second.messages, {**second.stats, "pruned_attempt_s": first.stats["total_s"]})

    def _plan(self, init: Sequence[str], goal: Sequence[str], facts: Sequence[str], prune: bool, t_start: float) -> PlanResult:
        lim = self.limits
        stats: dict[str, float] = {"ground_s": 0.0, "solve_s": 0.0, "horizon": 0, "solve_calls": 0, "pruned": float(prune)}
        files = [rule_file(ACTIONS_FILE, self.rules), rule_file(PLANNING_FILE, self.rules)]
        session = make_session(files, args=["--warn=none", "--heuristic=Domain", "-t", "1", "-c", f"prune_objects={int(prune)}"])
        add_problem(session, files, init, goal, facts)
        stats["ground_s"] += session.ground()
        ctl = session.control
        # planning.lp drops the pruning when the pruned actions cannot reach the goal even relaxed
        pruned = prune and _fact(ctl, clingo.Function("prune_on"))
        stats["pruned"] = float(pruned)
        stats["relevant_actions"] = _count(ctl, "use", 1)
        stats["reachable_actions"] = _count(ctl, "reach", 1)
        base = TaskPlan((), tuple(init), tuple(goal), tuple(facts))
        # actions the failure feedback rules out (planning.lp's avoid/1): said when no plan is found
        avoided = sorted(str(a.symbol.arguments[0]) for a in ctl.symbolic_atoms.by_signature("avoid", 1) if a.is_fact)
        note = (f"not planned again after failing twice: {', '.join(avoided)}",) if avoided else ()
        unreachable = sorted(str(a.symbol.arguments[0]) for a in ctl.symbolic_atoms.by_signature("goal_unreachable", 1) if a.is_fact)
        if unreachable:
            return PlanResult(
                PlanStatus.UNSOLVABLE_PROVEN, None,
                (*(f"no action sequence can make {g} true" for g in unreachable), *note), self._done(stats, t_start),
            )
        if all(_fact(ctl, clingo.Function("true", [clingo.parse_term(g), clingo.Number(0)])) for g in goal):
            return PlanResult(PlanStatus.SOLVED, base, ("the goal holds already",), self._done(stats, t_start))
        bound = False  # the relaxed lower bound reached (then the relaxed levels are not grounded any more)
        for t in range(1, lim.max_horizon + 1):
            stats["horizon"] = t
            n = clingo.Number(t)
            parts = [("step", [n]), ("check", [n])] if bound else [("step", [n]), ("relax", [n]), ("check", [n])]
            stats["ground_s"] += session.ground(parts)
            if t > 1:
                ctl.release_external(clingo.Function("query", [clingo.Number(t - 1)]))
            if _rss_mb() > lim.memory_mb:
                return self._limit(stats, t_start, f"memory limit of {lim.memory_mb} MB reached at horizon {t}")
            if not bound and not _fact(ctl, clingo.Function("relaxed_ok", [n])):
                if t > 1 and not _fact(ctl, clingo.Function("rgrew", [n])):  # relaxed levels at their fixpoint without the goal
                    stats["may_retry"] = float(pruned)
                    return PlanResult(
                        PlanStatus.UNSOLVABLE_PROVEN, None,
                        ("the goal is unreachable even ignoring delete effects", *note), self._done(stats, t_start),
                    )
                continue
            bound = True
            ctl.assign_external(clingo.Function("query", [n]), True)
            remaining = lim.time_s - (time.perf_counter() - t_start)
            if remaining <= 0:
                return self._limit(stats, t_start, f"time limit of {lim.time_s} s reached at horizon {t}")
            found: list[clingo.Symbol] = []

            def on_model(m: clingo.Model) -> None:
                found[:] = m.symbols(shown=True)

            t0 = time.perf_counter()
            with ctl.solve(on_model=on_model, async_=True) as handle:
                if not handle.wait(remaining):
                    handle.cancel()
                    stats["solve_s"] += time.perf_counter() - t0
                    return self._limit(stats, t_start, f"time limit of {lim.time_s} s reached at horizon {t}")
                res = handle.get()
            stats["solve_s"] += time.perf_counter() - t0
            stats["solve_calls"] += 1
            if res.satisfiable:
                steps = sorted(
                    (s.arguments[1].number, str(s.arguments[0])) for s in found if s.match("occurs", 2)
                )
                plan = TaskPlan(
                    tuple(Step(i, Action.parse(a)) for i, a in steps), tuple(init), tuple(goal), tuple(facts)
                )
                _LIVE.keep(plan, session, files[0])
                return PlanResult(PlanStatus.SOLVED, plan, (), self._done(stats, t_start))
        stats["may_retry"] = float(pruned)
        return self._limit(stats, t_start, f"no plan within the horizon limit of {lim.max_horizon} steps")

    def _done(self, stats: dict[str, float], t_start: float) -> dict[str, float]:
        stats["total_s"] = time.perf_counter() - t_start
        return stats

    def _limit(self, stats: dict[str, float], t_start: float, why: str) -> PlanResult:
        return PlanResult(PlanStatus.UNSOLVABLE_INCOMPLETELY, None, (why,), self._done(stats, t_start))


def plan(
    init: Sequence[str], goal: Sequence[str], facts: Sequence[str] = (),
    rules: str | Path | None = None, limits: Limits = Limits(),
) -> PlanResult:
    """One-call form of :meth:`TaskPlanner.plan`."""
    return TaskPlanner(rules, limits).plan(init, goal, facts)


def split_problem(facts: Sequence[str]) -> tuple[list[str], list[str], list[str]]:
    """Split ``init(F)`` / ``goal(G)`` / other facts (a hand-written problem file) into three lists."""
    init, goal, rest = [], [], []
    for f in facts:
        f = f.strip().rstrip(".")
        if f.startswith("init(") and f.endswith(")"):
            init.append(f[5:-1])
        elif f.startswith("goal(") and f.endswith(")"):
            goal.append(f[5:-1])
        else:
            rest.append(f)
    return init, goal, rest
