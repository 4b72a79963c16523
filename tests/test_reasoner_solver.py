"""stamp.reasoner.solver: the clingo Session (errors with file:line:col, facts, parts, externals, results)."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.reasoner.errors import FactError, RuleError
from stamp.reasoner.solver import Session, SolverMessage, parse_fact, parse_files


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_syntax_error_names_file_line_column(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.lp", "p(1).\nq(X) :- p(X).\nfoo(\n")
    with pytest.raises(RuleError, match=r"bad\.lp:4:1: error: syntax error"):
        Session([bad])
    with pytest.raises(RuleError, match=r"bad\.lp:4:1"):
        parse_files([bad])


def test_unsafe_rule_reported_at_ground_time(tmp_path: Path) -> None:
    f = write(tmp_path, "unsafe.lp", "p(X) :- not q(X).\n")
    s = Session([f])
    with pytest.raises(RuleError, match=r"unsafe\.lp:1:1.*unsafe"):
        s.ground()


def test_facts_solve_and_unsat_as_value_or_error(tmp_path: Path) -> None:
    f = write(tmp_path, "r.lp", "a(X) :- b(X).\n:- a(1).\n#show a/1.\n")
    s = Session([f])
    assert s.add_facts(["b(2)", "b(3)."]) == 2
    s.ground()
    res = s.solve()
    assert res.status == "sat" and res.atoms() == ["a(2)", "a(3)"]
    assert s.timings["ground_s"] > 0 and [c for c, _ in s.calls] == ["ground base", "solve"]
    s2 = Session([f])
    s2.add_facts(["b(1)"])
    s2.ground()
    assert s2.solve().status == "unsat"
    with pytest.raises(RuleError, match=r"r\.lp is unsatisfiable"):
        s2.solve_or_raise()


def test_assumptions_externals_and_parts() -> None:
    s = Session()
    s.add("#external e(1..2). a(X) :- e(X). #show a/1. #show c/1.")
    s.add("c(t) :- a(t).", part="step", params=["t"])
    s.ground([("base", []), ("step", [1])])
    s.assign_external("e(1)", True)
    assert s.solve().atoms() == ["a(1)", "c(1)"]
    s.assign_external("e(2)", True)
    assert s.solve(assumptions=[("a(2)", False)]).status == "unsat"
    s.release_external("e(2)")
    assert s.solve().atoms() == ["a(1)", "c(1)"]


def test_undefined_atom_is_a_located_warning(tmp_path: Path) -> None:
    f = write(tmp_path, "typo.lp", "a :- tpyo(X), b(X).\nb(1).\n")
    s = Session([f])
    s.ground()
    assert any(w.code == "AtomUndefined" and w.location and w.location.line == 1 for w in s.warnings)


def test_message_parse_and_bad_facts() -> None:
    m = SolverMessage.parse("RuntimeError", "rules/x.lp:3:5-7: error: syntax error, unexpected EOF")
    assert (m.location.file, m.location.line, m.location.column, m.level) == ("rules/x.lp", 3, 5, "error")
    assert str(m) == "rules/x.lp:3:5: error: syntax error, unexpected EOF"
    assert str(parse_fact("pose(obj_cup,1,-2,3,0,0,0).")) == "pose(obj_cup,1,-2,3,0,0,0)"
    for bad in ["", "pose(obj_cup,", "X", "42"]:
        with pytest.raises(FactError):
            parse_fact(bad)


def test_solver_times_only_when_asked() -> None:
    # reading clingo's statistics tree costs as much as solving a small program: not by default
    s = Session()
    s.add_facts(["p(1)"])
    s.ground()
    assert s.solve().stats == {} and s.solve().atoms() == ["p(1)"]
    stats = s.solve_or_raise(times=True).stats
    assert "total" in stats and all(isinstance(v, float) for v in stats.values())
