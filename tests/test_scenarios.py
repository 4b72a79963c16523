"""Every scenario file under tests/scenarios/ is its own test (id = file name), run end to end.

Symbolic scenarios run the knowledge manager and the task planner on live percepts of the built
scene; geometric ones run the whole system in the simulator (``stamp run``) for each of their seeds.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.planner.app.scenario import run_scenario_file
from stamp.planner.app.scenario import discover, load_scenario

FILES = discover(Path(__file__).parent / "scenarios")


def test_every_scenario_has_a_description_and_expectations() -> None:
    assert FILES, "no scenario files"
    for f in FILES:
        s = load_scenario(f)
        assert s.description and s.expect, f.name
    cases = sorted(load_scenario(f).case for f in FILES if f.name.startswith("case"))
    assert cases == list(range(1, 9)), cases


@pytest.mark.slow
@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_scenario(path: Path) -> None:
    result = run_scenario_file(str(path))
    problems = [f"seed {r['seed']}: {p}" for r in result["runs"] for p in r["problems"]]
    assert not problems, "\n".join(problems)
