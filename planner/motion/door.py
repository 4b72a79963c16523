"""OpenDoor and CloseDoor: swing the grasped handle about the door's hinge, the hand rigid with the door.

The arm follows the arc if it can (with the waist's help if need be); where it cannot (the base
stands in the door's sweep) the whole robot turns about the hinge with the door, arms still, like
a person walking a door open. Either way the swept door leaf is checked against what stands in
the container and around it before anything moves.
"""

from __future__ import annotations

import math

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_axis, rot_z
from stamp.planner.motion.message import BehaviorMessage
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.results import BLOCKED, GOAL_COLLISION, NO_IK, UNSUPPORTED, MotionResult, Recorder
from stamp.planner.motion.skills import SLOW, arm_joints, check_segments, pose_chain, timed
from stamp.sim.types import BASE_JOINTS

ARC_STEP_RAD = math.radians(6.0)
OPEN_RAD = math.radians(90.0)


def _door_arc(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, target: float, name: str) -> MotionResult:
    """Swing the grasped door handle about the hinge to ``target`` (rad)."""
    rec = Recorder(name, opts)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None or obj.hinge is None or obj.door_angle is None:
        return rec.fail("no door to move", UNSUPPORTED, hand=hand)
    point, axis = np.asarray(obj.hinge[0]), np.asarray(obj.hinge[1])
    tp, tq = ctx.tool_pose(hand)
    m0 = matrix_from_quat(tq)
    delta = target - obj.door_angle
    n = max(2, int(math.ceil(abs(delta) / ARC_STEP_RAD)))
    angles = [obj.door_angle + delta * k / n for k in range(n + 1)]
    # the leaf would meet something on its way (what stands too near the door, the base); what it
    # touches where it stands now (a bottle leaning on the closed door from inside) is not in its way
    blocker = ctx.door_sweep(obj.name, angles[1:], hand)
    if blocker:
        return rec.fail(GOAL_COLLISION, BLOCKED, obj.name, hand, blockers=(blocker,))
    reason = NO_IK
    for waist in (False, True):
        names = arm_joints(hand, waist)
        q0 = ctx.joint_positions(names)
        poses = []
        for k in range(1, n + 1):
            r = rot_axis(axis, delta * k / n)
            poses.append((tuple(point + r @ (np.asarray(tp) - point)), quat_from_matrix(r @ m0)))
        path = pose_chain(ctx, hand, q0, poses, use_waist=waist)
        if path is None:
            continue
        if not check_segments(rec.watch(ctx.validity(names, ignore=[obj.name])), path, step=0.02):
            reason = GOAL_COLLISION
            continue
        return rec.done([timed(ctx, names, path, slow=SLOW)], door_target=target)
    if abs(axis[2]) < 0.9:
        return rec.fail(reason, subject=obj.name, hand=hand)
    # the arm alone cannot follow the arc: the base turns about the hinge with the door
    b0 = np.asarray(ctx.joint_positions(BASE_JOINTS))
    sign = 1.0 if axis[2] > 0 else -1.0
    path = []
    for k in range(n + 1):
        a = sign * delta * k / n
        xy = rot_z(a)[:2, :2] @ (b0[:2] - point[:2]) + point[:2]
        path.append((float(xy[0]), float(xy[1]), float(b0[2] + a)))
    if not check_segments(rec.watch(ctx.validity(BASE_JOINTS, ignore=[obj.name])), path, step=0.02):
        return rec.fail(GOAL_COLLISION, subject=obj.name, hand=hand)
    return rec.done([timed(ctx, BASE_JOINTS, path, slow=SLOW)], door_target=target, base=True)


def door_motion(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """The arc about the hinge from the (grasped) door handle: to 90 degrees open for ``open_door``,
    back to closed for ``close_door``."""
    closing = msg.action.startswith("close")
    return _door_arc(msg, ctx, opts, 0.0 if closing else OPEN_RAD, "CloseDoor" if closing else "OpenDoor")
