"""The behavior modules: one motion planner per kind of primitive action (paper §2.2.3).

Each behavior turns a :class:`BehaviorMessage` into a :class:`MotionResult`: it generates goal
candidates from the message (object pose, affordance boxes, constraints), orders them (most
natural first), solves IK per candidate and plans the first feasible one with OMPL (straight line
first). ``baseline=True`` disables the straight-line try and the candidate ordering, for the
benchmark's plain comparison. Registry: :data:`BEHAVIORS` by name; :func:`behavior_for` maps a
primitive action to its behavior when the action library does not say.
"""


from __future__ import annotations

from typing import Callable

from planner.motion.arm import approach_to_object, move_arm, open_close_hand, transfer_object
from planner.motion.base import move_base
from planner.motion.message import BehaviorMessage
from planner.motion.objects import close_door, open_door, place_object, relocate_obstacle
from planner.motion.pour import pour_object
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import Ctx, MotionResult

Behavior = Callable[[BehaviorMessage, Ctx, PlanOptions, bool], MotionResult]


BEHAVIORS: dict[str, Behavior] = {
    "ApproachToObject": approach_to_object,
    "TransferObject": transfer_object,
    "PourObject": pour_object,
    "OpenCloseHand": open_close_hand,
    "MoveBase": move_base,
    "OpenDoor": open_door,
    "CloseDoor": close_door,
    "PlaceObject": place_object,
    "RelocateObstacle": relocate_obstacle,
    "MoveArm": move_arm,
}

# The action library names each primitive's behavior (rules/actions.lp behavior/2); this is only the
# fallback for a message built without it, following DESIGN.md's table.
_DEFAULT = {
    "approach_arm": "ApproachToObject", "approach_base": "MoveBase", "move_base": "MoveBase",
    "close_hand": "OpenCloseHand", "open_hand": "OpenCloseHand", "grasp_object": "OpenCloseHand",
    "transfer_object": "TransferObject", "pour_object": "PourObject", "open_door": "OpenDoor",
    "close_door": "CloseDoor", "putup_object": "PlaceObject", "putin_object": "PlaceObject",
    "relocate_obstacle": "RelocateObstacle", "move_arm": "MoveArm",
}
ALIASES = {"PutObject": "PlaceObject", "PutUpObject": "PlaceObject", "PutInObject": "PlaceObject",
           "Relocate": "RelocateObstacle", "RelocateObject": "RelocateObstacle", "OpenHand": "OpenCloseHand",
           "CloseHand": "OpenCloseHand", "Approach": "ApproachToObject"}


def behavior_for(primitive: str) -> str:
    """The behavior module of a primitive action (fallback when the library does not name one)."""
    return _DEFAULT.get(primitive, "MoveArm")


def get_behavior(name: str) -> Behavior:
    """The behavior registered under ``name`` (or an alias the action library may use)."""
    key = ALIASES.get(name, name)
    if key not in BEHAVIORS:
        raise KeyError(f"no behavior module {name!r} (known: {', '.join(sorted(BEHAVIORS))})")
    return BEHAVIORS[key]
