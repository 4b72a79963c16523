"""Test helper shared by the behaviour tests: plan one primitive in a world and carry it out."""

from __future__ import annotations

from typing import Any, Sequence

from planner.motion.manager import BehaviorManager, world_view
from planner.motion.message import build_message


def step(w: Any, bm: BehaviorManager, name: str, args: list[str], cons: Sequence[tuple[str, str]] = ()) -> Any:
    """Plan ``name(args)`` with constraints ``cons`` from the world as perceived, execute it; the plan."""
    res = bm.plan(build_message(name, args, list(cons), world_view(w)))
    assert res.ok, f"{name}{args}: {res.reason}"
    ex = bm.execute(res)
    assert ex.ok, f"{name}{args}: {ex.message}"
    return res
