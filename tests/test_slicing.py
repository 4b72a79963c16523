"""The states-only inference: the rules the states depend on give the states all the rules give."""

from __future__ import annotations

from pathlib import Path

import pytest
from clingo import ast

from test_reasoner import CASES, acted_out, percepts

from stamp.planner.app.scenario import load_scenario
from stamp.reasoner.knowledge import KnowledgeManager
from stamp.reasoner.slicing import state_slice
from stamp.reasoner.solver import Session, parse_program


def _rules(stmts: list[ast.AST]) -> int:
    return sum(1 for s in stmts if s.ast_type == ast.ASTType.Rule)


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()


def test_a_state_keeps_the_rules_it_depends_on_through_negation_and_drops_the_rest() -> None:
    program = parse_program("""
        #show s/1.  #show goal/1.  #show constraint/3.
        a(1). a(2). b(2).
        s(X) :- a(X), not g(X).
        g(X) :- b(X), #count { Y : h(Y) } = 0.
        h(9) :- c.
        goal(s(1)) :- s(1).
        constraint(x, y, z) :- goal(_).
        :- s(3).
    """)
    sliced = state_slice(program)
    assert sliced is not None
    text = [str(s) for s in sliced if s.ast_type == ast.ASTType.Rule]
    assert any(t.startswith("g(X)") for t in text) and any(t.startswith("h(9)") for t in text)  # through not and #count
    assert not any(t.startswith("goal(") or t.startswith("constraint(") for t in text)
    assert any(t.startswith("#false") for t in text)  # an integrity constraint stays
    for stmts in (program, sliced):
        s = Session()
        s.add_statements(stmts)
        s.ground()
        assert [a for a in s.solve_or_raise().atoms() if a.startswith("s(")] == ["s(1)"]


def test_rules_that_show_terms_are_not_sliced() -> None:
    assert state_slice(parse_program("#show s/1. s(1). #show t(X) : s(X).")) is None


def test_the_shipped_rules_slice_to_fewer_rules(km: KnowledgeManager) -> None:
    assert _rules(km._state_rules) < _rules(km._rules) * 0.6


@pytest.mark.parametrize("case", CASES, ids=lambda p: p.stem)
def test_states_alone_are_the_states_of_the_whole_inference(km: KnowledgeManager, case: Path) -> None:
    sc = load_scenario(str(case))
    seen = acted_out(percepts(sc.scene), list(sc.context))
    full = km.infer(sc.command, sc.scene, seen, sc.context)
    alone = km.check_states(sc.scene, seen, full.requests, sc.context)
    assert alone.states == full.states and not alone.goal and not alone.constraints
