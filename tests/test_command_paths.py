"""One everyday command, three ways in: `stamp plan`, the shell's `infer` and `stamp run` give the
goal the command corpus gives (issue 15).  They share the knowledge manager's parse and rules;
this checks that no path reads the words its own way."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from stamp.planner.app.cli import main
from stamp.planner.app.cli_commands import load_corpus
from stamp.planner.app.data import fixture_percepts_or_none as fixture_percepts
from stamp.reasoner.knowledge import KnowledgeManager
from stamp.reasoner.shell import KnowledgeShell

CORPUS = {(p.scene, p.text): p for p in load_corpus()}
CASES = [
    ("cup_table", "Could you quickly bring me the mug?"),
    ("drinks_table", "Something cold, please"),
    ("drinks_table", "Can I have a mug of coffee?"),
    ("kitchen_fridge", "Could you fetch me some juice out of the fridge?"),
]


def corpus_goal(scene: str, text: str) -> list[str]:
    goal = CORPUS[(scene, text)].goal
    assert goal is not None
    return sorted(goal)


def shell_goal(km: KnowledgeManager, scene: str, text: str, percepts: object) -> list[str]:
    out = io.StringIO()
    shell = KnowledgeShell(km, scene, percepts, stdin=io.StringIO(), stdout=out)  # type: ignore[arg-type]
    shell.onecmd(f"infer {text}")
    line = next(x for x in out.getvalue().splitlines() if x.startswith("goal:"))
    return sorted(line.split()[1:])


@pytest.mark.sim
@pytest.mark.parametrize("scene, text", CASES, ids=[t for _, t in CASES])
def test_plan_and_shell_give_the_corpus_goal(tmp_path: Path, scene: str, text: str) -> None:
    from stamp.planner.app.runtime import RunOptions, live_percepts

    want = corpus_goal(scene, text)
    out = tmp_path / "plan.json"
    assert main(["plan", text, "--scene", scene, "--json", str(out)]) == 0  # live percepts of the built scene
    assert sorted(json.loads(out.read_text())["goal"]) == want
    km = KnowledgeManager()
    assert shell_goal(km, scene, text, fixture_percepts) == want  # the shell's default percepts
    live = live_percepts(RunOptions(scene=scene))
    assert shell_goal(km, scene, text, lambda _s: live) == want


@pytest.mark.slow
@pytest.mark.motion
def test_run_gives_the_corpus_goal_and_delivers() -> None:
    from stamp.planner.app.runtime import RunOptions, run_command

    scene, text = CASES[0]
    outcome = run_command(text, RunOptions(scene=scene))
    assert sorted(outcome["goal"]) == corpus_goal(scene, text)
    assert outcome["success"], outcome["failure"]
