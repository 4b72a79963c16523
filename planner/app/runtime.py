"""The running system: the real modules behind the state machine's ports, and ``stamp run``.

``run_command`` builds the simulated world of a scene from the knowledge base, connects the
knowledge manager, the task planner and the behavior manager to the :class:`SystemManager`
through small adapters, runs the command and returns DESIGN.md's JSON object. ``live_percepts``
are what the robot perceives in the freshly built scene (``stamp plan`` on the symbolic half,
:func:`stamp.planner.symbolic.plan_command`).

The knowledge manager is kept per (kb, rules) folder pair in the process, so a second command
in the same process does not reload the ontology; each run builds its own PyBullet world.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from stamp.planner.system import (
    Beliefs,
    ExecOutcome,
    MotionOutcome,
    PrimitiveAction,
    SystemManager,
    TaskPlanResult,
    Transition,
)
from stamp.planner.symbolic import decode_plan, get_constraints, planning_inputs
from stamp.reasoner.errors import StampError

_KM_CACHE: dict[tuple[str | None, str | None], Any] = {}


@dataclass(frozen=True)
class RunOptions:
    """Everything a run depends on besides the command (so a trial is repeatable)."""

    scene: str = "cup_table"
    context: tuple[str, ...] = ()
    seed: int = 0
    kb: str | None = None
    rules: str | None = None
    gif: str | None = None
    gui: bool = False
    randomize: float = 0.0  # scale of the seeded pose randomization (1.0 = the spread's offsets)
    spread: str = "default"  # how far randomization moves things: a name of stamp.sim.types.SPREADS (default, wide)
    max_retries: int = 3
    noise: float = 0.0  # perception noise scale
    faults: Mapping[str, Any] = field(default_factory=dict)
    shadow_baseline: bool = False  # also plan every motion with the plain baseline (stamp bench motion)


def knowledge_manager(kb: str | None = None, rules: str | None = None) -> Any:
    """The process's knowledge manager for these folders (ontology loaded once per scene)."""
    from stamp.reasoner.knowledge import KnowledgeManager

    key = (kb, rules)
    if key not in _KM_CACHE:
        _KM_CACHE[key] = KnowledgeManager(kb, rules)
    return _KM_CACHE[key]


def situation_overrides(km: Any, scene: str, context: Sequence[str], rules: str | None) -> list[tuple[str, str, str]]:
    """``world(Individual, Property, Value)`` atoms of rules/situation.lp: how stated situation facts
    change the scene the simulator builds (a person holding a hand out, a door left open, ...)."""
    from stamp.reasoner.paths import rules_dir
    from stamp.reasoner.solver import Session

    path = rules_dir(rules) / "situation.lp"
    if not path.is_file() or not context:
        return []
    s = Session([path], args=["--warn=none"])
    s.add_facts([c.strip().rstrip(".") for c in context])
    s.ground()
    out = []
    for sym in s.solve_or_raise(shown=True).symbols:
        if sym.match("world", 3):
            a, p, v = sym.arguments
            out.append((str(a), str(p), v.string if v.type.name == "String" else str(v)))
    return out


def build_world(km: Any, options: RunOptions) -> Any:
    """The PyBullet world of ``options.scene``, built from the knowledge base (and the stated situation)."""
    from rdflib import Literal, Namespace

    from stamp.reasoner.scene import scene_description
    from stamp.sim.types import SPREADS, SceneSpec
    from stamp.sim.world import World

    graph = km.scene(options.scene).kb.graph
    overrides = situation_overrides(km, options.scene, options.context, options.rules)
    if overrides:
        stamp = Namespace("https://w3id.org/stamp/onto#")
        g = type(graph)()
        for t in graph:
            g.add(t)
        for ind, prop, value in overrides:
            g.remove((stamp[ind], stamp[prop], None))
            g.add((stamp[ind], stamp[prop], Literal(value)))
        graph = g
    spec = SceneSpec.from_dict(scene_description(graph, options.scene))
    if options.spread not in SPREADS:
        raise StampError(f"no spread {options.spread!r}; the spreads are: {', '.join(SPREADS)}")
    return World(spec, seed=options.seed, randomize=options.randomize, gui=options.gui, spread=SPREADS[options.spread])


# --------------------------------------------------------------------------- adapters -----------
class KnowledgePort:
    """The knowledge manager for one command."""

    def __init__(self, km: Any, command: str, scene: str, context: Sequence[str]) -> None:
        self.km, self.command, self.scene, self.context = km, command, scene, list(context)
        self._last: tuple[frozenset[str], Any] | None = None  # the last full inference (and its percepts): the plan's goal
        self._checked: tuple[frozenset[str], Any] | None = None  # the last states-only inference (and its percepts)

    def infer(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs:
        # Before each plan (a retry may find the world as the last one left it: the same answer).
        t0 = time.perf_counter()
        key = frozenset((*percepts, *feedback))
        if self._last is not None and self._last[0] == key:
            inf = self._last[1]
            return Beliefs(inf.states, inf.goal, inf.constraints, time.perf_counter() - t0, inf)
        inf = self.km.infer(self.command, self.scene, percepts, self.context, feedback)
        self._last = (key, inf)
        return Beliefs(inf.states, inf.goal, inf.constraints, inf.timings.get("knowledge_reasoning", 0.0), inf)

    def states(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs:
        # Between two plans only the states are checked: the rules they depend on suffice (about half
        # the grounding), with the goal and constraints of the last full inference kept.
        t0 = time.perf_counter()
        key = frozenset((*percepts, *feedback))
        planned = self._last[1] if self._last is not None else None
        goal, constraints = (planned.goal, planned.constraints) if planned is not None else ((), ())
        for memo in (self._last, self._checked):  # the same world as the last inference: the same states
            if memo is not None and memo[0] == key:
                return Beliefs(memo[1].states, goal, constraints, time.perf_counter() - t0, memo[1])
        inf = self.km.check_states(self.scene, percepts, planned.requests if planned is not None else (), self.context,
                                   feedback)
        self._checked = (key, inf)
        return Beliefs(inf.states, goal, constraints, inf.timings.get("knowledge_reasoning", 0.0), inf)

    def states_of(self, percepts: Sequence[str]) -> tuple[str, ...]:
        """The states the rules infer from ``percepts`` (a world the behavior manager considers)."""
        return self.km.check_states(self.scene, percepts, (), self.context).states

    def bind(self, beliefs: Beliefs, plan: TaskPlanResult) -> Sequence[str]:
        return get_constraints(self.km, beliefs.raw, plan.compound)


class PlannerPort:
    """The task planner and DecodePlan."""

    def __init__(self, rules: str | None) -> None:
        from stamp.planner.actions import preload_library
        from stamp.planner.task import TaskPlanner

        self.rules = rules
        self.planner = TaskPlanner(rules)
        # Read the action library once, before the first request (like the ontology's load, it is
        # not part of a plan's time); a library that does not parse is reported by the first plan.
        with contextlib.suppress(StampError):
            preload_library(rules)

    def plan(self, beliefs: Beliefs) -> TaskPlanResult:
        inf = beliefs.raw
        t0 = time.perf_counter()
        # beliefs.feedback: what failed earlier in this command (failed/4), for the rules to avoid
        res = self.planner.plan(*planning_inputs(inf, beliefs.feedback))
        dt = time.perf_counter() - t0
        if not res.solved or res.plan is None:
            return TaskPlanResult(False, (), dt, res.reason, res)
        return TaskPlanResult(True, tuple(res.plan.as_strings()), dt, "", res)

    def decode(self, beliefs: Beliefs, plan: TaskPlanResult, bound: Sequence[str]) -> Sequence[PrimitiveAction]:
        steps = decode_plan(plan.raw.plan, beliefs.constraints, bound, self.rules)
        return [
            PrimitiveAction(p.name, tuple(p.args), p.behavior, tuple(p.constraints),
                            pre=tuple(getattr(p, "pre", ())), pre_not=tuple(getattr(p, "npre", ())),
                            add=tuple(getattr(p, "add", ())), delete=tuple(getattr(p, "delete", ())),
                            compound=p.compound)
            for p in steps
        ]


class RobotPort:
    """Perception, the behavior manager and the simulated robot."""

    def __init__(self, world: Any, options: RunOptions, injector: Any = None, judge: Any = None) -> None:
        from stamp.planner.motion.manager import BehaviorManager
        from stamp.planner.motion.ompl_backend import PlanOptions

        self.world = world
        self.options = options
        self.behaviors = BehaviorManager(world, PlanOptions(seed=options.seed), judge=judge, rules=options.rules)
        # the benchmark's comparison: the same message, the same state, planned by plain OMPL too
        self.baseline = (BehaviorManager(world, PlanOptions(seed=options.seed), baseline=True, judge=judge, rules=options.rules)
                         if options.shadow_baseline else None)
        self.motion_log: list[dict[str, Any]] = []
        self.tried: dict[str, list[dict[str, Any]]] = {}  # primitive -> motions carried out whose effect was not seen
        self.injector = injector
        self.metrics: dict[str, float] = {}
        self._n = 0

    def perceive(self) -> Sequence[str]:
        self._n += 1
        noise = self.options.noise or (self.injector.noise if self.injector else 0.0)
        p = self.world.perceive(noise=noise, seed=self.options.seed * 1000 + self._n)
        return [str(f) for f in p.facts]

    def metric_values(self, action: PrimitiveAction, percepts: Sequence[str],
                      upcoming: Sequence[PrimitiveAction] = ()) -> Mapping[str, Any]:
        from dataclasses import replace

        from stamp.planner.motion.message import build_message
        from stamp.sim.perception import world_view

        view = world_view(self.world)

        def message(a: PrimitiveAction) -> Any:
            return build_message(a.name, a.args, a.constraints, view, a.behavior, (a.add, a.delete))

        msg = message(action)
        if action.atom in self.tried:
            msg = replace(msg, tried=tuple(self.tried[action.atom]))
        # what follows, for the look-aheads: a base move serves the arm actions up to the next base move,
        # a grasp what it is for (a pour here, a handover after the drive)
        msg = replace(msg, then=tuple(message(a) for a in upcoming))
        return {"message": msg}

    def plan_motion(self, action: PrimitiveAction, values: Mapping[str, Any]) -> MotionOutcome:
        msg = values["message"]
        plain = self.baseline.plan(msg, seed=self.options.seed) if self.baseline is not None else None
        res = self.behaviors.plan(msg, seed=self.options.seed)
        if plain is not None:
            self.motion_log.append({"primitive": action.atom, "stamp": _motion_figures(res), "baseline": _motion_figures(plain)})
        failure = {}
        if res.failure is not None:
            f = res.failure
            # an arm motion failed where the base stands now (a base move's own failure has no stance to avoid)
            stance = None if msg.robot_group == "base" else list(self.world.robot.base_pose())
            failure = {"kind": f.kind, "subject": f.subject, "blockers": list(f.blockers), "hand": f.hand, "stance": stance}
        return MotionOutcome(res.ok, res.planning_time, res.reason, res, msg.as_dict(), failure)

    def effect_failed(self, action: PrimitiveAction, motion: MotionOutcome) -> None:
        """The motion was carried out and its effect not perceived: a behavior draws another next time."""
        details = getattr(motion.plan, "details", None) or {}
        self.tried.setdefault(action.atom, []).append({k: v for k, v in details.items() if isinstance(v, (int, float, str))})

    def execute(self, action: PrimitiveAction, motion: MotionOutcome) -> ExecOutcome:
        from stamp.planner.app.metrics import measure

        r = self.behaviors.execute(motion.plan)
        m = measure(self.world, action.name, action.args, motion.message) if r.ok else {}
        return ExecOutcome(r.ok, r.sim_time, r.message, m)

    def between_actions(self, index: int, action: PrimitiveAction) -> None:
        if self.injector is not None:
            self.injector.before(index, action.name, action.args)


def _motion_figures(res: Any) -> dict[str, Any]:
    """One behavior's planning of one primitive, as plain numbers."""
    return {"ok": bool(res.ok), "seconds": res.planning_time, "checks": res.checks, "reason": res.reason,
            "check_seconds": sum(q.seconds for q in res.queries), "queries": len(res.queries),
            "queries_ok": sum(q.ok for q in res.queries)}


# --------------------------------------------------------------------------- entry points -------
def _outcome(command: str, options: RunOptions, rec: Any) -> dict[str, Any]:
    return {
        "command": command,
        "scene": options.scene,
        "context": list(options.context),
        "seed": options.seed,
        "goal": list(rec.goal),
        "states": list(rec.states),
        "constraints": list(rec.constraints),
        "bound_constraints": list(rec.bound),
        "compound_plan": list(rec.compound_plan),
        "primitive_plan": [
            {"action": p.atom, "name": p.name, "args": list(p.args), "behavior": p.behavior,
             "constraints": [{"key": k, "value": v} for k, v in p.constraints], "compound": p.compound}
            for p in rec.primitive_plan
        ],
        "executed": list(rec.executed),
        "attempts": rec.attempts,
        "final_states": list(rec.final_states),
        "transitions": [t.as_dict() for t in rec.transitions],
        "retries": rec.retries,
        "revisions": rec.revisions,  # re-plans for what an action revealed (they spend no retry)
        "replans": rec.replans,
        "feedback": list(rec.feedback),
        "success": rec.success,
        "status": rec.status,
        "failure": rec.failure,
        "message": rec.failure or "",
        "timings": dict(rec.timings),
        "calls": dict(rec.calls),  # how many times each module ran (timings are the sums)
        "metrics": dict(rec.metrics),
    }


def run_command(command: str, options: RunOptions = RunOptions(), trace: Callable[[Transition], None] | None = None) -> dict[str, Any]:
    """Carry out ``command`` in the simulated scene; DESIGN.md's JSON object for ``stamp run``.

    Bad input (unknown words, a bad context atom, a missing scene, broken rules) raises a
    StampError before the world is built; everything after that ends in Standby with a reason.
    """
    km = knowledge_manager(options.kb, options.rules)
    km.parse_command(command)  # unknown words: a clear error before anything is built
    km.check_context(list(options.context))
    if options.scene not in km.scenes():
        raise StampError(f"no scene {options.scene!r}; the scenes are: {', '.join(km.scenes())}")
    t0 = time.perf_counter()
    world = build_world(km, options)
    try:
        injector = None
        if options.faults:
            from stamp.sim.faults import FaultInjector

            injector = FaultInjector(world, dict(options.faults), options.seed)
        if options.gif:
            world.start_recording()
        knowledge = KnowledgePort(km, command, options.scene, options.context)
        robot = RobotPort(world, options, injector, judge=knowledge.states_of)
        machine = SystemManager(
            knowledge,
            PlannerPort(options.rules),
            robot,
            max_retries=options.max_retries,
            trace=trace,
        )
        rec = machine.run()
        out = _outcome(command, options, rec)
        if options.shadow_baseline:
            out["motion_log"] = robot.motion_log
        out["timings"]["total"] = time.perf_counter() - t0
        if options.gif:
            Path(options.gif).parent.mkdir(parents=True, exist_ok=True)
            world.save_gif(options.gif)
            out["gif"] = options.gif
        return out
    finally:
        world.close()


def live_percepts(options: RunOptions) -> list[str]:
    """Percepts of the freshly built scene (what the robot sees before it moves)."""
    km = knowledge_manager(options.kb, options.rules)
    world = build_world(km, options)
    try:
        return [str(f) for f in world.perceive(noise=options.noise, seed=options.seed).facts]
    finally:
        world.close()
