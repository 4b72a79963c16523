"""The scenario loader and the expectation checker, without running anything."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.planner.app.scenario import check_expectations, load_scenario
from stamp.reasoner.errors import ScenarioError

GOOD = """
case = 4
description = "deliver to the extended hand"
scene = "cup_table"
command = "Give me a cup"
context = ["extendedHand(obj_human,right)"]
seeds = [0, 3]
[expect]
goal = ["graspedBy(obj_human, obj_cup)"]
primitives_include = ["approach_arm", "transfer_object"]
metrics = { distance_to_hand_m = { max = 0.05 } }
"""


def write(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_file_loads(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, GOOD, "case4_x.toml"))
    assert (s.case, s.scene, s.seeds, s.layer, s.name) == (4, "cup_table", (0, 3), "geometric", "case4_x")
    assert s.context == ("extendedHand(obj_human,right)",)


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: t.replace('scene = "cup_table"\n', ""), "missing key 'scene'"),
        (lambda t: "bogus = 1\n" + t, "unknown key"),
        (lambda t: t.replace("seeds = [0, 3]", "seeds = []"), "'seeds'"),
        (lambda t: t.replace("[expect]", "[expect]\nsucess = true"), r"unknown \[expect\] key"),
        (lambda t: t.replace("context = [", "context = [1, "), "'context'"),
        (lambda t: "layer = 'physics'\n" + t, "'layer'"),
        (lambda t: t.replace('command = "Give me a cup"', "command = "), "not valid TOML"),
    ],
)
def test_bad_files_raise_with_the_file_and_the_key(tmp_path: Path, edit, match: str) -> None:
    p = write(tmp_path, edit(GOOD))
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(p)
    assert str(p) in str(info.value)


def test_missing_file_is_a_scenario_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.toml")


def test_expectations_pass_and_fail() -> None:
    expect = {
        "goal": ["graspedBy(obj_human, obj_cup)"],
        "primitives_include": ["approach_arm", "transfer_object"],
        "metrics": {"distance_to_hand_m": {"max": 0.05}},
        "success": True,
    }
    outcome = {
        "goal": ["graspedBy(obj_human,obj_cup)"],
        "primitive_plan": [{"action": "approach_arm(right_hand,obj_cup)"}, {"action": "close_hand(right_hand)"},
                           {"action": "transfer_object(right_hand,obj_cup,obj_human)"}],
        "success": True,
        "metrics": {"distance_to_hand_m": 0.03},
    }
    assert check_expectations(expect, outcome) == []
    outcome["metrics"] = {"distance_to_hand_m": 0.09}
    outcome["primitive_plan"] = outcome["primitive_plan"][::-1]
    problems = check_expectations(expect, outcome)
    assert any("above its max" in p for p in problems) and any("subsequence" in p for p in problems)
