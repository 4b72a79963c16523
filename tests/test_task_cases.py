"""The eight case files through the knowledge manager: plans, inherited constraints, validation, PDDL."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from test_task import simulate

from stamp.planner import pddl
from stamp.planner.app.data import fixture_percepts
from stamp.planner.symbolic import planning_inputs
from stamp.planner.decompose import decompose
from stamp.planner.task import plan
from stamp.reasoner.knowledge import KnowledgeManager

SCEN = Path(__file__).resolve().parent / "scenarios"
FILES = sorted(SCEN.glob("case*.toml"))

# compound plans by action name: what the goal asks for, whatever the social constraints
EXPECT = {
    1: ["hold_object", "deliver_object"], 2: ["hold_object", "deliver_object"],
    3: ["hold_object", "deliver_object"], 4: ["hold_object", "deliver_object"],
    5: ["hold_object", "pour_object"], 6: ["hold_object", "pour_object"],
    7: ["open_container", "takeout_object", "deliver_object"],
    8: ["open_container", "takeout_object", "move_base", "stackup_object", "hold_object", "deliver_object"],
}


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()  # read-only here: the ontology is loaded once for the module


def inputs(km: KnowledgeManager, path: Path) -> tuple[dict, object, tuple[list[str], list[str], list[str]]]:
    case = tomllib.loads(path.read_text())
    inf = km.infer(case["command"], case["scene"], fixture_percepts(case["scene"]), case.get("context", []))
    return case, inf, planning_inputs(inf)


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_case_plan(km: KnowledgeManager, path: Path, tmp_path: Path) -> None:
    case, inf, (init, goal, facts) = inputs(km, path)
    r = plan(init, goal, facts)
    assert r.solved and r.plan is not None
    steps = r.plan.as_strings()
    assert [s.split("(")[0] for s in steps] == EXPECT[case["case"]]
    simulate(init, goal, facts, steps)
    # the exported PDDL: pyperplan finds a plan of the same length
    d, p = pddl.write(tmp_path, init, goal, facts)
    sol = pddl.solve_with_pyperplan(d, p)
    assert sol is not None and len(pddl.library_steps(sol)) == len(steps)


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_case_constraints_reach_the_primitives(km: KnowledgeManager, path: Path) -> None:
    case, inf, (init, goal, facts) = inputs(km, path)
    r = plan(init, goal, facts)
    assert r.plan is not None
    bound = km.constraints_for_plan(inf, r.plan.as_strings())
    atoms = [*inf.constraints, *(f"bound({b.step + 1},{b.action},{b.key},{b.value})" for b in bound)]
    prims = decompose(r.plan, atoms)
    got = {(p.name, k, v) for p in prims for k, v in p.constraints}
    for c in inf.constraints:
        kind, key, value = c[len("constraint("):-1].split(",")
        receiver = "approach_arm" if kind == "hold_object" else kind  # Figure 9: hold_object -> approach_arm
        assert (receiver, key, value) in got, (c, sorted(got))
    if not inf.constraints:
        assert got == set()


def test_case5_pours_into_the_suitable_cup(km: KnowledgeManager) -> None:
    _, inf, (init, goal, facts) = inputs(km, next(f for f in FILES if f.name.startswith("case5")))
    r = plan(init, goal, facts)
    assert r.plan is not None
    pour = r.plan.as_strings()[-1]
    cup = [s.split(",")[1].rstrip(")") for s in inf.suitable if "obj_coffee" in s]
    assert cup and pour.split(",")[2] == cup[0]
