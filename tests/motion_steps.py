"""Test helper shared by the behaviour tests: plan one primitive in a world and carry it out."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Sequence

from stamp.planner.motion.manager import BehaviorManager
from stamp.sim.perception import world_view
from stamp.planner.motion.message import build_message


def step(w: Any, bm: BehaviorManager, name: str, args: list[str], cons: Sequence[tuple[str, str]] = (),
         then: Sequence[tuple[str, list[str], Sequence[tuple[str, str]]]] = ()) -> Any:
    """Plan ``name(args)`` with constraints ``cons`` from the world as perceived, execute it; the plan.

    ``then``: the primitives that follow (name, args, constraints), as the system manager gives a base
    move to look ahead at."""
    view = world_view(w)
    msg = build_message(name, args, list(cons), view)
    if then:
        msg = replace(msg, then=tuple(build_message(n, a, list(c), view) for n, a, c in then))
    res = bm.plan(msg)
    assert res.ok, f"{name}{args}: {res.reason}"
    ex = bm.execute(res)
    assert ex.ok, f"{name}{args}: {ex.message}"
    return res
