"""The state machine alone, with fake modules: transitions, retries, precondition/effect checks."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from stamp.planner.system import (
    ALLOWED,
    Beliefs,
    ExecOutcome,
    MotionOutcome,
    PrimitiveAction,
    SystemManager,
    TaskPlanResult,
    TaskState,
)
from stamp.reasoner.errors import StampError


@dataclass
class FakeWorld:
    """A world of atoms: executing an action applies its effects (unless a fault says otherwise)."""

    atoms: set[str] = field(default_factory=lambda: {"emptyHand(right_hand)", "on(obj_cup,obj_table)"})
    blocked_once: set[str] = field(default_factory=set)
    fail_motion: set[str] = field(default_factory=set)


class FakeKnowledge:
    def __init__(self, world: FakeWorld, goal: Sequence[str] = ("graspedBy(obj_human,obj_cup)",), fail: bool = False):
        self.world, self.goal, self.fail = world, tuple(goal), fail

    def infer(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs:
        if self.fail:
            raise StampError("nothing in the scene is a 'unicorn'")
        return Beliefs(tuple(sorted(percepts)), self.goal, ("constraint(hold_object,affordance,wrap)",), 0.001)

    def states(self, percepts: Sequence[str], feedback: Sequence[str] = ()) -> Beliefs:
        return self.infer(percepts, feedback)

    def bind(self, beliefs: Beliefs, plan: TaskPlanResult) -> Sequence[str]:
        return ["bound(1,affordance,wrap)"]


STEPS = [
    PrimitiveAction("approach_arm", ("right_hand", "obj_cup"), "ApproachToObject", (("affordance", "wrap"),),
                    pre=("emptyHand(right_hand)",), add=("inWorkspace(obj_cup,right_hand)",), compound="hold_object"),
    PrimitiveAction("close_hand", ("right_hand",), "OpenCloseHand", (), pre=("inWorkspace(obj_cup,right_hand)",),
                    add=("graspedBy(right_hand,obj_cup)",), delete=("emptyHand(right_hand)",), compound="hold_object"),
    PrimitiveAction("transfer_object", ("right_hand", "obj_cup", "obj_human"), "TransferObject", (),
                    pre=("graspedBy(right_hand,obj_cup)",), add=("graspedBy(obj_human,obj_cup)",),
                    delete=("graspedBy(right_hand,obj_cup)",), compound="deliver_object"),
]


class FakePlanner:
    def __init__(self, ok: bool = True):
        self.ok, self.calls = ok, 0

    def plan(self, beliefs: Beliefs) -> TaskPlanResult:
        self.calls += 1
        if not self.ok:
            return TaskPlanResult(False, (), 0.002, "proved impossible")
        return TaskPlanResult(True, ("hold_object(right_hand,obj_cup)", "deliver_object(right_hand,obj_cup,obj_human)"), 0.002)

    def decode(self, beliefs: Beliefs, plan: TaskPlanResult, bound: Sequence[str]) -> Sequence[PrimitiveAction]:
        return STEPS


class FakeRobot:
    def __init__(self, world: FakeWorld):
        self.world = world

    def perceive(self) -> Sequence[str]:
        return sorted(self.world.atoms)

    def metric_values(self, action: PrimitiveAction, percepts: Sequence[str], upcoming: Sequence[PrimitiveAction] = ()) -> Mapping[str, Any]:
        return {"target": action.args[-1]}

    def plan_motion(self, action: PrimitiveAction, values: Mapping[str, Any]) -> MotionOutcome:
        if action.name in self.world.fail_motion:
            return MotionOutcome(False, 0.01, "no IK solution")
        return MotionOutcome(True, 0.01, plan=action.name)

    def execute(self, action: PrimitiveAction, motion: MotionOutcome) -> ExecOutcome:
        if action.name in self.world.blocked_once:
            self.world.blocked_once.discard(action.name)
            return ExecOutcome(True, 1.0)  # moved, but the effect does not come about
        self.world.atoms -= set(action.delete)
        self.world.atoms |= set(action.add)
        return ExecOutcome(True, 1.0, metrics={"moved": 1.0})

    def between_actions(self, index: int, action: PrimitiveAction) -> None:
        pass


def machine(world: FakeWorld, **kw: Any) -> SystemManager:
    return SystemManager(kw.pop("knowledge", FakeKnowledge(world)), kw.pop("planner", FakePlanner()), FakeRobot(world),
                         observable=frozenset({"emptyHand", "graspedBy", "inWorkspace"}), max_retries=2, **kw)


def states(rec: Any) -> list[str]:
    return [t.state for t in rec.transitions]


def test_success_walks_every_state_of_figure_8_in_order() -> None:
    rec = machine(FakeWorld()).run()
    assert rec.success and rec.status == "ok" and rec.retries == 0
    seq = states(rec)
    assert seq[:6] == ["Standby", "GetStates", "TaskPlan", "GetConstraints", "DecodePlan", "GetCurrentAction"]
    per_action = ["GetCurrentAction", "GetSymbolicValues", "GetMetricValues", "UpdateValues", "CheckPrecondition",
                  "GetMotion", "ExecuteAction", "CheckEffect"]
    assert seq[5:5 + 8] == per_action
    assert seq[-3:] == ["GetCurrentAction", "TaskSucceeded", "Standby"]
    assert rec.executed == [s.atom for s in STEPS]
    assert rec.timings["robot_movement"] == 3.0 and rec.metrics == {"moved": 1.0}


def test_every_recorded_transition_is_one_figure_8_allows() -> None:
    world = FakeWorld(blocked_once={"close_hand"})
    rec = machine(world).run()
    seq = [TaskState(s) for s in states(rec)]
    for a, b in zip(seq, seq[1:]):
        assert b in ALLOWED[a], (a, b)


def test_missing_effect_goes_to_task_retry_then_replans_and_succeeds() -> None:
    world = FakeWorld(blocked_once={"close_hand"})
    planner = FakePlanner()
    rec = machine(world, planner=planner).run()
    assert rec.success and rec.retries == 1 and planner.calls == 2
    assert "TaskRetry" in states(rec)
    assert "effect of close_hand(right_hand) not observed" in rec.replans[0]["reason"]


def test_retries_are_bounded_and_end_in_standby_with_the_reason() -> None:
    world = FakeWorld(fail_motion={"approach_arm"})
    rec = machine(world).run()
    assert not rec.success and rec.retries == 3
    assert states(rec)[-1] == "Standby" and "no IK solution" in (rec.failure or "")


def test_no_goal_goes_straight_back_to_standby() -> None:
    world = FakeWorld()
    rec = machine(world, knowledge=FakeKnowledge(world, fail=True)).run()
    assert states(rec) == ["Standby", "GetStates", "Standby"]
    assert rec.status == "no_goal" and "unicorn" in (rec.failure or "")


def test_no_plan_retries_then_standby() -> None:
    rec = machine(FakeWorld(), planner=FakePlanner(ok=False)).run()
    assert rec.status == "no_plan" and not rec.success
    assert states(rec).count("TaskRetry") == 3 and states(rec)[-1] == "Standby"


def test_precondition_checked_against_the_world_not_the_plan() -> None:
    world = FakeWorld(atoms={"on(obj_cup,obj_table)"})  # the hand is not empty any more
    rec = machine(world).run()
    assert not rec.success
    assert "precondition of approach_arm(right_hand,obj_cup) does not hold: emptyHand(right_hand)" in rec.replans[0]["reason"]
