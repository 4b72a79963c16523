"""What the task planner reuses between calls is correct: DecodePlan on the planner's own grounding,
the parse caches of the rule files (by path and mtime)."""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

import pytest
from test_task import problem

import stamp.planner.decompose as decompose_module
from stamp.planner.app.kitchen_gen import kitchen
from stamp.planner.decompose import decompose
from stamp.planner.task import plan
from stamp.planner.types import PlanStatus
from stamp.reasoner.paths import rules_dir

CONSTRAINTS = ["constraint(hold_object,affordance,wrap)", "constraint(transfer_object,affordance,grasp)"]


def copy_of(p):  # equal by value, another object: DecodePlan cannot use the planner's grounding for it
    return dataclasses.replace(p)


def edit(path: Path, text: str) -> None:
    """Append ``text`` and move the mtime on, so that a cache keyed by it cannot miss the edit."""
    st = path.stat()
    path.write_text(path.read_text() + text)
    os.utime(path, (st.st_atime, st.st_mtime + 10))


def test_decoding_on_the_planners_grounding_equals_a_session_of_its_own(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("cup_table", "kitchen_fridge", "kitchen_fridge_tray", "kitchen_fridge_replan", "drinks_coffee"):
        init, goal, facts = problem(name)
        r = plan(init, goal, facts)
        assert r.plan is not None and r.plan.steps
        alone = decompose(copy_of(r.plan), CONSTRAINTS)
        r = plan(init, goal, facts)
        with monkeypatch.context() as m:  # the plan just made is decoded where it was planned: no session of its own
            m.setattr(decompose_module, "session", lambda *a, **k: pytest.fail("DecodePlan grounded the library again"))
            live = decompose(r.plan, CONSTRAINTS)
        assert live == alone and live, name
        assert decompose(r.plan, CONSTRAINTS) == alone  # a second decoding of the same plan: a session of its own


def test_two_problems_in_one_process_each_get_their_own_plan_and_primitives() -> None:
    a, b = problem("cup_table"), problem("kitchen_fridge")
    ra, rb = plan(*a), plan(*b)  # the planner's grounding kept is b's now
    assert ra.plan is not None and rb.plan is not None and ra.plan.as_strings() != rb.plan.as_strings()
    da, db = decompose(ra.plan, CONSTRAINTS), decompose(rb.plan, CONSTRAINTS)
    assert da == decompose(copy_of(ra.plan), CONSTRAINTS) and db == decompose(copy_of(rb.plan), CONSTRAINTS)
    assert [p.name for p in da] != [p.name for p in db]
    assert plan(*a).plan == ra.plan and plan(*b).plan == rb.plan


def test_a_rule_file_edited_between_the_plan_and_its_decoding_is_read(tmp_path: Path) -> None:
    rules = tmp_path / "rules"
    shutil.copytree(rules_dir(None), rules)
    init, goal, facts = problem("cup_table")
    before = decompose(plan(init, goal, facts, rules=rules).plan, CONSTRAINTS, rules)
    assert {p.name: p.constraints for p in before}["approach_arm"] == (("affordance", "wrap"),)
    # decompose.lp edited after the plan was made: its new rule applies to the plan's decoding
    r = plan(init, goal, facts, rules=rules)
    edit(rules / "decompose.lp", "\npcon(T, K, checked, yes) :- prim(T, K, _, _).\n")
    got = decompose(r.plan, CONSTRAINTS, rules)
    assert all(("checked", "yes") in p.constraints for p in got) and len(got) == len(before)
    # actions.lp edited after the plan was made: the decoding grounds the edited library, not the planner's
    r = plan(init, goal, facts, rules=rules)
    edit(rules / "actions.lp", "\ninherits(affordance, close_hand).\n")
    got = {p.name: p.constraints for p in decompose(r.plan, CONSTRAINTS, rules)}
    assert ("affordance", "wrap") in got["close_hand"]


def test_a_library_edited_between_two_plans_is_read(tmp_path: Path) -> None:
    rules = tmp_path / "rules"
    shutil.copytree(rules_dir(None), rules)
    init, goal, facts = problem("cup_table")
    assert plan(init, goal, facts, rules=rules).status is PlanStatus.SOLVED
    text = (rules / "actions.lp").read_text()
    assert "plannable(deliver_object)." in text
    (rules / "actions.lp").write_text(text.replace("plannable(deliver_object).", ""))
    st = (rules / "actions.lp").stat()
    os.utime(rules / "actions.lp", (st.st_atime, st.st_mtime + 10))
    assert plan(init, goal, facts, rules=rules).status is PlanStatus.UNSOLVABLE_PROVEN  # nothing delivers any more


def test_a_planning_encoding_that_expands_nothing_still_decodes_right(tmp_path: Path) -> None:
    rules = tmp_path / "rules"
    shutil.copytree(rules_dir(None), rules)
    text = (rules / "planning.lp").read_text()
    assert "#const expand_upto = 8." in text
    (rules / "planning.lp").write_text(text.replace("#const expand_upto = 8.", "#const expand_upto = 0."))
    init, goal, facts = problem("kitchen_fridge")
    r = plan(init, goal, facts, rules=rules)
    assert decompose(r.plan, CONSTRAINTS, rules) == decompose(copy_of(r.plan), CONSTRAINTS, rules)


def test_a_room_with_many_movable_things_decodes_in_a_session_of_its_own() -> None:
    p = kitchen(12, 2, seed=0)  # more movable things than planning.lp expands the trees for
    r = plan(list(p.init), list(p.goal), list(p.facts))
    assert r.plan is not None and r.plan.steps
    assert decompose(r.plan, CONSTRAINTS) == decompose(copy_of(r.plan), CONSTRAINTS)
