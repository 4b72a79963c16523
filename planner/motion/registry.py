"""The behavior modules by name, and which primitive action each one plans (paper §2.2.3).

The action library says which behavior module plans a primitive (``behavior/2`` in
rules/actions.lp, e.g. ``behavior(pour_object, "PourObject")``); this registry maps those names
to the functions that implement them. A behavior turns a :class:`BehaviorMessage` into a
:class:`MotionResult` through the planning context.
"""

from __future__ import annotations

from typing import Callable

from stamp.planner.motion.approach import approach_to_object, open_close_hand
from stamp.planner.motion.base import move_base
from stamp.planner.motion.context import Ctx
from stamp.planner.motion.door import door_motion
from stamp.planner.motion.message import BehaviorMessage
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.place import place_object, relocate_obstacle
from stamp.planner.motion.pour import pour_object
from stamp.planner.motion.results import MotionResult
from stamp.planner.motion.transfer import move_arm, transfer_object
from stamp.planner.motion.library import behavior_of
from stamp.reasoner.errors import StampError

__all__ = ["BEHAVIORS", "Behavior", "behavior_of", "get_behavior"]

Behavior = Callable[[BehaviorMessage, Ctx, PlanOptions, bool], MotionResult]

BEHAVIORS: dict[str, Behavior] = {
    "ApproachToObject": approach_to_object,
    "TransferObject": transfer_object,
    "PourObject": pour_object,
    "OpenCloseHand": open_close_hand,
    "MoveBase": move_base,
    "OpenDoor": door_motion,  # opens or closes, as its action says
    "PlaceObject": place_object,
    "PutObject": place_object,
    "RelocateObstacle": relocate_obstacle,
    "MoveArm": move_arm,
}


def get_behavior(name: str) -> Behavior:
    """The behavior module registered under ``name`` (a name the action library gives)."""
    if name not in BEHAVIORS:
        raise StampError(f"no behavior module {name!r} (known: {', '.join(sorted(BEHAVIORS))})")
    return BEHAVIORS[name]
