"""`stamp rules check` on action files: malformed actions are reported with file:line."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.planner.actions import load_schemas
from stamp.planner.rules_check import check_actions
from stamp.reasoner.errors import RuleError

RULES = Path(__file__).resolve().parent.parent / "rules"


def edited(tmp_path: Path, old: str, new: str) -> Path:
    text = (RULES / "actions.lp").read_text()
    assert old in text
    p = tmp_path / "actions.lp"
    p.write_text(text.replace(old, new, 1))
    return p


def test_the_library_is_clean_and_complete() -> None:
    assert check_actions() == []
    schemas = load_schemas()
    assert len(schemas) == 20
    compound = {n for n, s in schemas.items() if s.kind == "compound"}
    assert compound == {"close_container", "deliver_object", "grasp_object", "hold_object", "open_container", "stackup_object", "takeout_object"}
    assert all(s.behavior for s in schemas.values() if s.kind == "primitive")


def test_unknown_fluent_in_a_precondition(tmp_path: Path) -> None:
    p = edited(tmp_path, "pre(A, emptyHand(H))    :- action(A, hold_object)", "pre(A, emptyHnd(H))    :- action(A, hold_object)")
    line = next(i for i, l in enumerate(p.read_text().splitlines(), 1) if "emptyHnd" in l)
    problems = check_actions(p)
    assert len(problems) == 1 and problems[0].startswith(f"{p}:{line}:") and "emptyHnd/1" in problems[0]


def test_decomposition_into_a_missing_primitive(tmp_path: Path) -> None:
    p = edited(tmp_path, "decompose(A, 2, approach_arm(H,O,P))", "decompose(A, 2, aproach_arm(H,O,P))")
    problems = check_actions(p)
    assert len(problems) == 1 and "aproach_arm" in problems[0] and f"{p}:" in problems[0]


def test_unbound_parameter(tmp_path: Path) -> None:
    p = edited(tmp_path, "add(A, graspedBy(H,O))  :- action(A, hold_object), A = hold_object(H,O,P).",
               "add(A, graspedBy(H,Q))  :- action(A, hold_object), A = hold_object(H,O,P).")
    with pytest.raises(RuleError, match=rf"{p}:\d+:\d+"):
        check_actions(p)


def test_syntax_error(tmp_path: Path) -> None:
    p = edited(tmp_path, "schema(move_arm, primitive).", "schema(move_arm, primitive)")
    with pytest.raises(RuleError, match=rf"{p}:\d+"):
        check_actions(p)


def test_parameter_count_mismatch(tmp_path: Path) -> None:
    p = edited(tmp_path, "schema(move_arm, primitive). param(move_arm, 1, hand). param(move_arm, 2, object).",
               "schema(move_arm, primitive). param(move_arm, 1, hand).")
    problems = check_actions(p)
    assert len(problems) >= 1 and all("move_arm takes 2 arguments" in x for x in problems)
