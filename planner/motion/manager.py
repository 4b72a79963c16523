"""The behavior manager: a behavior message in, a planned motion out; and its execution in the World.

:class:`BehaviorManager` plans through the simulator's planning interface
(:class:`stamp.sim.planning.PlanningScene`), picks the behavior module the message names (the action
library's ``behavior/2``, :mod:`stamp.planner.motion.registry`) and runs it with seeded options; a
failure comes back as a :class:`~stamp.planner.motion.results.MotionFailure` (its kind and what blocked
it). ``execute`` carries out the planned steps in the World.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable, Sequence

from stamp.planner.motion.message import BehaviorMessage
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.registry import behavior_of, get_behavior
from stamp.planner.motion.results import MotionResult
from stamp.sim.planning import PlanningScene
from stamp.sim.types import ExecResult

Judge = Callable[[Sequence[str]], Sequence[str]]  # percept facts -> the states the rules infer from them


class BehaviorManager:
    """Plans a behavior message with its behavior module, and executes the result in the World.

    :param world: the ``stamp.sim.world.World`` the robot lives in.
    :param options: planner options (seed, time limit per query, resolution, simplification).
    :param baseline: plain OMPL (no straight-line try, no candidate ordering) for comparisons.
    :param judge: how the rules read a world: percept facts -> inferred states. With it a behavior can
        ask what a place would mean before it chooses it (a relocation must end an ``obstruct``).
    :param rules: the rule folder whose action library names the behaviors (default: the project's).
    """

    def __init__(self, world: Any, options: PlanOptions | None = None, baseline: bool = False,
                 judge: Judge | None = None, rules: str | None = None) -> None:
        self.world = world
        self.ctx = PlanningScene(world, judge)
        self.options = options or PlanOptions()
        self.baseline = baseline
        self.rules = rules
        if baseline:
            self.options = replace(self.options, straight_first=False)

    def plan(self, msg: BehaviorMessage, seed: int | None = None) -> MotionResult:
        """Plan ``msg``; the world is the same afterwards. Failures are results with a reason and a kind."""
        opts = self.options if seed is None else replace(self.options, seed=seed)
        behavior = get_behavior(msg.behavior or behavior_of(msg.action, self.rules))
        with self.ctx.snapshot():
            return behavior(msg, self.ctx, opts, self.baseline)

    def execute(self, result: MotionResult) -> ExecResult:
        """Run the planned steps in the World: trajectories, gripper motions, handovers, waits."""
        if not result.ok:
            return ExecResult(False, 0.0, result.reason)
        total = 0.0
        notes = []
        for step in result.steps:
            if step.kind == "move" and step.trajectory is not None:
                r = self.world.follow(step.trajectory)
            elif step.kind == "close_hand":
                r = self.world.close_hand(step.hand)
            elif step.kind == "open_hand":
                r = self.world.open_hand(step.hand)
            elif step.kind == "handover":
                r = self.world.hand_over(str(result.details.get("person", "")), step.hand.split(","))
            else:
                t0 = self.world.sim_time
                self.world.step_seconds(step.seconds)
                r = ExecResult(True, self.world.sim_time - t0)
            total += r.sim_time
            if r.message:
                notes.append(r.message)
            if not r.ok:
                return ExecResult(False, total, r.message)
        return ExecResult(True, total, "; ".join(notes))
