"""Which behavior module plans each primitive action: the action library's ``behavior/2`` (rules/actions.lp)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from stamp.reasoner.errors import RuleError


@lru_cache(maxsize=8)
def _library(rules: str | None) -> dict[str, str]:
    from stamp.reasoner.paths import rules_dir
    from stamp.reasoner.solver import Session

    path = Path(rules_dir(rules)) / "actions.lp"
    s = Session([path], args=["--warn=none"])
    s.add("#show behavior/2.")
    s.ground()
    out: dict[str, str] = {}
    for sym in s.solve_or_raise(shown=True).symbols:
        if sym.match("behavior", 2):
            out[str(sym.arguments[0])] = sym.arguments[1].string
    return out


def behavior_of(primitive: str, rules: str | Path | None = None) -> str:
    """The behavior module the action library names for ``primitive`` (``behavior/2``)."""
    table = _library(None if rules is None else str(rules))
    if primitive not in table:
        raise RuleError(f"the action library names no behavior for {primitive!r} (behavior/2 in actions.lp)")
    return table[primitive]
