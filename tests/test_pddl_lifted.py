"""The lifted (ADL) export: Fast Downward's translator reads it and finds the same ground actions."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest
from test_task import problem

from stamp.planner.actions import ground_library
from stamp.planner.app.kitchen_gen import kitchen
from stamp.planner.pddl_lifted import lifted_domain, write_lifted

needs_translator = pytest.mark.skipif(
    importlib.util.find_spec("fast_downward") is None, reason="fast-downward-translate (PyPI) not installed"
)


def test_every_plannable_action_is_a_schema() -> None:
    text, preds, derived = lifted_domain()
    for name in ("hold_object", "takeout_object", "deliver_object", "open_container", "close_container",
                 "stackup_object", "relocate_obstacle", "pour_object", "putin_object", "open_hand", "move_base"):
        assert f"(:action {name}\n" in text
    assert ":parameters (?h ?o ?p)" in text and "forall (?q)" in text
    assert derived == {"graspedby", "incontgeneric"} and "d_graspedby" in preds


@needs_translator
@pytest.mark.parametrize("name", ["kitchen_fridge_replan", "kitchen_fridge_tray", "generated"])
def test_translator_grounds_the_same_actions(tmp_path: Path, name: str) -> None:
    if name == "generated":
        k = kitchen(15, 3, seed=4)
        init, goal, facts = list(k.init), list(k.goal), list(k.facts)
    else:
        init, goal, facts = problem(name)
    d, p = write_lifted(tmp_path, init, goal, facts)
    run = subprocess.run([sys.executable, "-m", "fast_downward.translate", str(d), str(p), "--sas-file", str(tmp_path / "out.sas")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    ops = set(re.findall(r"begin_operator\n(.*)\n", (tmp_path / "out.sas").read_text()))
    mine = {a.replace("(", " ").replace(",", " ").rstrip(")") for a in ground_library(init, goal, facts).actions}
    assert ops == mine
