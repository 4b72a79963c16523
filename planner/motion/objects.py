"""Behaviors that act on objects and furniture: PlaceObject (putup/putin), RelocateObstacle,
OpenDoor and CloseDoor (PourObject lives in ``planner.motion.pour``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_axis, rot_z
from planner.motion.message import BehaviorMessage, ObjectMsg
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import (GOAL_COLLISION, NO_IK, NOT_HELD, Ctx, MotionResult, Recorder, Step,
                                      cartesian_path, check_segments, plan_path, timed)
from sim.types import WAIST_JOINTS
from planner.motion.arm import (ARM_SPEED, SLOW, _centre, _ordered, _pose_chain, _pose_of, approach_to_object,
                                arm_joints, lift, retreat)


def _place_candidates(msg: BehaviorMessage, obj: ObjectMsg, baseline: bool) -> list[np.ndarray]:
    """Where the held object's centre may go: on the destination's support/contain box, or set aside."""
    dest = msg.destination
    if dest is not None:
        aff = dest.affordance("support") or dest.affordance("contain")
        if aff is not None:
            c = np.asarray(aff.pose.xyz)
            bottom = c[2] - aff.size[2] / 2 if aff.kind == "contain" else c[2] + aff.size[2] / 2
        else:
            c = _centre(dest)
            bottom = dest.box[1][2]
        # on the box: its centre for a small support (a tray), the part nearest the object for a table
        half_x, half_y = aff.size[0] / 2 - 0.05 if aff else 0.0, aff.size[1] / 2 - 0.05 if aff else 0.0
        here = np.asarray(obj.pose.xyz)
        near = np.array([min(max(here[0], c[0] - half_x), c[0] + half_x), min(max(here[1], c[1] - half_y), c[1] + half_y)])
        pts = [np.array([b[0] + dx, b[1] + dy, bottom + 0.015]) for b in (c[:2], near)
               for dx in (0.0, 0.04, -0.04) for dy in (0.0, 0.04, -0.04)]
        if baseline:
            return pts
        # a carried support (a tray) is taken by its handles afterwards: keep them free
        handles = [np.asarray(a.pose.xyz[:2]) for a in dest.affordances if a.kind == "grasp"]
        return sorted(pts, key=lambda p: (-round(min(float(np.linalg.norm(p[:2] - h)) for h in handles), 2) if handles else 0.0,
                                          float(np.linalg.norm(p[:2] - here[:2])) if aff and aff.size[0] > 0.4 else 0.0))
    # aside: sideways from where it stands, away from what it blocked, on the same surface
    c = np.asarray(obj.pose.xyz)
    z = c[2] + 0.015  # the object's frame sits at its base
    offs = _ordered([-0.2, -0.15, -0.1, 0.1, 0.15, 0.2], baseline)
    return [np.array([c[0], c[1] + d, z]) for d in offs] + [np.array([c[0] + d, c[1], z]) for d in offs]


def place_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False, release: bool = True) -> MotionResult:
    """Carry the held object above its place, lower it straight down onto it and let go (putup/putin).

    The action library's putup/putin leave the hand empty, so the gripper opens at the end;
    ``release=False`` keeps the grip (relocate_obstacle opens the hand itself).
    """
    rec = Recorder("PlaceObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    obj = msg.target_object
    if not held or obj is None:
        return rec.fail(NOT_HELD)
    names = arm_joints(hand)
    lifted = lift(ctx, rec, msg, hand, names, held)
    if lifted is None:
        return rec.fail("cannot lift the object off its support")
    q_up = lifted[-1]
    tp, tq = ctx.tool_pose(hand)
    rel = np.asarray(tp) - np.asarray(obj.pose.xyz)
    valid = ctx.validity(names, held=[held])
    touch = ctx.validity(names, held=[held], ignore=[msg.destination.name] if msg.destination else [])
    reason = NO_IK
    lift_step = timed(ctx, names, lifted, ctx.velocity(names), slow=SLOW)
    cands = _place_candidates(msg, obj, baseline)
    for waist in (False, True):  # the waist adds the reach a far spot on the support may need
        jn = arm_joints(hand, waist)
        start = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(q_up)
        valid = ctx.validity(jn, held=[held])
        touch = ctx.validity(jn, held=[held], ignore=[msg.destination.name] if msg.destination else [])
        vel = ctx.velocity(jn)
        # the object may turn about its vertical axis on the way (a carton's yaw does not matter)
        for c, turn in [(c, t) for t in (0.0, 0.35, -0.35, 0.7, -0.7) for c in cands[:6]] + [(c, 0.0) for c in cands[6:]]:
            rec.candidates += 1
            r = rot_z(turn)
            q_turn = quat_from_matrix(r @ matrix_from_quat(tq))
            off = r @ rel
            above = c + np.array([0.0, 0.0, 0.06])
            q_above = ctx.ik(hand, above + off, q_turn, seeds=[start], use_waist=waist)
            if q_above is None:
                continue
            down = cartesian_path(ctx, hand, jn, q_above, (tuple(above + off), q_turn), (tuple(c + off), q_turn), n=3, use_waist=waist)
            if down is None or not check_segments(touch, down):
                reason = GOAL_COLLISION if down is not None else NO_IK
                continue
            res = plan_path(ctx, rec, jn, valid, start, [q_above], len(rec.queries))
            if not res.ok:
                reason = res.reason
                continue
            steps = [lift_step, timed(ctx, jn, res.path, vel, slow=ARM_SPEED), timed(ctx, jn, down, vel, slow=SLOW)]
            if release:
                steps.append(Step("open_hand", hand=hand))
            return rec.done(steps, place=tuple(float(v) for v in c), joints=jn)
    return rec.fail(reason)



def relocate_obstacle(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Grasp the blocking object, set it aside on the same surface, release it and back away."""
    rec = Recorder("RelocateObstacle", opts)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None:
        return rec.fail("no object to relocate")
    grasp = approach_to_object(replace(msg, destination=None), ctx, opts, baseline)
    rec.queries += list(grasp.queries)
    rec.checks += grasp.checks
    if not grasp.ok:
        return rec.fail(grasp.reason)
    names = grasp.details["joints"]
    q_grasp = grasp.steps[-1].trajectory.positions[-1]  # type: ignore[union-attr]
    with ctx.assume(names, q_grasp, {obj.name: hand}):
        put = place_object(replace(msg, held_object=obj.name, destination=None), ctx, opts, baseline, release=False)
    rec.queries += list(put.queries)
    rec.checks += put.checks
    if not put.ok:
        return rec.fail(put.reason)
    q_put = put.steps[-1].trajectory.positions[-1]  # type: ignore[union-attr]
    names = put.details["joints"]  # the putting down may have used the waist where the grasp did not, or not
    with ctx.assume(names, q_put, {}):
        back = retreat(ctx, rec, hand, names, q_put)
    if back is None:
        return rec.fail(NO_IK)
    vel = ctx.velocity(names)
    steps = [*grasp.steps, Step("close_hand", hand=hand), *put.steps, Step("open_hand", hand=hand),
             timed(ctx, names, back, vel, slow=SLOW)]
    return rec.done(steps, place=put.details.get("place"))


# --- OpenDoor / CloseDoor -------------------------------------------------------------------------
def _door_arc(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, target: float, name: str) -> MotionResult:
    """Swing the grasped door handle about the hinge to ``target`` (rad), the hand rigid with the door."""
    rec = Recorder(name, opts)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None or obj.hinge is None or obj.door_angle is None:
        return rec.fail("no door to move")
    point, axis = np.asarray(obj.hinge[0]), np.asarray(obj.hinge[1])
    tp, tq = ctx.tool_pose(hand)
    m0 = matrix_from_quat(tq)
    delta = target - obj.door_angle
    n = max(2, int(math.ceil(abs(delta) / math.radians(6))))
    reason = NO_IK
    for waist in (False, True):
        names = arm_joints(hand, waist)
        q0 = ctx.joint_positions(names)
        poses = []
        for k in range(1, n + 1):
            r = rot_axis(axis, delta * k / n)
            poses.append(_pose_of(r @ m0, point + r @ (np.asarray(tp) - point)))
        path = _pose_chain(ctx, hand, names, q0, poses, use_waist=waist)
        if path is None:
            continue
        if not check_segments(ctx.validity(names, ignore=[obj.name]), path, step=0.02):
            reason = GOAL_COLLISION
            continue
        return rec.done([timed(ctx, names, path, ctx.velocity(names), slow=SLOW)], door_target=target)
    # the arm alone cannot follow the arc (the base stands in the door's sweep): the whole robot
    # turns about the hinge with the door, arms still, like a person walking the door open
    from sim.types import BASE_JOINTS

    if abs(axis[2]) < 0.9:
        return rec.fail(reason)
    b0 = np.asarray(ctx.joint_positions(BASE_JOINTS))
    sign = 1.0 if axis[2] > 0 else -1.0
    path = []
    for k in range(n + 1):
        a = sign * delta * k / n
        xy = rot_z(a)[:2, :2] @ (b0[:2] - point[:2]) + point[:2]
        path.append((float(xy[0]), float(xy[1]), float(b0[2] + a)))
    if not check_segments(ctx.validity(BASE_JOINTS, ignore=[obj.name]), path, step=0.02):
        return rec.fail(GOAL_COLLISION)
    return rec.done([timed(ctx, BASE_JOINTS, path, ctx.velocity(BASE_JOINTS), slow=SLOW)], door_target=target, base=True)


def open_door(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """The arc about the hinge from the (grasped) door handle, to 90 degrees open."""
    return _door_arc(msg, ctx, opts, math.radians(90.0), "OpenDoor")


def close_door(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """The arc about the hinge back to closed."""
    return _door_arc(msg, ctx, opts, 0.0, "CloseDoor")

