"""Task planner: the cases' plans from hand-written states, re-planning, no-plan vs limit, validation."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.planner.actions import ground_library
from stamp.planner.app.kitchen_gen import kitchen
from stamp.planner.task import Limits, plan, split_problem
from stamp.planner.types import PlanStatus
from stamp.reasoner.knowledge import read_facts

FIX = Path(__file__).parent / "fixtures" / "task"


def problem(name: str) -> tuple[list[str], list[str], list[str]]:
    return split_problem(read_facts(FIX / "common.lp") + read_facts(FIX / f"{name}.lp"))


def simulate(init: list[str], goal: list[str], facts: list[str], steps: list[str]) -> None:
    """An independent check: apply each step's preconditions and effects as actions.lp defines them."""
    lib = ground_library(init, goal, facts)
    state = set(lib.initially)

    def closure(s: set[str]) -> set[str]:
        s = set(s)
        changed = True
        while changed:
            changed = False
            for head, body in lib.derived:
                if head not in s and all(b in s for b in body):
                    s.add(head)
                    changed = True
        return s

    for a in steps:
        act = lib.actions[a]
        now = closure(state)
        assert all(p in now for p in act.pre), (a, [p for p in act.pre if p not in now])
        assert not any(n in now for n in act.npre), (a, act.npre)
        state = (state - set(act.delete)) | set(act.add)
    final = closure(state)
    assert all(g in final for g in goal), [g for g in goal if g not in final]


CASES = {
    "cup_table": ["open_hand(right_hand)", "hold_object(right_hand,obj_mug,obj_table)", "deliver_object(right_hand,obj_mug,obj_human)"],
    "drinks_coffee": ["open_hand(right_hand)", "hold_object(right_hand,obj_coffee,obj_table)", "pour_object(right_hand,obj_coffee,obj_mug,obj_table)"],
    "drinks_juice": ["open_hand(right_hand)", "hold_object(right_hand,obj_juice,obj_table)", "pour_object(right_hand,obj_juice,obj_glass,obj_table)"],
    "kitchen_fridge": ["open_container(right_hand,obj_fridge)", "takeout_object(right_hand,obj_milk,obj_fridge)", "deliver_object(right_hand,obj_milk,obj_human)"],
    "kitchen_fridge_replan": ["relocate_obstacle(right_hand,obj_juice,obj_milk,obj_fridge)", "takeout_object(right_hand,obj_milk,obj_fridge)", "deliver_object(right_hand,obj_milk,obj_human)"],
    "kitchen_fridge_tray": ["open_container(right_hand,obj_fridge)", "takeout_object(right_hand,obj_milk,obj_fridge)", "move_base(obj_table)", "stackup_object(right_hand,obj_milk,obj_tray,obj_table)", "hold_object(right_hand,obj_tray,obj_table)", "deliver_object(right_hand,obj_tray,obj_human)"],
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_case_plans_are_shortest_and_valid(name: str) -> None:
    init, goal, facts = problem(name)
    r = plan(init, goal, facts)
    assert r.status is PlanStatus.SOLVED
    assert r.plan is not None and r.plan.as_strings() == CASES[name]
    simulate(init, goal, facts, r.plan.as_strings())


def test_same_input_same_plan() -> None:
    init, goal, facts = problem("kitchen_fridge_tray")
    assert plan(init, goal, facts).plan == plan(init, goal, facts).plan


def test_suitable_cup_changes_the_plan() -> None:
    init, goal, facts = problem("drinks_coffee")
    swapped = [f.replace("suitable(obj_coffee,obj_mug)", "suitable(obj_coffee,obj_glass)") for f in facts]
    r = plan(init, goal, swapped)
    assert r.plan is not None and r.plan.as_strings()[-1] == "pour_object(right_hand,obj_coffee,obj_glass,obj_table)"


def test_obstacle_chain_is_cleared_in_order() -> None:
    p = kitchen(12, 3, seed=1)
    r = plan(list(p.init), list(p.goal), list(p.facts))
    assert r.plan is not None
    steps = r.plan.as_strings()
    relocs = [s.split(",")[1] for s in steps if s.startswith("relocate_obstacle")]
    assert relocs == ["obj_ob3", "obj_ob2", "obj_ob1"]
    assert steps[0].startswith("open_container")
    simulate(list(p.init), list(p.goal), list(p.facts), steps)


def test_closed_door_is_opened_first() -> None:
    init, goal, facts = problem("kitchen_fridge_replan")
    init = [s for s in init if s != "opened(obj_fridge)"] + ["closed(obj_fridge)"]
    r = plan(init, goal, facts)
    assert r.plan is not None and r.plan.as_strings()[0] == "open_container(right_hand,obj_fridge)"


def test_impossible_goal_is_proven() -> None:
    init, goal, facts = problem("cup_table")
    r = plan(init, ["graspedBy(obj_human,obj_teapot)"], facts)
    assert r.status is PlanStatus.UNSOLVABLE_PROVEN and r.plan is None


def test_horizon_limit_is_not_a_proof() -> None:
    init, goal, facts = problem("kitchen_fridge_tray")
    r = plan(init, goal, facts, limits=Limits(max_horizon=4))
    assert r.status is PlanStatus.UNSOLVABLE_INCOMPLETELY
    assert "horizon" in r.reason


def test_time_limit_is_not_a_proof() -> None:
    p = kitchen(30, 4)
    r = plan(list(p.init), list(p.goal), list(p.facts), limits=Limits(time_s=0.0))
    assert r.status is PlanStatus.UNSOLVABLE_INCOMPLETELY and "time" in r.reason


def test_goal_already_true_is_an_empty_plan() -> None:
    init, goal, facts = problem("cup_table")
    r = plan(init + ["graspedBy(obj_human,obj_mug)"], goal, facts)
    assert r.solved and r.plan is not None and len(r.plan) == 0


def test_object_pruning_falls_back_to_the_complete_search() -> None:
    # both hands hold things the goal does not mention: relevance pruning finds no plan, the
    # complete search frees a hand first
    p = kitchen(8, 0, seed=2)
    init = [s for s in p.init if not s.startswith("emptyHand")]
    init += ["graspedBy(left_hand,obj_cup_a)", "graspedBy(right_hand,obj_cup_b)"]
    facts = list(p.facts) + ["isa(obj_cup_a,cup)", "isa(obj_cup_b,cup)"]
    r = plan(init, list(p.goal), facts)
    # (planning.lp finds the pruned actions' relaxed levels short of the goal: no pruned search first)
    assert r.solved and r.plan is not None and r.stats["pruned"] == 0.0 and "pruned_attempt_s" not in r.stats
    assert len(r.plan) == 4  # put a cup down (into the fridge it opens) or hand it over, then the milk
    simulate(init, list(p.goal), facts, r.plan.as_strings())


def test_memory_limit_is_not_a_proof() -> None:
    init, goal, facts = problem("kitchen_fridge_tray")
    r = plan(init, goal, facts, limits=Limits(memory_mb=1))
    assert r.status is PlanStatus.UNSOLVABLE_INCOMPLETELY and "memory" in r.reason
