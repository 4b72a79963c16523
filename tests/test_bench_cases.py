"""The Table 2 bench's pure parts: case lists, per-case summaries, the table and the target lines."""

from __future__ import annotations

import pytest

from stamp.planner.app.bench_cases import PAPER, _summary, parse_cases, table_markdown, target_lines
from stamp.reasoner.errors import StampError


def _trial(seed: int, success: bool, reasoning: float, motion: float, movement: float = 5.0) -> dict:
    timings = {"knowledge_reasoning": reasoning, "task_planning": 0.004, "motion_planning": motion,
               "robot_movement": movement, "total": reasoning + motion + 1.0}
    return {"case": 1, "seed": seed, "success": success, "failure": None if success else "no IK solution",
            "timings": timings, "calls": {"knowledge_reasoning": 2, "task_planning": 1, "motion_planning": 3}}


def test_parse_cases_ranges_and_lists() -> None:
    assert parse_cases("1-8") == list(range(1, 9))
    assert parse_cases("1,3,5") == [1, 3, 5]
    assert parse_cases("2-3,7") == [2, 3, 7]


@pytest.mark.parametrize("text", ["x", "1-", "0", "9", "1-9"])
def test_parse_cases_rejects_bad_lists(text: str) -> None:
    with pytest.raises(StampError):
        parse_cases(text)


def test_summary_takes_medians_and_keeps_failures() -> None:
    trials = [_trial(0, True, 0.004, 0.3), _trial(1, True, 0.006, 0.5), _trial(2, False, 0.020, 2.0)]
    row = _summary(1, trials)
    assert row["trials"] == 3
    assert row["success_rate"] == pytest.approx(2 / 3)
    assert row["knowledge_reasoning_s"] == pytest.approx(0.006)
    assert row["motion_planning_s"] == pytest.approx(0.5)
    assert row["motion_planning_mean_s"] == pytest.approx(0.9333, abs=1e-3)
    assert row["failures"] == ["no IK solution"]


def test_summary_of_errored_trials_has_no_times() -> None:
    row = _summary(2, [{"case": 2, "seed": 0, "success": False, "failure": "unknown word", "timings": {}}])
    assert row["success_rate"] == 0.0
    assert row["motion_planning_s"] is None
    assert "MISSES" in target_lines([row])[0]


def test_targets_met_and_missed() -> None:
    # reasoning and task planning per call (a run of two inferences: 10 ms is 5 ms a call), motion
    # planning per run, success in at least 49 of 50 trials
    good = _summary(1, [_trial(0, True, 0.008, 0.4), _trial(1, True, 0.010, 0.6)])
    bad = _summary(1, [_trial(0, True, 0.010, 1.5), _trial(1, False, 0.030, 1.7, movement=PAPER[1][4] + 1)])
    ok_line, miss_line = target_lines([good, bad])
    assert ok_line == "case 1: all targets met"
    assert "success 50% < 98%" in miss_line
    assert "motion_planning 1.60 s > 1 s" in miss_line
    assert "knowledge_reasoning 10.0 ms per call > 5 ms" in miss_line
    nearly = _summary(1, [_trial(k, k != 0, 0.008, 0.4) for k in range(50)])
    assert target_lines([nearly])[0] == "case 1: all targets met"  # 49 of 50


def test_table_puts_the_paper_beside_ours() -> None:
    row = _summary(3, [_trial(0, True, 0.005, 0.4)])
    md = table_markdown([row])
    line = next(ln for ln in md.splitlines() if ln.startswith("| 3 |"))
    assert "100% (86%)" in line  # ours (paper)
    assert "(9.06 s)" in line  # the paper's motion planning for case 3
    assert "0.40 s" in line


def test_per_call_figures() -> None:
    from stamp.planner.app.bench_cases import per_call_markdown

    t = _trial(0, True, 0.040, 0.6)
    t["calls"] = {"knowledge_reasoning": 8, "task_planning": 2, "motion_planning": 3}
    row = _summary(1, [t])
    assert row["knowledge_reasoning_per_call_s"] == pytest.approx(0.005)
    assert row["motion_planning_per_call_s"] == pytest.approx(0.2)
    assert "| 1 | 5.0 ms (8) | 2.0 ms (2) | 200.0 ms (3) |" in per_call_markdown([row])


def test_a_pour_case_is_held_to_its_pace_and_quality() -> None:
    # a pour: the robot's simulated movement at least 5x the run's wall time, 90% poured, 10% spilled at worst
    def pour(seed: int, wall: float, poured: float = 1.0, spill: float = 0.0) -> dict:
        t = _trial(seed, True, 0.008, 0.4, movement=20.0)
        t["timings"]["total"] = wall
        t["metrics"] = {"poured_fraction": poured, "spill_fraction": spill}
        return t

    fast = _summary(6, [pour(0, 3.0), pour(1, 4.0), pour(2, 3.5)])
    assert fast["pace"] == pytest.approx(20.0 / 3.5) and fast["pours"] == 3
    assert "pour" not in target_lines([fast])[0]
    slow = _summary(6, [pour(0, 5.0, poured=0.85), pour(1, 4.5, spill=0.2), pour(2, 4.2)])
    line = target_lines([slow])[0]
    assert "a pour at 4.4x real time < 5x" in line
    assert "a pour 85% poured < 90%" in line and "a pour 20% spilled > 10%" in line
    plain = _summary(1, [_trial(0, True, 0.008, 0.4)])  # no pour: no pace asked of it
    assert plain["pours"] == 0 and "pour" not in target_lines([plain])[0]
