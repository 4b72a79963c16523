"""`stamp perceive`, `stamp render`, `stamp bench sim` through the CLI entry point."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stamp.planner.app.cli import main

pytestmark = pytest.mark.sim


def test_perceive_prints_percepts_and_states(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_json = tmp_path / "p.json"
    assert main(["perceive", "--scene", "kitchen_fridge", "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    assert "door(obj_fridge,0)." in text and "gripper(left_hand,100)." in text
    data = json.loads(out_json.read_text())
    assert data["scene"] == "kitchen_fridge"
    assert "closed(obj_fridge)" in data["states"]
    assert any(p.startswith("rpose(obj_milk,") for p in data["percepts"])


def test_render_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "cup.png"
    assert main(["render", "--out", str(out), "--width", "160", "--height", "120"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "--out", str(tmp_path / "x.jpg")]) == 2
    assert main(["perceive", "--scene", "moon_base"]) == 2
    err = capsys.readouterr().err
    assert "expected a .png" in err and "unknown scene 'moon_base'" in err


def test_bench_sim_writes_its_figures(tmp_path: Path) -> None:
    out = tmp_path / "sim.json"
    assert main(["bench", "sim", "--trials", "1", "--scenes", "cup_table", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["kind"] == "sim" and "machine" in data
    row = data["per_scene"][0]
    assert row["scene"] == "cup_table" and row["build_s"] > 0 and row["steps_per_s"] > 0
    assert data["ik"]["position"]["success_rate"] > 0.9
