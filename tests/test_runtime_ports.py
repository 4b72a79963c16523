"""The runtime's ports: the knowledge port reuses an answer for an unchanged world; the planner
port reads the action library once, up front, and still reports a broken one at planning time."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest

from stamp.planner.actions import predicate_names, rule_file
from stamp.planner.app.runtime import KnowledgePort, PlannerPort
from stamp.reasoner.errors import RuleError
from stamp.reasoner.paths import rules_dir


class CountingKM:
    def __init__(self) -> None:
        self.calls = 0

    def infer(self, command, scene, percepts, context, feedback=()):
        self.calls += 1
        return SimpleNamespace(states=tuple(sorted(percepts)), goal=("g",), constraints=(),
                               timings={"knowledge_reasoning": 0.005})


def test_same_percepts_reuse_the_inference() -> None:
    km = CountingKM()
    port = KnowledgePort(km, "Give me a cup", "cup_table", [])
    a = port.infer(["pose(obj_cup,1,2,3,0,0,0)", "openedHand(left_hand)"])
    b = port.infer(["openedHand(left_hand)", "pose(obj_cup,1,2,3,0,0,0)"])  # same world, other order
    assert km.calls == 1 and a.states == b.states and b.seconds < a.seconds
    port.infer(["pose(obj_cup,1,2,4,0,0,0)", "openedHand(left_hand)"])  # the cup moved a millimetre
    assert km.calls == 2
    port.infer(["pose(obj_cup,1,2,3,0,0,0)", "openedHand(left_hand)"])  # only the last answer is kept
    assert km.calls == 3


def test_predicate_names_cover_what_the_rules_read() -> None:
    names = predicate_names([rule_file("actions.lp"), rule_file("planning.lp")])
    assert {"isa", "init", "goal", "suitable", "failed", "hasDoor"} <= names
    assert "label" not in names  # the ontology's labels reach no planning rule


def test_a_broken_library_is_reported_by_the_plan(tmp_path: Path) -> None:
    bad = tmp_path / "rules"
    shutil.copytree(rules_dir(None), bad)
    (bad / "actions.lp").write_text((bad / "actions.lp").read_text() + "\nbroken(:- .\n")
    port = PlannerPort(str(bad))  # no error yet: the state machine reports it and goes to Standby
    beliefs = SimpleNamespace(raw=SimpleNamespace(states=(), goal=("graspedBy(obj_human,obj_cup)",), facts=(),
                                                  suitable=(), context=()), feedback=())
    with pytest.raises(RuleError, match=r"actions\.lp:\d+"):
        port.plan(beliefs)
