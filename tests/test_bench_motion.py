"""`stamp bench motion`: a case runs through the whole system, every motion planned twice (stamp and plain OMPL)."""

from __future__ import annotations

import json
from pathlib import Path

from stamp.planner.app.cli import main
from stamp.planner.app.bench_motion import target_lines


def test_one_case_through_the_cli(tmp_path: Path, capsys) -> None:
    out = tmp_path / "motion.json"
    assert main(["bench", "motion", "--trials", "1", "--cases", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["kind"] == "motion" and data["cases_not_covered"] == [2, 3, 4, 5, 6, 7, 8]
    row = data["per_case"][0]
    assert row["case"] == 1 and row["success_rate"] == 1.0
    assert row["queries"] >= 3 and row["baseline"]["queries"] >= 3  # approach, close, base move, transfer ...
    assert row["checks_per_s"] > 0
    assert "case 1:" in capsys.readouterr().out


def test_targets() -> None:
    rows = [{"case": 1, "median_s": 0.4, "planner_success_rate": 1.0},
            {"case": 7, "median_s": 1.8, "planner_success_rate": 0.95}]
    ok, miss = target_lines({"per_case": rows})
    assert ok == "case 1: targets met"
    assert "motion planning 1.80 s > 1 s" in miss and "planner queries 95.0% < 99%" in miss
