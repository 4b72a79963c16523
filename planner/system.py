"""The system manager: the task state machine of the paper's Figure 8.

It talks to the other modules only through the narrow ports below (plain data in and out), so it
can be tested with fakes and so every module can be swapped:

- ``Knowledge``: infer states / goal / constraints from percepts, bind constraints to the plan;
- ``TaskPlanner``: plan compound actions, decompose them into primitives (with inherited constraints);
- ``Robot``: perceive, plan a primitive's motion, execute it (the behavior manager + the simulator).

Every transition is recorded with its wall time; CheckPrecondition and CheckEffect compare an
action's symbolic preconditions and effects with states freshly inferred from perception, never
with the planner's belief. Failures go to TaskRetry and back to GetStates (re-infer, re-plan),
at most ``max_retries`` times, then to Standby with the reason.

What failed is fed back to the task planner as knowledge (``failed/4`` and ``failure_reason/2``,
rules/README.md): every primitive that failed in this command, with the stage of the machine it
failed in and the planned compound action it belongs to. The facts live for the command (a new
command starts with none); the rules decide what a failure means for the next plan (drive to the
place first, another hand, ...), never this module.
"""

from __future__ import annotations

import enum
import re
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Protocol, Sequence

from stamp.reasoner.errors import StampError


class TaskState(str, enum.Enum):
    STANDBY = "Standby"
    GET_STATES = "GetStates"
    TASK_PLAN = "TaskPlan"
    TASK_RETRY = "TaskRetry"
    GET_CONSTRAINTS = "GetConstraints"
    DECODE_PLAN = "DecodePlan"
    GET_CURRENT_ACTION = "GetCurrentAction"
    GET_SYMBOLIC_VALUES = "GetSymbolicValues"
    GET_METRIC_VALUES = "GetMetricValues"
    UPDATE_VALUES = "UpdateValues"
    CHECK_PRECONDITION = "CheckPrecondition"
    GET_MOTION = "GetMotion"
    EXECUTE_ACTION = "ExecuteAction"
    CHECK_EFFECT = "CheckEffect"
    TASK_SUCCEEDED = "TaskSucceeded"


# The transitions of Figure 8 (from -> allowed successors); ``record`` checks every step against it.
ALLOWED: Mapping[TaskState, frozenset[TaskState]] = {
    TaskState.STANDBY: frozenset({TaskState.GET_STATES}),
    TaskState.GET_STATES: frozenset({TaskState.TASK_PLAN, TaskState.STANDBY}),
    TaskState.TASK_PLAN: frozenset({TaskState.GET_CONSTRAINTS, TaskState.TASK_RETRY}),
    TaskState.TASK_RETRY: frozenset({TaskState.GET_STATES, TaskState.STANDBY}),
    TaskState.GET_CONSTRAINTS: frozenset({TaskState.DECODE_PLAN}),
    TaskState.DECODE_PLAN: frozenset({TaskState.GET_CURRENT_ACTION}),
    TaskState.GET_CURRENT_ACTION: frozenset({TaskState.GET_SYMBOLIC_VALUES, TaskState.TASK_SUCCEEDED, TaskState.TASK_RETRY}),
    TaskState.GET_SYMBOLIC_VALUES: frozenset({TaskState.GET_METRIC_VALUES}),
    TaskState.GET_METRIC_VALUES: frozenset({TaskState.UPDATE_VALUES, TaskState.TASK_RETRY}),
    TaskState.UPDATE_VALUES: frozenset({TaskState.CHECK_PRECONDITION}),
    TaskState.CHECK_PRECONDITION: frozenset({TaskState.GET_MOTION, TaskState.TASK_RETRY}),
    TaskState.GET_MOTION: frozenset({TaskState.EXECUTE_ACTION, TaskState.TASK_RETRY}),
    TaskState.EXECUTE_ACTION: frozenset({TaskState.CHECK_EFFECT, TaskState.TASK_RETRY}),
    TaskState.CHECK_EFFECT: frozenset({TaskState.GET_CURRENT_ACTION, TaskState.TASK_RETRY}),
    TaskState.TASK_SUCCEEDED: frozenset({TaskState.STANDBY}),
}


@dataclass(frozen=True)
class Beliefs:
    """What the knowledge manager inferred at one instant (atoms in clingo text form)."""

    states: tuple[str, ...]
    goal: tuple[str, ...]
    constraints: tuple[str, ...]
    seconds: float
    raw: Any = None  # the knowledge manager's own result, passed back to it untouched
    feedback: tuple[str, ...] = ()  # failure facts of this command so far (set by the system manager)


@dataclass(frozen=True)
class PrimitiveAction:
    """One primitive step of the decoded plan, with what CheckPrecondition/CheckEffect compare."""

    name: str
    args: tuple[str, ...]
    behavior: str
    constraints: tuple[tuple[str, str], ...]  # (key, value) inherited from its compound action
    pre: tuple[str, ...] = ()  # atoms that must hold
    pre_not: tuple[str, ...] = ()  # atoms that must not hold
    add: tuple[str, ...] = ()
    delete: tuple[str, ...] = ()
    compound: str = ""  # the planned compound action it came from

    @property
    def atom(self) -> str:
        return f"{self.name}({','.join(self.args)})" if self.args else self.name


@dataclass(frozen=True)
class TaskPlanResult:
    ok: bool
    compound: tuple[str, ...]
    seconds: float
    reason: str = ""
    raw: Any = None


@dataclass(frozen=True)
class MotionOutcome:
    ok: bool
    seconds: float
    reason: str = ""
    plan: Any = None  # opaque to the state machine: handed back to ``execute``
    message: Mapping[str, Any] = field(default_factory=dict)  # the behavior message, for the trace
    # why there is no motion, as data: kind, subject (what it was about), blockers (what was in the way),
    # hand, stance (x, y, yaw of the base then); the system manager hands it to the task planner as facts
    failure: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class ExecOutcome:
    ok: bool
    sim_seconds: float
    reason: str = ""
    metrics: Mapping[str, float] = field(default_factory=dict)


class Knowledge(Protocol):
    def infer(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs: ...
    def states(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs: ...  # the states alone (goal, constraints kept)
    def bind(self, beliefs: Beliefs, plan: TaskPlanResult) -> Sequence[str]: ...


class Planner(Protocol):
    def plan(self, beliefs: Beliefs) -> TaskPlanResult: ...
    def decode(self, beliefs: Beliefs, plan: TaskPlanResult, bound: Sequence[str]) -> Sequence[PrimitiveAction]: ...


class Robot(Protocol):
    def perceive(self) -> Sequence[str]: ...
    def metric_values(self, action: PrimitiveAction, percepts: Sequence[str],
                      upcoming: Sequence[PrimitiveAction] = ()) -> Mapping[str, Any]: ...
    def plan_motion(self, action: PrimitiveAction, values: Mapping[str, Any]) -> MotionOutcome: ...
    def execute(self, action: PrimitiveAction, motion: MotionOutcome) -> ExecOutcome: ...
    def between_actions(self, index: int, action: PrimitiveAction) -> None: ...


@dataclass
class Transition:
    state: str
    t: float  # wall seconds since the command arrived
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"state": self.state, "t": round(self.t, 6), "detail": self.detail}


@dataclass
class RunRecord:
    """Everything a run did, in the shape of DESIGN.md's JSON for ``stamp run``."""

    transitions: list[Transition] = field(default_factory=list)
    retries: int = 0
    revisions: int = 0  # re-plans for what an action revealed (not failures: they spend no retry)
    success: bool = False
    failure: str | None = None
    status: str = "running"
    goal: tuple[str, ...] = ()
    states: tuple[str, ...] = ()
    constraints: tuple[str, ...] = ()
    bound: tuple[str, ...] = ()
    compound_plan: tuple[str, ...] = ()
    primitive_plan: list[PrimitiveAction] = field(default_factory=list)
    executed: list[str] = field(default_factory=list)
    final_states: tuple[str, ...] = ()
    timings: dict[str, float] = field(default_factory=lambda: {"knowledge_reasoning": 0.0, "task_planning": 0.0, "motion_planning": 0.0, "robot_movement": 0.0, "total": 0.0})
    metrics: dict[str, float] = field(default_factory=dict)
    replans: list[dict[str, Any]] = field(default_factory=list)
    attempts: list[dict[str, Any]] = field(default_factory=list)  # every plan made: compound + primitive atoms
    feedback: list[str] = field(default_factory=list)  # failed/4 and failure_reason/2 atoms, in order
    calls: dict[str, int] = field(default_factory=lambda: {"knowledge_reasoning": 0, "task_planning": 0, "motion_planning": 0})


# The stages a primitive can fail in (the second argument of failed/4).
STAGE_OF: Mapping[TaskState, str] = {
    TaskState.GET_METRIC_VALUES: "values",
    TaskState.CHECK_PRECONDITION: "precondition",
    TaskState.GET_MOTION: "motion",
    TaskState.EXECUTE_ACTION: "execution",
    TaskState.CHECK_EFFECT: "effect",
}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def failure_facts(attempt: int, stage: str, action: "PrimitiveAction", reason: str, states: Sequence[str] = ()) -> list[str]:
    """The atoms that tell the task planner that ``action`` failed in ``stage`` during plan ``attempt``.

    :param attempt: 1 for the command's first plan, 2 for the plan after the first retry, ...
    :param stage: one of STAGE_OF's values.
    :param action: the primitive that failed (its ``compound`` is the planned action it came from).
    :param reason: the module's own words ("goal in collision", "no IK solution", ...).
    :param states: the states inferred from perception when it failed (``failed_when/2``), so the
        rules can tell whether the world is still the one the failure happened in.
    """
    compound = action.compound or "none"
    return [f"failed({attempt},{stage},{action.atom},{compound})", f"failure_reason({attempt},{_quote(reason)})",
            *(f"failed_when({attempt},{a})" for a in states)]


_NAME = re.compile(r"^[a-z][A-Za-z0-9_]*$")
FEEDBACK_FOR_KNOWLEDGE = ("failed(", "motion_failure(", "failed_hand(", "blocked_by(")


def motion_failure_facts(attempt: int, failure: Mapping[str, Any]) -> list[str]:
    """What a behavior said about a motion it did not find, as facts for the rules (rules/README.md):
    ``motion_failure(N, Kind, Subject)``, ``blocked_by(N, Body)``, ``failed_hand(N, Hand)``,
    ``failed_stance(N, X, Y)`` (mm)."""
    if not failure or not _NAME.match(str(failure.get("kind", ""))):
        return []
    subject = str(failure.get("subject") or "none")
    out = [f"motion_failure({attempt},{failure['kind']},{subject if _NAME.match(subject) else 'none'})"]
    out += [f"blocked_by({attempt},{b})" for b in failure.get("blockers", ()) if _NAME.match(str(b))]
    hand = str(failure.get("hand") or "")
    if _NAME.match(hand):
        out.append(f"failed_hand({attempt},{hand})")
    stance = failure.get("stance")
    if stance:
        out.append(f"failed_stance({attempt},{round(stance[0] * 1000)},{round(stance[1] * 1000)})")
    return out


def _said(rec: "RunRecord") -> tuple[str, ...]:
    """What failed so far in this command, for the knowledge rules that change their mind on it (an extended
    hand found out of the robot's reach): the failures themselves, not the states recorded with them."""
    return tuple(f for f in rec.feedback if f.startswith(FEEDBACK_FOR_KNOWLEDGE))


def done_fact(attempt: int, order: int, action: "PrimitiveAction") -> str:
    """``done(N, K, A)``: primitive ``A`` was the ``K``-th one carried out (effects checked) in plan ``N``."""
    return f"done({attempt},{order},{action.atom})"


def _missing(states: set[str], atoms: Sequence[str]) -> list[str]:
    return [a for a in atoms if a not in states]


def _present(states: set[str], atoms: Sequence[str]) -> list[str]:
    return [a for a in atoms if a in states]


class SystemManager:
    """Drives one command from Standby through the task states back to Standby.

    :param knowledge: infers beliefs from percepts and binds constraints to a plan.
    :param planner: plans and decodes.
    :param robot: perceives, plans motions and executes them.
    :param observable: predicate names that perception can confirm; preconditions and effects on
        other predicates (bookkeeping fluents of the action library) are not checked against the world.
        None: every condition the decoded actions carry is checked (the action library already
        keeps only its ``observable/1`` fluents there).
    :param max_retries: TaskRetry visits allowed before giving up.
    :param max_revisions: re-plans for what an action revealed (a door opened on an obstacle) that do not
        count as retries; more than these do.
    :param trace: called with each Transition as it happens (the CLI prints them).
    """

    def __init__(
        self,
        knowledge: Knowledge,
        planner: Planner,
        robot: Robot,
        *,
        observable: frozenset[str] | None = None,
        max_retries: int = 3,
        max_revisions: int = 4,
        trace: Callable[[Transition], None] | None = None,
    ) -> None:
        self.knowledge = knowledge
        self.planner = planner
        self.robot = robot
        self.observable = observable
        self.max_retries = max_retries
        self.max_revisions = max_revisions
        self.trace = trace
        self._state = TaskState.STANDBY

    # -- bookkeeping ---------------------------------------------------------------------------
    def _go(self, rec: RunRecord, state: TaskState, t0: float, detail: str = "") -> None:
        if state not in ALLOWED[self._state]:
            raise AssertionError(f"illegal transition {self._state.value} -> {state.value}")
        self._state = state
        tr = Transition(state.value, time.perf_counter() - t0, detail)
        rec.transitions.append(tr)
        if self.trace is not None:
            self.trace(tr)

    def _observable(self, atoms: Sequence[str]) -> list[str]:
        if self.observable is None:
            return list(atoms)
        return [a for a in atoms if a.split("(")[0] in self.observable]

    def _infer(self, rec: RunRecord, percepts: Sequence[str] | None = None, states_only: bool = False) -> Beliefs:
        """Beliefs from what the robot perceives (``percepts``, or perceived now): the goal and constraints
        too before a plan, the states alone (``states_only``) for the checks between two plans."""
        seen = self.robot.perceive() if percepts is None else percepts
        beliefs = (self.knowledge.states if states_only else self.knowledge.infer)(seen, _said(rec))
        rec.timings["knowledge_reasoning"] += beliefs.seconds
        rec.calls["knowledge_reasoning"] += 1
        return beliefs

    # -- the machine ---------------------------------------------------------------------------
    def run(self) -> RunRecord:
        """Carry out the command the knowledge port was made for; always ends in Standby."""
        rec = RunRecord()
        t0 = time.perf_counter()
        self._state = TaskState.STANDBY
        rec.transitions.append(Transition(TaskState.STANDBY.value, 0.0, "command received"))
        if self.trace is not None:
            self.trace(rec.transitions[-1])
        try:
            self._loop(rec, t0)
        finally:
            rec.timings["total"] = time.perf_counter() - t0
        return rec

    def _retry(self, rec: RunRecord, t0: float, reason: str) -> bool:
        """TaskRetry: True to go on (back to GetStates), False when the retries are spent (Standby)."""
        rec.retries += 1
        self._go(rec, TaskState.TASK_RETRY, t0, f"retry {rec.retries}/{self.max_retries}: {reason}")
        rec.replans.append({"retry": rec.retries, "reason": reason})
        if rec.retries > self.max_retries:
            rec.failure = f"gave up after {self.max_retries} retries: {reason}"
            rec.status = "failed"
            self._go(rec, TaskState.STANDBY, t0, rec.failure)
            return False
        return True

    def _again(self, rec: RunRecord, t0: float, reason: str, action: PrimitiveAction | None = None,
               why: str = "", states: Sequence[str] = ()) -> bool | None:
        """TaskRetry from inside the action loop: False = re-plan, None = retries spent.

        With ``action``, the failure is remembered (failed/4, ...) for the next planning calls.
        """
        if action is not None:
            rec.feedback.extend(failure_facts(len(rec.attempts), STAGE_OF[self._state], action, why or reason, states))
        return False if self._retry(rec, t0, reason) else None

    def _loop(self, rec: RunRecord, t0: float) -> None:
        while True:
            self._go(rec, TaskState.GET_STATES, t0)
            try:
                beliefs = self._infer(rec)
            except StampError as exc:
                # The intent of the command was not grasped (or nothing in the scene matches it).
                rec.failure = str(exc)
                rec.status = "no_goal"
                self._go(rec, TaskState.STANDBY, t0, rec.failure)
                return
            rec.goal, rec.states, rec.constraints = beliefs.goal, beliefs.states, beliefs.constraints
            self._go(rec, TaskState.TASK_PLAN, t0, f"goal {', '.join(beliefs.goal)}")
            beliefs = replace(beliefs, feedback=tuple(rec.feedback))
            plan = self.planner.plan(beliefs)
            rec.timings["task_planning"] += plan.seconds
            rec.calls["task_planning"] += 1
            if not plan.ok:
                if not self._retry(rec, t0, f"no task plan: {plan.reason}"):
                    rec.status = "no_plan"
                    return
                continue
            if plan.compound or not rec.compound_plan:
                rec.compound_plan = plan.compound
            self._go(rec, TaskState.GET_CONSTRAINTS, t0, " ".join(plan.compound))
            bound = tuple(self.knowledge.bind(beliefs, plan))
            rec.bound = bound
            self._go(rec, TaskState.DECODE_PLAN, t0, f"{len(bound)} constraint(s) bound")
            t_dec = time.perf_counter()
            primitives = list(self.planner.decode(beliefs, plan, bound))
            rec.timings["task_planning"] += time.perf_counter() - t_dec  # DecodePlan is the task planner's too
            rec.attempts.append({"compound": list(plan.compound), "primitives": [p.atom for p in primitives]})
            if primitives or not rec.primitive_plan:  # keep the last plan that had actions to show
                rec.primitive_plan = primitives
            outcome = self._perform(rec, t0, primitives, frozenset(beliefs.states))
            if outcome is not False:  # True: succeeded; None: retries spent (both already in Standby)
                return

    def _revealed(self, planned: frozenset[str], now: set[str], upcoming: Sequence[PrimitiveAction]) -> list[str]:
        """States an action just revealed that a later step of the plan must not meet: perceived now, not
        when the plan was made, and not deleted by an earlier step (the juice in front of the milk once
        the fridge door is open)."""
        out: list[str] = []
        deleted: set[str] = set()
        for p in upcoming:
            out += [a for a in self._observable(p.pre_not) if a in now and a not in planned and a not in deleted and a not in out]
            deleted.update(p.delete)
        return out

    def _replan(self, rec: RunRecord, t0: float, reason: str, states: Sequence[str] = ()) -> bool:
        """TaskRetry for new knowledge, not for a failure: the retries are not spent (a few times at most).

        The plan's end is remembered like a failure's (``revised/1``, ``seen_when/2``) for the rules."""
        n = len(rec.attempts)
        rec.feedback.extend([f"revised({n})", *(f"seen_when({n},{a})" for a in states)])
        rec.revisions += 1
        if rec.revisions > self.max_revisions:
            return self._retry(rec, t0, reason)
        self._go(rec, TaskState.TASK_RETRY, t0, f"re-plan with what was just seen: {reason}")
        rec.replans.append({"retry": rec.retries, "reason": reason, "revision": rec.revisions})
        return True

    def _perform(self, rec: RunRecord, t0: float, primitives: Sequence[PrimitiveAction],
                 planned: frozenset[str] = frozenset()) -> bool | None:
        """Run the primitive sequence. True: done (Standby reached); False: retry; None: gave up.

        :param planned: the states the plan was made from (what it knew)."""
        for index, action in enumerate(primitives):
            self._go(rec, TaskState.GET_CURRENT_ACTION, t0, action.atom)
            self.robot.between_actions(index, action)
            self._go(rec, TaskState.GET_SYMBOLIC_VALUES, t0, f"{action.behavior} {' '.join(action.args)}")
            self._go(rec, TaskState.GET_METRIC_VALUES, t0)
            percepts = self.robot.perceive()
            try:
                values = self.robot.metric_values(action, percepts, primitives[index + 1:])
            except StampError as exc:
                return self._again(rec, t0, f"{action.atom}: {exc}", action, str(exc))
            changes = ", ".join(f"{k}={v}" for k, v in action.constraints)
            self._go(rec, TaskState.UPDATE_VALUES, t0, changes or "no constraints")
            self._go(rec, TaskState.CHECK_PRECONDITION, t0)
            beliefs = self._infer(rec, percepts, states_only=True)
            now = set(beliefs.states)
            unmet = _missing(now, self._observable(action.pre)) + _present(now, self._observable(action.pre_not))
            if unmet:
                return self._again(rec, t0, f"precondition of {action.atom} does not hold: {', '.join(unmet)}",
                                   action, "does not hold: " + " ".join(unmet), beliefs.states)
            self._go(rec, TaskState.GET_MOTION, t0)
            motion = self.robot.plan_motion(action, values)
            rec.timings["motion_planning"] += motion.seconds
            rec.calls["motion_planning"] += 1
            if not motion.ok:
                rec.feedback.extend(motion_failure_facts(len(rec.attempts), motion.failure))
                return self._again(rec, t0, f"no motion for {action.atom}: {motion.reason}", action, motion.reason,
                                   beliefs.states)
            self._go(rec, TaskState.EXECUTE_ACTION, t0, f"planned in {motion.seconds * 1000:.0f} ms")
            result = self.robot.execute(action, motion)
            rec.timings["robot_movement"] += result.sim_seconds
            rec.metrics.update(result.metrics)
            if not result.ok:
                return self._again(rec, t0, f"execution of {action.atom} failed: {result.reason}", action,
                                   result.reason, beliefs.states)
            self._go(rec, TaskState.CHECK_EFFECT, t0)
            beliefs = self._infer(rec, states_only=True)
            now = set(beliefs.states)
            wrong = _missing(now, self._observable(action.add)) + _present(now, self._observable(action.delete))
            if wrong:
                told = getattr(self.robot, "effect_failed", None)
                if told is not None:  # the motion it carried out did not do it: not that one again
                    told(action, motion)
                return self._again(rec, t0, f"effect of {action.atom} not observed: {', '.join(wrong)}",
                                   action, "not observed: " + " ".join(wrong), beliefs.states)
            rec.executed.append(action.atom)
            rec.feedback.append(done_fact(len(rec.attempts), index + 1, action))
            rest = primitives[index + 1:]
            # what the action revealed, once its planned (compound) action is done: not midway through
            # opening a door, say, which the next plan could not take up again
            revealed = self._revealed(planned, now, rest) if rest and rest[0].compound != action.compound else []
            if revealed:
                return False if self._replan(rec, t0, f"{action.atom} revealed {', '.join(revealed)}", beliefs.states) else None
        self._go(rec, TaskState.GET_CURRENT_ACTION, t0, "no actions left")
        beliefs = self._infer(rec, states_only=True)
        rec.final_states = beliefs.states
        unmet_goal = [g for g in rec.goal if g not in set(beliefs.states)]
        if unmet_goal:
            return self._again(rec, t0, f"goal not reached: {', '.join(unmet_goal)}")
        self._go(rec, TaskState.TASK_SUCCEEDED, t0, "goal holds in the perceived state")
        rec.success = True
        rec.status = "ok"
        self._go(rec, TaskState.STANDBY, t0, "ready for the next command")
        return True
