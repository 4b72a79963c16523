"""What the task planner and DecodePlan read once and reuse: the same answers as a fresh read, and an
edited rule file is read again (its version is its path and mtime)."""

from __future__ import annotations

import os
import time
import shutil
from pathlib import Path

import pytest
from test_task import problem

from stamp.planner.actions import declarations, read_schemas, rule_file
from stamp.planner.decompose import decompose
from stamp.planner.task import plan
from stamp.reasoner.errors import RuleError
from stamp.reasoner.paths import rules_dir
from stamp.reasoner.solver import Session


def copy_rules(tmp_path: Path) -> Path:
    dst = tmp_path / "rules"
    shutil.copytree(rules_dir(None), dst)
    return dst


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    stat = path.stat()
    path.write_text(text.replace(old, new), encoding="utf-8")
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000_000))  # a new version even within one tick


def test_declarations_are_those_of_a_fresh_grounding() -> None:
    s = Session([rule_file("actions.lp")], args=["--warn=none"])
    s.ground()
    syms = s.solve_or_raise(shown=False).symbols
    schemas, observable = declarations()
    assert schemas == read_schemas(syms)
    assert observable == {str(x.arguments[0]) for x in syms if x.match("observable", 1)}
    assert "graspedBy" in observable and schemas["close_hand"].behavior == "OpenCloseHand"


def test_decompose_reads_an_edited_library_again(tmp_path: Path) -> None:
    rules = copy_rules(tmp_path)
    init, goal, facts = problem("cup_table")
    r = plan(init, goal, facts, rules=rules)
    assert r.plan is not None
    before = {p.name: p.behavior for p in decompose(r.plan, rules=rules)}
    assert before["close_hand"] == "OpenCloseHand"
    edit(rules / "actions.lp", 'behavior(close_hand, "OpenCloseHand")', 'behavior(close_hand, "Squeeze")')
    after = {p.name: p.behavior for p in decompose(r.plan, rules=rules)}
    assert after["close_hand"] == "Squeeze" and after["open_hand"] == "OpenCloseHand"
    # and an observable fluent no longer declared is no longer a condition the executive checks
    edit(rules / "actions.lp", "observable(openedHand).", "")
    steps = decompose(r.plan, rules=rules)
    assert not any("openedHand" in c for p in steps for c in (*p.pre, *p.add))


def test_decompose_reports_a_broken_library_by_file_and_line(tmp_path: Path) -> None:
    rules = copy_rules(tmp_path)
    init, goal, facts = problem("cup_table")
    r = plan(init, goal, facts, rules=rules)
    assert r.plan is not None
    decompose(r.plan, rules=rules)  # parsed and declared once
    edit(rules / "actions.lp", "inherits(affordance, approach_arm).", "inherits(affordance, approach_arm")
    with pytest.raises(RuleError, match=r"actions\.lp:\d+:\d+"):
        decompose(r.plan, rules=rules)


def test_pruning_is_dropped_only_when_its_relaxed_levels_stop_short_of_the_goal() -> None:
    # planning.lp's pruned_short: instead of a pruned search that finds this level by level and
    # gives way to the complete one, the complete search from the start -- with the same plan
    from stamp.planner.app.kitchen_gen import kitchen
    from stamp.planner.task import TaskPlanner

    init, goal, facts = problem("cup_table")
    kept = plan(init, goal, facts)
    assert kept.solved and kept.stats["pruned"] == 1.0
    p = kitchen(8, 0, seed=2)
    init = [s for s in p.init if not s.startswith("emptyHand")]
    init += ["graspedBy(left_hand,obj_cup_a)", "graspedBy(right_hand,obj_cup_b)"]
    facts = list(p.facts) + ["isa(obj_cup_a,cup)", "isa(obj_cup_b,cup)"]
    dropped = plan(init, list(p.goal), facts)
    complete = TaskPlanner()._plan(init, list(p.goal), facts, False, time.perf_counter())
    assert dropped.stats["pruned"] == 0.0 and dropped.plan is not None and complete.plan is not None
    assert dropped.plan.as_strings() == complete.plan.as_strings()


def fresh() -> None:
    """Forget everything parsed and read (as a new process would start)."""
    from stamp.planner import actions

    for cache in (actions._PARSED, actions._NAMES, actions._DECLARED, actions._FACTS):
        cache.clear()


def outcome(init: list[str], goal: list[str], facts: list[str]) -> tuple:
    r = plan(init, goal, facts)
    assert r.plan is not None
    return r.status, r.plan.as_strings(), r.messages, [p.as_dict() for p in decompose(r.plan, ["constraint(transfer_object,robot_group,dual_arm)"])]


def test_calls_of_one_command_reuse_parsed_facts_with_the_fresh_answers() -> None:
    # the same static facts, states that change between the calls (the cup taken, then handed over
    # halfway): every answer is the one a fresh process gives
    init, goal, facts = problem("cup_table")
    held = [s for s in init if s not in ("emptyHand(right_hand)", "openedHand(right_hand)", "on(obj_mug,obj_table)")]
    held.append("graspedBy(right_hand,obj_mug)")
    calls = [init, held, init, held]
    fresh()
    again = [outcome(i, goal, facts) for i in calls]
    first = []
    for i in calls:
        fresh()
        first.append(outcome(i, goal, facts))
    assert again == first
    assert "hold_object(right_hand,obj_mug,obj_table)" in again[0][1]
    assert again[1][1] == ["deliver_object(right_hand,obj_mug,obj_human)"]


def test_a_malformed_fact_is_reported_by_the_session() -> None:
    init, goal, facts = problem("cup_table")
    with pytest.raises(RuleError, match=r"<block>:\d+:\d+"):
        plan(init, goal, [*facts, "isa(obj_mug,"])
