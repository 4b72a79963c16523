"""PDDL export: pyperplan solves the exported problems with plans as long as stamp's."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_task import CASES, problem

from stamp.planner import pddl
from stamp.planner.app.kitchen_gen import kitchen
from stamp.planner.task import plan


def cross_check(tmp_path: Path, init: list[str], goal: list[str], facts: list[str]) -> None:
    r = plan(init, goal, facts)
    assert r.plan is not None
    d, p = pddl.write(tmp_path, init, goal, facts)
    sol = pddl.solve_with_pyperplan(d, p)
    assert sol is not None
    assert len(pddl.library_steps(sol)) == len(r.plan)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cases_cross_check(tmp_path: Path, name: str) -> None:
    cross_check(tmp_path, *problem(name))


@pytest.mark.parametrize("objects,depth", [(6, 0), (8, 2)])
def test_generated_cross_check(tmp_path: Path, objects: int, depth: int) -> None:
    pr = kitchen(objects, depth, seed=3)
    cross_check(tmp_path, list(pr.init), list(pr.goal), list(pr.facts))


def test_domain_is_strips(tmp_path: Path) -> None:
    d, _ = pddl.write(tmp_path, *problem("kitchen_fridge_replan"))
    text = d.read_text()
    assert "(:action relocate_obstacle__right_hand__obj_juice__obj_milk__obj_fridge" in text
    assert "forall" not in text and "exists" not in text and "when" not in text
    # the negative precondition of takeout_object became a positive one on its complement
    assert "(not_obstruct obj_juice obj_milk)" in text
