"""Fast Downward as the planning bench's peer: the lama-first spelling a build accepts, and a run
without a plan reported as failed (fake builds written here, no timing)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from stamp.planner import fast_downward as fdw
from stamp.planner.app.bench_planning import fd_summary, scaling


def _script(path: Path, body: str) -> str:
    path.write_text(f"#!{sys.executable}\nimport sys, pathlib\n{body}")
    path.chmod(0o755)
    return str(path)


def _search_binary(tmp: Path, spelling: int, exit_code: int = 0, plan_steps: int = 3) -> str:
    """A stand-in for ``downward`` of one release: ``--help`` knows that release's features, and a
    search refuses any lama-first spelling but its own (as a real build does) or fails with ``exit_code``."""
    features, options = fdw.SPELLINGS[spelling]
    return _script(tmp / "downward", f"""
args = sys.argv[1:]
if args[:1] == ["--help"]:
    sys.exit(0 if set(args[1:]) <= {set(features)!r} else 134)
sys.stdin.read()
if args != {list(options)!r}:
    print("Usage error occurred.")
    sys.exit(33)
if {exit_code}:
    print("Search stopped without finding a solution.")
    sys.exit({exit_code})
pathlib.Path("sas_plan").write_text("".join(f"(step{{i}})\\n" for i in range({plan_steps})) + "; cost = 3\\n")
""")


def _driver(tmp: Path, exit_code: int = 0) -> str:
    """A stand-in for ``fast-downward.py``: wants ``--alias lama-first`` and ``--plan-file``."""
    return _script(tmp / "fast-downward.py", f"""
args = sys.argv[1:]
assert args[:2] == ["--alias", "lama-first"], args
plan = pathlib.Path(args[args.index("--plan-file") + 1])
if {exit_code}:
    print("Search stopped without finding a solution.", file=sys.stderr)
    sys.exit({exit_code})
plan.write_text("(a x)\\n(b y)\\n; cost = 2 (unit cost)\\n")
""")


def test_the_spelling_the_binary_registers_is_chosen(tmp_path: Path) -> None:
    new = fdw.search_options(_search_binary(tmp_path, 0))
    assert new[0] == "--search" and new[1].startswith("let(hlm,eval_modify_costs(landmark_sum(")
    (tmp_path / "old").mkdir()
    old = fdw.search_options(_search_binary(tmp_path / "old", 2))
    assert old[:2] == ["--evaluator", "hlm=lmcount(lm_factory=lm_reasonable_orders_hps(lm_rhw()),transform=adapt_costs(one),pref=false)"]


def test_a_binary_with_no_known_spelling_is_refused(tmp_path: Path) -> None:
    fake = _script(tmp_path / "downward", "sys.exit(134 if sys.argv[1:2] == ['--help'] else 0)")
    with pytest.raises(fdw.FastDownwardError, match="none of the known spellings"):
        fdw.search_options(fake)
    with pytest.raises(fdw.FastDownwardError, match="no such file"):
        fdw.search_options(str(tmp_path / "missing"))


def test_driver_is_told_the_alias_and_its_plan_is_counted(tmp_path: Path) -> None:
    fd = _driver(tmp_path)
    assert fdw.is_driver(fd)
    r = fdw.solve(fd, tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path, timeout=60)
    assert r.status == "solved" and r.length == 2 and r.seconds is not None and r.error == ""


def test_failed_driver_run_has_no_time(tmp_path: Path) -> None:
    r = fdw.solve(_driver(tmp_path, exit_code=12), tmp_path / "d.pddl", tmp_path / "p.pddl", tmp_path, timeout=60)
    assert r.status == "failed" and r.seconds is None and r.length is None
    assert "exit 12" in r.error and "unsolved" in r.error


needs_translator = pytest.mark.skipif(importlib.util.find_spec("fast_downward") is None,
                                      reason="fast-downward-translate (PyPI) not installed")


@needs_translator
def test_bench_row_of_a_failed_search_says_failed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fd = _search_binary(tmp_path, 1, exit_code=12)
    rows = scaling(1, None, 60.0, sizes=(6,), depths=(1,), fast_downward_path=fd)
    (row,) = rows
    assert row["fd_status"] == "failed" and row["fd_s"] is None and row["fd_len"] is None
    assert "exit 12" in row["fd_error"] and "unsolved" in row["fd_error"]
    out = capsys.readouterr().out
    assert "fast downward FAILED: exit 12" in out
    assert fd_summary(rows) == [] and "found no plan in 1 of 1" in capsys.readouterr().out


@needs_translator
@pytest.mark.parametrize("spelling", range(len(fdw.SPELLINGS)))
def test_bench_row_of_a_solved_search_has_time_and_length(tmp_path: Path, spelling: int) -> None:
    fd = _search_binary(tmp_path, spelling, plan_steps=4)
    (row,) = scaling(1, None, 60.0, sizes=(6,), depths=(1,), fast_downward_path=fd)
    assert row["fd_status"] == "solved", row["fd_error"]
    assert row["fd_len"] == 4 and row["fd_s"] > 0 and row["fd_error"] == ""
    assert row["stamp_ahead"] == (row["stamp_s"] < row["fd_s"])


def test_old_spelling_given_to_a_new_build_is_a_failure_not_a_time(tmp_path: Path) -> None:
    fd = _search_binary(tmp_path, 0)
    sas = tmp_path / "output.sas"
    sas.write_text("begin_version\n3\nend_version\n")
    r = fdw.solve_sas(fd, sas, tmp_path, 60, list(fdw.SPELLINGS[3][1]))
    assert r.status == "failed" and r.seconds is None and "exit 33" in r.error and "usage" in r.error
