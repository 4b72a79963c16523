"""What a grasp is for, when it comes after a base move: is there a stance from which it can follow?

A pick checks the whole skill before it moves. When the object is handed over only after the base
has driven (to the person), the grasp decides how it can be offered there: a mug held by its body
with its handle towards the forearm cannot turn the handle to the person from anywhere. So a
grasp is kept only if, from one of the stances the base move would try (drawn the same way, on the
same floor map), the hand holding the object *as this grasp would hold it* reaches an offer pose
(IK only, the cheap first part of the handover's own search).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from typing import Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.floor import base_validity, footprints, in_base_frame
from stamp.planner.motion.geometry import matrix_from_quat, rpy_of
from stamp.planner.motion.message import BehaviorMessage, Pose6D
from stamp.planner.motion.stand import stance_pool, stand_validity
from stamp.planner.motion.transfer import offer_in_reach
from stamp.sim.types import BASE_JOINTS

FOLLOW_STANCES = 6  # the first stances a base move would try, looked at for one grasp
DRIVE_BEHAVIORS = ("MoveBase",)


def after_drive(msg: BehaviorMessage, held: str) -> tuple[BehaviorMessage, BehaviorMessage] | None:
    """The next base move among ``msg.then`` and the one-arm handover of ``held`` it is for, if any."""
    drive = None
    for m in msg.then:
        if m.behavior in DRIVE_BEHAVIORS:
            drive = m
        elif (drive is not None and m.behavior == "TransferObject" and m.target_object is not None and m.target_object.name == held
              and not m.robot_group.startswith("dual")):
            return drive, replace(m, held_object=held)  # (seen before the grasp: not held yet)
    return None


def pours_of(msgs: Sequence[BehaviorMessage], name: str) -> list[BehaviorMessage]:
    """The pours among ``msgs`` of the object ``name`` (what the hand that holds it pours)."""
    return [m for m in msgs if m.behavior == "PourObject" and m.target_object is not None and m.target_object.name == name]


def before_drive(msg: BehaviorMessage) -> list[BehaviorMessage]:
    """The messages of ``msg.then`` up to the next base move: what follows from where the base stands now."""
    return list(itertools.takewhile(lambda m: m.behavior not in DRIVE_BEHAVIORS, msg.then))


def handover_follows(ctx: Ctx, drive: BehaviorMessage, nxt: BehaviorMessage, hand: str, names: Sequence[str],
                     q: Sequence[float], grasp: tuple[Sequence[float], Sequence[float]], seed: int = 0) -> bool:
    """Whether the handover ``nxt`` can follow a grasp at tool pose ``grasp`` reached with ``names`` at ``q``,
    from one of the stances the base move ``drive`` would try (the arm joints carried along)."""
    if nxt.goal_position is None or nxt.target_object is None:
        return True  # nothing to look at: the handover's own checks decide
    point = np.asarray(nxt.goal_position.xyz, float)
    boxes, tall = footprints(drive)
    held_off = math.hypot(grasp[0][0] - nxt.target_object.pose.xyz[0], grasp[0][1] - nxt.target_object.pose.xyz[1])
    goal_valid, offer_valid = stand_validity(drive, boxes, tall, base_validity(boxes, tall=tall), held_off=held_off)
    here = ctx.joint_positions(BASE_JOINTS)
    pool = stance_pool(drive, goal_valid, offer_valid, point, math.atan2(here[1] - point[1], here[0] - point[0]),
                       in_base_frame(ctx, ctx.shoulder(hand)), seed, limit=FOLLOW_STANCES)
    if not pool:
        return True  # no stance to judge the grasp from: the drive finds its own (that is no fault of the grasp)
    rot = matrix_from_quat(grasp[1])
    carried = replace(nxt, current_position=Pose6D(tuple(float(v) for v in grasp[0]), rpy_of(rot), tuple(float(v) for v in grasp[1])))
    arm = [(n, v) for n, v in zip(names, q) if n not in BASE_JOINTS]
    for waist in (False, True):  # as the handover tries: the arm alone, then with the waist's help
        for stance in pool:
            with ctx.assume((*BASE_JOINTS, *(n for n, _ in arm)), (*stance, *(v for _, v in arm)), {}):
                if offer_in_reach(ctx, carried, hand, drive.person_reach, waist):
                    return True
    return False
