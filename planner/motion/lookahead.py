"""Look-ahead for base moves: is the next arm action feasible from a candidate stance?

A base move goes to a stance from which the next arm primitive of the plan (the message's
``then``) was already found feasible: a grasp of what it will take with a free pre-grasp and a
free way in, a handover point the arm reaches with what it carries, a place it can put its load
on. The check is the first, cheap part of that behavior's own search (no path planning); the
behavior itself plans the motion once the base stands there.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from stamp.planner.motion.approach import grasp_in_reach, holdable_parts
from stamp.planner.motion.context import Ctx
from stamp.planner.motion.message import BehaviorMessage
from stamp.planner.motion.place import place_in_reach
from stamp.planner.motion.results import Recorder
from stamp.planner.motion.transfer import offer_in_reach
from stamp.sim.types import BASE_JOINTS

LOOK_GRASPS = 6  # grasps of the next target tried from a candidate stance
BASE_BEHAVIORS = ("MoveBase",)
HAND_BEHAVIORS = ("OpenCloseHand",)
ARM_BEHAVIORS = ("ApproachToObject", "RelocateObstacle", "TransferObject", "PlaceObject", "PutObject", "PourObject")


def arm_actions(msg: BehaviorMessage) -> list[BehaviorMessage]:
    """The arm primitives that follow a base move, up to the next base move: what the stance must serve."""
    out = []
    for m in msg.then:
        if m.behavior in BASE_BEHAVIORS:
            break
        if m.behavior in ARM_BEHAVIORS:
            out.append(m)
    return out


def next_arm_action(msg: BehaviorMessage) -> BehaviorMessage | None:
    """The first arm primitive among the ones that follow a base move (before the next base move)."""
    arms = arm_actions(msg)
    return arms[0] if arms else None


WAIST_BLIND = ("PourObject",)  # look-aheads that do not ask whether the waist helps


def feasible_for_all(ctx: Ctx, rec: Recorder, stance: Sequence[float], actions: Sequence[BehaviorMessage],
                     joints: Mapping[str, float], also: Sequence[Sequence[float]] = (), waist: bool = True) -> str:
    """:func:`feasible_from` for each of ``actions`` in turn: the worst verdict (``infeasible`` at once)."""
    verdict = FEASIBLE
    for nxt in actions:
        v = feasible_from(ctx, rec, stance, nxt, joints, also, waist)
        if v == INFEASIBLE:
            return v
        if v == MOVABLE_IN_WAY:
            verdict = v
    return verdict


def target_point(nxt: BehaviorMessage) -> np.ndarray | None:
    """Where the next arm action works: the part it grasps, the point it hands over at, the place or cup."""
    if nxt.behavior in ("ApproachToObject", "RelocateObstacle") and nxt.target_object is not None:
        parts = holdable_parts(nxt.target_object, nxt.target_affordance)
        pts = [np.asarray(a.pose.xyz) for a in parts] or [np.asarray(nxt.target_object.pose.xyz)]
        return np.mean(pts, axis=0)
    if nxt.behavior == "TransferObject" and nxt.goal_position is not None:
        return np.asarray(nxt.goal_position.xyz)
    if nxt.behavior in ("PlaceObject", "PutObject", "PourObject") and nxt.destination is not None:
        return np.asarray(nxt.destination.pose.xyz)
    return None


FEASIBLE, MOVABLE_IN_WAY, INFEASIBLE = "feasible", "movable_in_way", "infeasible"


def feasible_from(ctx: Ctx, rec: Recorder, stance: Sequence[float], nxt: BehaviorMessage,
                  joints: Mapping[str, float], also: Sequence[Sequence[float]] = (), waist: bool = True) -> str:
    """How ``nxt`` looks with the base at ``stance`` and the arms at ``joints`` (as the stowing before
    the drive leaves them), by its first checks only (IK, a free goal), no paths: ``feasible``;
    ``movable_in_way`` (in reach, but only past things that can be moved, which the plan will have
    to learn of); or ``infeasible``.

    :param also: other points the action may work at (where either of a person's hands reaches out:
        which side takes the object is chosen once the robot stands there).
    :param waist: whether the waist may help reach (stances the arm alone serves are tried first)."""
    names = (*BASE_JOINTS, *joints)
    values = (*stance, *joints.values())
    hand = nxt.hand or "right_hand"
    with ctx.assume(names, values, {}):
        if nxt.behavior in ("ApproachToObject", "RelocateObstacle") and nxt.target_object is not None:
            free, reached, hits = grasp_in_reach(ctx, nxt, nxt.target_object, hand, nxt.target_affordance, LOOK_GRASPS, rec,
                                                 waist)
            movable = {o.name for o in nxt.dynamic_objects}
            if free:
                return FEASIBLE
            return MOVABLE_IN_WAY if reached and hits and all(h in movable for h in hits[:1]) else INFEASIBLE
        if nxt.behavior in ("PlaceObject", "PutObject"):
            return FEASIBLE if place_in_reach(ctx, nxt, hand, waist=waist) else INFEASIBLE
        if nxt.behavior == "TransferObject" and nxt.held_object and nxt.target_object is not None:
            return FEASIBLE if offer_in_reach(ctx, nxt, hand, also, waist) else INFEASIBLE
        point = target_point(nxt)
        if point is None:
            return FEASIBLE
        # a handover may also happen lower along the person's arm's sweep, nearer the body
        points = [point, *(np.asarray(p) for p in (*nxt.person_reach, *also))] if nxt.behavior == "TransferObject" else [point]
        reach = ctx.reach(hand) + (0.1 if waist else 0.0)
        near = min(float(np.linalg.norm(np.asarray(ctx.shoulder(hand)) - p)) for p in points)
        return FEASIBLE if near <= reach else INFEASIBLE


def stow_end(steps: Sequence[Any]) -> dict[str, float]:
    """The joints as a base move's stowing steps leave them (joint name -> value)."""
    end: dict[str, float] = {}
    for st in steps:
        if st.trajectory is not None:
            end.update(zip(st.trajectory.joint_names, st.trajectory.positions[-1]))
    return end


def home_yaw_towards(current: Sequence[float], point: Sequence[float]) -> float:
    """The direction from ``point`` towards where the robot stands now (the side to approach from)."""
    return math.atan2(current[1] - point[1], current[0] - point[0])
