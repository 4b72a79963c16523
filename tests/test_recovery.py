"""Failure feedback (issues 6 and 8): what failed reaches the task planner as facts, the rules choose
the alternative, the facts live for one command, and a failed command leaves the process ready."""

from __future__ import annotations

from typing import Any, Sequence

from test_system import STEPS, FakePlanner, FakeWorld, machine
from test_task import problem

from stamp.planner.decompose import decompose
from stamp.planner.system import Beliefs, TaskPlanResult, failure_facts
from stamp.planner.task import plan

HOLD = "hold_object(right_hand,obj_mug,obj_table)"
REACH = "approach_arm(right_hand,obj_mug,obj_table)"
SEEN = ["on(obj_mug,obj_table)", "emptyHand(right_hand)", "emptyHand(left_hand)"]


def mug(feedback: Sequence[str] = ()) -> tuple[list[str], list[str]]:
    """Case 1's mug problem planned with ``feedback``: (compound plan, primitive plan)."""
    init, goal, facts = problem("cup_table")
    r = plan(init, goal, [*facts, *feedback])
    assert r.plan is not None, r.messages
    return r.plan.as_strings(), [str(p) for p in decompose(r.plan)]


def reach_failed(n: int, seen: Sequence[str] = SEEN) -> list[str]:
    from stamp.planner.system import PrimitiveAction

    a = PrimitiveAction("approach_arm", ("right_hand", "obj_mug", "obj_table"), "ApproachToObject", (), compound=HOLD)
    return failure_facts(n, "motion", a, "goal in collision", seen)


def test_failure_facts_name_the_plan_stage_primitive_compound_and_the_world() -> None:
    facts = reach_failed(2)
    assert facts[0] == f"failed(2,motion,{REACH},{HOLD})"
    assert facts[1] == 'failure_reason(2,"goal in collision")'
    assert "failed_when(2,on(obj_mug,obj_table))" in facts


def test_without_feedback_the_robot_at_the_table_does_not_drive() -> None:
    _, prims = mug()
    assert "approach_base(obj_table)" not in prims and REACH in prims


def test_a_reach_that_failed_from_where_the_robot_stood_makes_it_drive_there_first() -> None:
    compound, prims = mug(reach_failed(1))
    assert HOLD in compound  # the same hand still: only the stand was wrong
    assert prims.index("approach_base(obj_table)") < prims.index(REACH)


def test_a_reach_that_failed_right_after_driving_there_does_not_drive_again() -> None:
    _, prims = mug(["done(1,1,approach_base(obj_table))", *reach_failed(1)])
    assert "approach_base(obj_table)" not in prims  # the record says the base is at the table


def test_the_same_failure_twice_in_the_same_world_moves_to_the_other_hand() -> None:
    compound, prims = mug([*reach_failed(1), "done(2,1,approach_base(obj_table))", *reach_failed(2)])
    assert HOLD not in compound
    assert any(a.startswith("hold_object(left_hand,obj_mug") for a in compound), compound
    assert "approach_arm(left_hand,obj_mug,obj_table)" in prims


def test_the_same_failure_twice_in_a_changed_world_is_tried_again() -> None:
    # between the two failures the mug was held by the other hand (a state about its objects changed)
    first = reach_failed(1, [*SEEN, "graspedBy(left_hand,obj_mug)"])
    compound, _ = mug([*first, "done(2,1,approach_base(obj_table))", *reach_failed(2)])
    assert HOLD in compound


def test_precondition_failures_change_nothing_by_themselves() -> None:
    from stamp.planner.system import PrimitiveAction

    a = PrimitiveAction("approach_arm", ("right_hand", "obj_mug", "obj_table"), "ApproachToObject", (), compound=HOLD)
    twice = failure_facts(1, "precondition", a, "does not hold", SEEN) + failure_facts(2, "precondition", a, "x", SEEN)
    assert mug(twice) == mug()


class RecordingPlanner(FakePlanner):
    def __init__(self) -> None:
        super().__init__()
        self.feedback: list[tuple[str, ...]] = []

    def plan(self, beliefs: Beliefs) -> TaskPlanResult:
        self.feedback.append(beliefs.feedback)
        return super().plan(beliefs)


def test_the_system_manager_feeds_each_failure_to_the_next_plan_of_the_same_command_only() -> None:
    world = FakeWorld(blocked_once={"close_hand"})
    planner = RecordingPlanner()
    m = machine(world, planner=planner)
    rec = m.run()
    assert rec.success and len(planner.feedback) == 2
    assert planner.feedback[0] == ()
    second = planner.feedback[1]
    assert f"done(1,1,{STEPS[0].atom})" in second
    assert any(f.startswith("failed(1,effect,close_hand(right_hand),hold_object)") for f in second), second
    assert any(f.startswith("failed_when(1,") for f in second)
    assert rec.feedback == [*second, *(f"done(2,{i},{s.atom})" for i, s in enumerate(STEPS, 1))]
    m.run()  # the next command starts with no failures
    assert planner.feedback[2] == ()


def test_a_motion_failure_is_recorded_with_its_reason() -> None:
    world = FakeWorld(fail_motion={"approach_arm"})
    planner = RecordingPlanner()
    machine(world, planner=planner).run()
    last = planner.feedback[-1]
    assert any(f.startswith("failed(1,motion,approach_arm(right_hand,obj_cup),hold_object)") for f in last)
    assert 'failure_reason(1,"no IK solution")' in last


def test_after_a_failed_command_the_next_command_in_the_same_process_succeeds() -> None:
    from stamp.planner.app.runtime import RunOptions, run_command

    # the cup slips right after the grasp and no retry is allowed: the command fails mid-way
    failed: dict[str, Any] = run_command("Give me a cup", RunOptions(faults={"kind": "grasp_slip", "before": "approach_base"},
                                                                    max_retries=0))
    assert not failed["success"] and failed["status"] == "failed" and failed["feedback"]
    ok = run_command("Give me a cup", RunOptions())
    assert ok["success"] and ok["retries"] == 0 and ok["feedback"] == [
        f"done(1,{i},{a})" for i, a in enumerate(ok["executed"], 1)]


def test_when_nothing_is_left_the_planner_says_what_it_would_not_plan_again() -> None:
    init, goal, facts = problem("cup_table")
    for hand in ("right_hand", "left_hand"):
        from stamp.planner.system import PrimitiveAction

        a = PrimitiveAction("approach_arm", (hand, "obj_mug", "obj_table"), "ApproachToObject", (),
                            compound=f"hold_object({hand},obj_mug,obj_table)")
        facts += failure_facts(1 if hand == "right_hand" else 3, "motion", a, "no IK solution", SEEN)
        facts += failure_facts(2 if hand == "right_hand" else 4, "motion", a, "no IK solution", SEEN)
    r = plan(init, goal, facts)
    assert r.plan is None
    assert "not planned again after failing twice: hold_object(left_hand,obj_mug,obj_table), " \
           "hold_object(right_hand,obj_mug,obj_table)" in r.reason
