"""`stamp plan` and `stamp pddl` through the knowledge manager on the case files."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from test_task import simulate

from stamp.planner import pddl
from stamp.planner.app.cli import main
from stamp.planner.app.data import fixture_percepts
from stamp.planner.symbolic import plan_command, planning_inputs
from stamp.reasoner.knowledge import KnowledgeManager

SCEN = Path(__file__).resolve().parent / "scenarios"
PERCEPTS = Path(__file__).resolve().parent / "fixtures" / "percepts"


def case(n: int) -> dict:
    return tomllib.loads(next(SCEN.glob(f"case{n}_*.toml")).read_text())


def test_plan_json_case7(tmp_path: Path) -> None:
    c = case(7)
    out = tmp_path / "plan.json"
    rc = main(["plan", c["command"], "--scene", c["scene"], "--context", *c["context"], "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    for key in ("command", "scene", "context", "goal", "states", "constraints", "compound_plan", "primitive_plan", "timings"):
        assert key in d
    assert set(d["timings"]) >= {"knowledge_reasoning", "task_planning"}
    assert [a.split("(")[0] for a in d["compound_plan"]] == ["open_container", "takeout_object", "deliver_object"]
    assert d["primitive_plan"][-1]["behavior"] == "TransferObject"


def test_plan_case8_transfers_the_tray(tmp_path: Path) -> None:
    c = case(8)
    out = tmp_path / "plan.json"
    assert main(["plan", c["command"], "--scene", c["scene"], "--context", *c["context"], "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    transfer = [p for p in d["primitive_plan"] if p["name"] == "transfer_object"][0]
    assert "obj_tray" in transfer["args"]
    assert {"key": "target_object", "value": "obj_tray"} in transfer["constraints"]


def test_pddl_files_solve(tmp_path: Path) -> None:
    c = case(7)
    assert main(["pddl", c["command"], "--scene", c["scene"], "--out", str(tmp_path)]) == 0
    sol = pddl.solve_with_pyperplan(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    assert sol is not None and len(pddl.library_steps(sol)) == 3


def test_replanning_with_the_obstacle_seen(tmp_path: Path, capsys) -> None:
    c = case(7)
    out = tmp_path / "replan.json"
    rc = main(["plan", c["command"], "--scene", c["scene"], "--context", *c["context"],
               "--percepts", str(PERCEPTS / "kitchen_fridge_open.lp"), "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["compound_plan"][0] == "relocate_obstacle(right_hand,obj_juice,obj_milk,obj_fridge)"
    assert "relocate_obstacle" in capsys.readouterr().out


def test_knowledge_manager_plans_validate() -> None:
    km = KnowledgeManager()
    for n in (7, 8):
        c = case(n)
        inf = km.infer(c["command"], c["scene"], fixture_percepts(c["scene"]), c["context"])
        init, goal, facts = planning_inputs(inf)
        d = plan_command(c["command"], c["scene"], c["context"], percepts=fixture_percepts)
        simulate(init, goal, facts, d["compound_plan"])


def test_missing_percept_file_is_bad_input(tmp_path: Path) -> None:
    assert main(["plan", "Give me a milk", "--scene", "kitchen_fridge", "--percepts", str(tmp_path / "nope.lp")]) == 2
