"""Arm behaviors: approach a grasp (ApproachToObject), gripper motions (OpenCloseHand), carry to a
person (TransferObject, one arm or both in one joint space) and free arm motions (MoveArm).

Shared by the other behavior modules: joint groups, candidate ordering, the goal search
(:func:`reach_goal`: IK per candidate, then an OMPL query) and the straight lift off a support.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import numpy as np

from planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_z, side_grasp, wrap_angle, yaw_of
from planner.motion.message import HELD_OFF_CENTRE, AffordanceMsg, BehaviorMessage, ObjectMsg, free_handle
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import (GOAL_COLLISION, NO_IK, NO_PATH, NOT_HELD, Ctx, MotionResult, Recorder, Step,
                                      cartesian_path, check_segments, plan_path, timed)
from sim.types import ARM_JOINTS, WAIST_JOINTS

PREGRASP_M = 0.10  # the final approach: a straight 10 cm along the tool axis
FINGERTIP_M = 0.021  # the fingertips reach this far past the tool point (sim/assets/robot: fingers 6 cm from the palm)
LIFT_M = 0.07
HAND_CLEARANCE = 0.055  # the held object's frame (its base) above the centre of the person's palm
HAND_APPROACH = 0.06  # the last straight stretch down onto the person's palm
LEVEL_TILT = math.radians(3.0)  # a loaded tray tilts no more than this on its way to the person
WITHDRAW_M = 0.08  # the open hand backs off the handle it let go this far
LEVEL_SPEED = 0.3  # ... and moves gently (what stands on it is not held)
ARM_SPEED = 0.6  # fraction of the joint velocity limits used for free motions
SLOW = 0.25  # ... and for contact motions (final approach, tilt, door arc)
TIGHT_M = 0.015  # an open hand this near something starts by backing out of it (the planner would search a narrow passage)



def arm_joints(hand: str, waist: bool = False) -> tuple[str, ...]:
    return (WAIST_JOINTS if waist else ()) + ARM_JOINTS[hand]


def _centre(o: ObjectMsg) -> np.ndarray:
    return (np.asarray(o.box[0]) + np.asarray(o.box[1])) / 2


def _ordered(offsets: Sequence[float], baseline: bool) -> list[float]:
    """Candidate offsets: nearest to the preferred one first, or as generated for the baseline."""
    return sorted(offsets) if baseline else sorted(offsets, key=abs)


def _pose_of(m: np.ndarray, p: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    return tuple(float(v) for v in p), quat_from_matrix(m)


def _reach_goal(ctx: Ctx, rec: Recorder, hand: str, cands: Sequence[tuple[np.ndarray, np.ndarray]], valid, names: tuple[str, ...],
                start: tuple[float, ...], accept: Callable[[tuple[float, ...]], Any] | None = None) -> tuple[Any, ...] | str:
    """First candidate tool pose (matrix, position) with IK and a planned path: (goal q, path, accepted) or a reason.

    IK runs in two passes: a quick one from the start posture over every candidate, then the full
    seeded one; an unreachable candidate costs little in the first pass. ``accept(q)`` (the final
    straight approach from a pre-grasp, say) is checked before any path is planned to ``q``:
    it returns what the caller needs next, or a failure reason (a str) to try the next candidate.
    """
    reason = NO_IK
    tried: set[tuple[float, ...]] = set()
    for quick in (True, False):
        for m, p in cands:
            rec.candidates += 1
            q = ctx.ik(hand, p, quat_from_matrix(m), seeds=[start[-6:]], use_waist=len(names) > 6, quick=quick)
            if q is None:
                continue
            key = tuple(round(v, 2) for v in q)
            if key in tried:  # the full pass found the same posture again
                continue
            tried.add(key)
            with valid.preserved():
                free = valid(q)
            if not free:
                reason = GOAL_COLLISION
                continue
            extra = accept(q) if accept is not None else None
            if isinstance(extra, str):
                reason = extra
                continue
            res = plan_path(ctx, rec, names, valid, start, [q], len(rec.queries))
            if res.ok:
                return q, res.path, extra
            reason = res.reason or NO_PATH
        if reason != NO_IK:
            break  # reachable candidates exist; the full pass would find the same ones
    return reason


def _grasp_angles(baseline: bool) -> list[tuple[float, float]]:
    """(yaw offset, downward pitch) of grasp approaches: straight and level first, unless baseline."""
    grid = [(math.radians(y), math.radians(p)) for y in (-60, -40, -20, 0, 20, 40, 60) for p in (0, 25)]
    return grid if baseline else sorted(grid, key=lambda a: abs(a[0]) + 0.5 * a[1])


def _back_out(ctx: Ctx, rec: Recorder, hand: str, names: tuple[str, ...], start: tuple[float, ...], valid,
              waist: bool) -> list | None:
    """Waypoints backing the open hand out of a tight spot: up (clear of a carton's top), else along its axis.

    The first waypoints may still touch what the hand let go; the end must be free, and so must
    the rest of the way once it is (a shelf above stops a rise)."""
    pose = ctx.tool_pose(hand)
    tries = [cartesian_path(ctx, hand, names, start, pose, ((pose[0][0], pose[0][1], pose[0][2] + rise), pose[1]),
                            n=5, use_waist=waist) for rise in (0.15, 0.08)]
    tries.append(retreat(ctx, rec, hand, names, start))
    for back in tries:
        if back is None:
            continue
        with valid.preserved():
            ok = [valid(q) for q in back]
        if ok[-1] and all(ok[ok.index(True):]) and check_segments(valid, back[ok.index(True):]):
            return back
    return None


def _bar_grasps(aff: AffordanceMsg, shoulder: np.ndarray, baseline: bool) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pre-grasps (tool matrix, position) closing across a flat bar handle: from above, or tipped
    towards the side the arm comes from; the fingertips end just past the bar (clear of what is below).
    """
    c = np.asarray(aff.pose.xyz)
    long_x = aff.size[0] >= aff.size[1]
    yaw = aff.pose.rpy[2] + (0.0 if long_x else math.pi / 2)
    bar = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    across = np.array([-bar[1], bar[0], 0.0])
    thick, wide = aff.size[2], min(aff.size[0], aff.size[1])
    come = yaw_of(c - shoulder)  # the way the arm reaches towards the handle
    out = []
    for elev in (90, 70, 55, 40):
        for daz in ((0,) if elev == 90 else (0, -45, 45, -90, 90)):
            e, a = math.radians(elev), come + math.radians(daz)
            z = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), -math.sin(e)])
            y = np.cross(bar, z)
            if np.linalg.norm(y) < 0.5:  # along the bar: the fingers would close on its length
                continue
            y /= np.linalg.norm(y)
            # the bar's depth along the approach, and the tool point set back so the fingertips pass it by a little
            depth = 0.5 * (abs(z[2]) * thick + abs(float(np.dot(z, across))) * wide)
            grasp = c - z * max(0.0, FINGERTIP_M - depth - 0.004)
            for sign in (1.0, -1.0):
                m = np.column_stack([np.cross(sign * y, z), sign * y, z])
                out.append((m, grasp - z * PREGRASP_M))
    return out if not baseline else sorted(out, key=lambda c: tuple(c[1]))


# --- ApproachToObject ----------------------------------------------------------------------------
def approach_to_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Move the open gripper to a grasp of the target: around the named affordance, or from the front."""
    rec = Recorder("ApproachToObject", opts)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None:
        return rec.fail("no target object")
    aff = obj.affordance(msg.target_affordance) if msg.target_affordance else None
    if msg.target_affordance and aff is None:
        return rec.fail(f"{obj.name} has no {msg.target_affordance} affordance")
    if aff is None and obj.hinge is not None:  # a door is taken by its handle
        aff = obj.affordance("door_handle")
    if aff is None and obj.affordance("wrap") is None:  # nothing to wrap (a tray): the handle nearest this hand
        handles = [a for a in obj.affordances if a.kind == "grasp"]
        if handles:
            aff = min(handles, key=lambda a: math.dist(a.pose.xyz, ctx.shoulder(hand)))
    # no named part: the frontal grasp still closes on the part made for wrapping, if the object has one
    body = aff or obj.affordance("wrap")
    centre = np.asarray(body.pose.xyz) if body else _centre(obj)
    shoulder = np.asarray(ctx.shoulder(hand))
    if aff is not None and aff.kind == "grasp":  # a handle: come from outside, towards the object's centre
        base_yaw = yaw_of(_centre(obj) - centre)
    elif aff is not None and aff.kind == "door_handle":  # square to the door, whichever hand: the fingers close round the bar
        ax = np.array([math.cos(obj.pose.rpy[2]), math.sin(obj.pose.rpy[2])])
        base_yaw = yaw_of(ax if float(np.dot(np.asarray(obj.pose.xyz[:2]) - centre[:2], ax)) > 0 else -ax)
    else:  # a side grasp from the robot's direction
        base_yaw = yaw_of(centre - shoulder)
    cands = []
    size = aff.size if aff is not None else (0.0, 0.0, 1.0)
    flat = aff is not None and aff.kind == "grasp" and size[2] < min(size[0], size[1])
    if flat:  # a flat handle (a tray's): from above, the fingers closing across the bar
        cands = _bar_grasps(aff, shoulder, baseline)  # type: ignore[arg-type]
    else:
        for off, pitch in _grasp_angles(baseline):
            for down in (True, False):
                m = side_grasp(base_yaw + off, down, pitch)
                cands.append((m, centre - m[:, 2] * PREGRASP_M))
    size = body.size if body else tuple(h - lo for lo, h in zip(*obj.box))
    if size[2] > 0.12 and not flat:  # a tall part may also be taken from above, fingers round its upper end
        top = centre + np.array([0.0, 0.0, size[2] / 2 - 0.035])
        for off in _ordered([math.radians(y) for y in (0, 30, -30, 60, -60, 90)], baseline):
            for down in (True, False):
                m = side_grasp(base_yaw + off, down, math.radians(75))
                cands.append((m, top - m[:, 2] * PREGRASP_M))
    reason = NO_IK
    for waist in (False, True):
        names = arm_joints(hand, waist)
        start = ctx.joint_positions(names)
        valid = ctx.validity(names)
        touch = ctx.validity(names, ignore=[obj.name])
        first: list[Step] = []
        with valid.preserved():
            free = valid(start)
            # free, but round what it just let go (a carton put down): planning out of there is a narrow passage
            tight = not free or not ctx.validity(names, margin=TIGHT_M)(start)
        back = _back_out(ctx, rec, hand, names, start, valid, waist) if tight else None
        if back is None and not free:
            continue
        def final_approach(q_pre: tuple[float, ...], names=names, touch=touch, waist=waist, valid_now=valid) -> Any:
            """The straight last 10 cm onto the grasp (may touch the target): (waypoints, grasp pose) or why not."""
            pre_pose = ctx.tool_pose_at(hand, names, q_pre)
            m = matrix_from_quat(pre_pose[1])
            grasp_pose = (tuple(np.asarray(pre_pose[0]) + m[:, 2] * PREGRASP_M), pre_pose[1])
            final = cartesian_path(ctx, hand, names, q_pre, pre_pose, grasp_pose, n=5, use_waist=waist)
            if final is None:
                return NO_IK
            # a finger threads through a loop handle's gap: the open fingers pass the target untouched until
            # the grasp itself (a wrap grasp may graze what it closes round)
            if flat and not check_segments(valid_now, final[:-1]):
                return GOAL_COLLISION
            if not check_segments(touch, final[-2:] if flat else final):
                return GOAL_COLLISION
            return final, grasp_pose

        if back is not None:  # back out of it first (up, or along its axis), and plan from there
            with ctx.assume(names, back[-1], {}):
                got = _reach_goal(ctx, rec, hand, cands, ctx.validity(names), names, back[-1], final_approach)
            first = [timed(ctx, names, back, ctx.velocity(names), slow=SLOW)]
        else:
            got = _reach_goal(ctx, rec, hand, cands, valid, names, start, final_approach)
        if isinstance(got, str):
            reason = got
            continue
        _, path, (final, grasp_pose) = got
        vel = ctx.velocity(names)
        return rec.done([*first, timed(ctx, names, path, vel, slow=ARM_SPEED), timed(ctx, names, final, vel, slow=SLOW)],
                        grasp=(tuple(float(v) for v in grasp_pose[0]), tuple(grasp_pose[1])), joints=names)
    return rec.fail(reason)


# --- OpenCloseHand --------------------------------------------------------------------------------
def open_close_hand(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """The predefined gripper motion: close (grasp) or open (release)."""
    rec = Recorder("OpenCloseHand", opts)
    kind = "close_hand" if msg.action.startswith(("close_hand", "grasp")) else "open_hand"
    return rec.done([Step(kind, hand=msg.hand or "left_hand")])


# --- TransferObject -------------------------------------------------------------------------------
def _support_of(msg: BehaviorMessage, obj: ObjectMsg) -> list[str]:
    """Objects the held one rests on (their box top within 3 cm of its bottom, overlapping in xy)."""
    out = []
    for o in (*msg.static_objects, *msg.dynamic_objects):
        if o.name == obj.name:
            continue
        overlap = all(o.box[0][i] < obj.box[1][i] and obj.box[0][i] < o.box[1][i] for i in (0, 1))
        if overlap and abs(o.box[1][2] - obj.box[0][2]) < 0.03:
            out.append(o.name)
    return out


def riders(msg: BehaviorMessage, held: str) -> list[str]:
    """Movable things standing on ``held`` (the milk on a carried tray): they travel with it.

    They stand on its support part (bottom within 3 cm of its top, centre over it), or on its box."""
    everything = (*msg.static_objects, *msg.dynamic_objects, *((msg.target_object,) if msg.target_object else ()))
    support = next((o for o in everything if o.name == held), None)
    if support is None:
        return []
    aff = support.affordance("support")
    top = aff.pose.xyz[2] + aff.size[2] / 2 if aff is not None else support.box[1][2]
    out = []
    for o in msg.dynamic_objects:
        c = _centre(o)
        over = all(support.box[0][i] < c[i] < support.box[1][i] for i in (0, 1))
        if o.name != held and over and abs(o.box[0][2] - top) < 0.03:
            out.append(o.name)
    return out


def lift(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, names: tuple[str, ...], held: str, height: float = LIFT_M,
         riding: Sequence[str] = ()):
    """A straight lift of the held object off its support (the support may touch it at the start);
    ``riding`` (planned as held by the same hand) goes up with it."""
    q0 = ctx.joint_positions(names)
    pose0 = ctx.tool_pose(hand)
    pose1 = ((pose0[0][0], pose0[0][1], pose0[0][2] + height), pose0[1])
    path = cartesian_path(ctx, hand, names, q0, pose0, pose1, n=4)
    if path is None:
        return None
    support = _support_of(msg, msg.target_object) if msg.target_object else []
    v = ctx.validity(names, held=[held, *riding], ignore=support)
    return path if check_segments(v, path) else None


def _handover_points(msg: BehaviorMessage, ctx: Ctx, hand: str, dual: bool = False, level: bool = False) -> list[np.ndarray]:
    """Where to offer the object: above the person's extended hand, or held out from the shoulder towards the person
    (``level``: a loaded tray, offered low first)."""
    goal = msg.goal_position
    if goal is None:
        return []
    g = np.asarray(goal.xyz, float)
    if msg.goal_name == "person_hand":
        return [g + np.array([0.0, 0.0, HAND_CLEARANCE]), g + np.array([0.0, 0.0, HAND_CLEARANCE + 0.01])]
    if msg.goal_name == "person_reach":  # just above where the held-out palm will be, or a little towards the robot
        s = np.asarray(ctx.shoulder(hand), float)
        u = np.append(s[:2] - g[:2], 0.0)
        u /= max(float(np.linalg.norm(u)), 1e-9)
        lift = np.array([0.0, 0.0, HAND_CLEARANCE])
        out = [g + u * d + lift + np.array([0.0, 0.0, dz]) for d in (0.03, 0.0, 0.05, -0.03, -0.05) for dz in (0.0, 0.01)]
        # lower along the arm's sweep the person reaches less far: where a tray is carried, below the shoulders
        lower = [np.asarray(p, float) + lift + u * d for p in msg.person_reach[1:] for d in (0.03, 0.0)]
        return out + lower if not level else lower + out
    s = np.asarray(ctx.shoulder(hand), float)
    if dual:  # both hands work in front of the chest, between the shoulders
        s = 0.5 * (s + np.asarray(ctx.shoulder("right_hand" if hand == "left_hand" else "left_hand"), float))
    d = g[:2] - s[:2]
    dist = float(np.linalg.norm(d))
    u = d / max(dist, 1e-9)
    if dual:  # two hands meet in front of the chest: halfway between straight ahead and the person
        from sim.types import BASE_JOINTS

        yaw = ctx.joint_positions(BASE_JOINTS)[2]
        u = u + np.array([math.cos(yaw), math.sin(yaw)])
        u /= max(float(np.linalg.norm(u)), 1e-9)
    out = []
    for r in (0.36, 0.44, 0.28):
        r = min(r, dist - 0.3)  # stay out of the person's body
        for z in (0.98, 0.9, 1.06):
            out.append(np.array([s[0] + u[0] * r, s[1] + u[1] * r, z]))
    return out


def transfer_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Carry the held object to the person's hand (extended, or where it reaches when held out), turned as the
    affordance asks; a final ``handover`` step has the person take it and the hand(s) open."""
    rec = Recorder("TransferObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    if not held or msg.target_object is None:
        return rec.fail(NOT_HELD)
    obj = msg.target_object
    points = _handover_points(msg, ctx, hand, msg.robot_group.startswith("dual"), level=bool(riders(msg, held)))
    if not points:
        return rec.fail("no goal position")
    person = _facing_point(msg)
    tp, tq = ctx.tool_pose(hand)
    m_tool = matrix_from_quat(tq)
    obj_c = np.asarray(obj.pose.xyz)
    aff = obj.affordance(msg.target_affordance) if msg.target_affordance else None
    if msg.target_affordance and aff is None:
        return rec.fail(f"{obj.name} has no {msg.target_affordance} affordance")
    rel = np.asarray(tp) - obj_c  # tool offset from the object's frame (rotates with the object)
    free = free_handle(obj, tp)
    if free is not None:  # held by one handle (a tray): the person takes the other, so that one goes to the hand
        rel = np.asarray(tp) - free
    cands = []
    for point in points:
        if aff is not None:  # turn so the part faces the person; within 15 degrees (the social check allows 20)
            part = wrap_angle(yaw_of(person - point) - yaw_of(np.asarray(aff.pose.xyz) - obj_c))
            turns = [part + math.radians(d) for d in (0, -8, 8, -15, 15)]
        elif msg.robot_group.startswith("dual"):  # hold it from the side, its far side open to the other hand
            s_other = np.asarray(ctx.shoulder("right_hand" if hand == "left_hand" else "left_hand"))
            across = wrap_angle(yaw_of(s_other - np.asarray(ctx.shoulder(hand))) - yaw_of(m_tool[:, 2]))
            turns = [across, across - 0.4 * np.sign(across), 0.0]
        elif float(np.linalg.norm(rel[:2])) > HELD_OFF_CENTRE:  # held at its edge (a tray by a handle): the hand on the robot's side
            toward = wrap_angle(yaw_of(np.asarray(ctx.shoulder(hand))[:2] - point[:2]) - yaw_of(rel))
            turns = [0.0, *(toward + math.radians(d) for d in (0, -15, 15, -30, 30, -45, 45))]
        else:  # hold it out pointing at the person, or as it is held now
            ahead = wrap_angle(yaw_of(person - point) - yaw_of(m_tool[:, 2]))
            turns = [ahead, ahead / 2, 0.0, ahead + 0.3, ahead - 0.3, 0.4, -0.4, 0.8, -0.8]
        for rank, t in enumerate(turns):
            r = rot_z(t)
            cands.append((rank, r @ m_tool, point + r @ rel))
    if baseline:
        cands.sort(key=lambda c: tuple(c[2]))
    elif msg.robot_group.startswith("dual") or free is not None:
        # the side hold (two hands) or the tray as it is carried (the base stood for it) at every point before any other turn
        cands.sort(key=lambda c: c[0])
    cands = [(m, p) for _, m, p in cands]
    names = arm_joints(hand)
    on = riders(msg, held)
    if on:  # a loaded tray: what stands on it is carried with it, and it stays level
        with ctx.assume(names, ctx.joint_positions(names), {o: hand for o in on}):
            return _transfer_level(msg, ctx, rec, hand, held, on, names, cands)
    lifted = lift(ctx, rec, msg, hand, names, held)
    if lifted is None:
        return rec.fail("cannot lift the object off its support")
    steps = [timed(ctx, names, lifted, ctx.velocity(names), slow=SLOW)]
    q_up = lifted[-1]
    into_hand = msg.goal_name == "person_hand"
    if into_hand:  # plan to just above the hand, then lower the object onto the palm
        cands = [(m, p + np.array([0.0, 0.0, HAND_APPROACH])) for m, p in cands]
    if msg.robot_group.startswith("dual"):
        return _transfer_dual(msg, ctx, rec, hand, held, names, q_up, cands, steps)
    valid = ctx.validity(names, held=[held])
    got = _reach_goal(ctx, rec, hand, cands, valid, names, q_up)
    if isinstance(got, str):
        return rec.fail(got)
    steps.append(timed(ctx, names, got[1], ctx.velocity(names), slow=ARM_SPEED))
    if into_hand:
        pose = ctx.tool_pose_at(hand, names, got[0])
        low = ((pose[0][0], pose[0][1], pose[0][2] - HAND_APPROACH), pose[1])
        down = cartesian_path(ctx, hand, names, got[0], pose, low, n=3)
        touching = ctx.validity(names, held=[held], ignore=[msg.goal_object] if msg.goal_object else [])
        if down is None or not check_segments(touching, down):
            return rec.fail(GOAL_COLLISION if down is not None else NO_IK)
        steps.append(timed(ctx, names, down, ctx.velocity(names), slow=SLOW))
        got = (down[-1], got[1])
    steps.append(Step("handover", hand=hand))
    return rec.done(steps, goal=tuple(float(v) for v in ctx.tool_pose_at(hand, names, got[0])[0]), joints=names,
                    person=msg.goal_object)


def _transfer_level(msg: BehaviorMessage, ctx: Ctx, rec: Recorder, hand: str, held: str, on: list[str], names: tuple[str, ...],
                    cands: Sequence[tuple[np.ndarray, np.ndarray]]) -> MotionResult:
    """Carry a loaded support (the tray with the milk) to the handover: straight moves that keep it level
    (turning only about the vertical), else a joint path checked for tilt; the waist helps reach up.
    Then the person takes it."""
    carried = [held, *on]
    lifted = lift(ctx, rec, msg, hand, names, held, riding=on)
    if lifted is None:
        return rec.fail("cannot lift the object off its support")
    steps = [timed(ctx, names, lifted, ctx.velocity(names), slow=SLOW)]
    reason = NO_IK
    for waist in (False, True):
        jn = arm_joints(hand, waist)
        q_up = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(lifted[-1])
        pose_up = ctx.tool_pose_at(hand, jn, q_up)
        valid = ctx.validity(jn, held=carried, max_tilt=LEVEL_TILT)
        for m, p in cands:
            rec.candidates += 1
            q = ctx.ik(hand, p, quat_from_matrix(m), seeds=[q_up], use_waist=waist, quick=True)
            if q is None:
                continue
            with valid.preserved():
                if not valid(q):
                    reason = GOAL_COLLISION
                    continue
            n = max(4, int(math.ceil(math.dist(pose_up[0], p) / 0.03)))
            path = cartesian_path(ctx, hand, jn, q_up, pose_up, (tuple(p), quat_from_matrix(m)), n=n, use_waist=waist)
            if path is None or not check_segments(valid, path):
                res = plan_path(ctx, rec, jn, valid, q_up, [q], len(rec.queries))
                if not res.ok:
                    reason = res.reason or NO_PATH
                    continue
                path = list(res.path)
            steps += [timed(ctx, jn, path, ctx.velocity(jn), slow=LEVEL_SPEED), Step("handover", hand=hand)]
            with ctx.assume(jn, path[-1], {}):  # the open hand then leaves the handle the person now holds
                end = ctx.tool_pose_at(hand, jn, path[-1])
                home = np.asarray(ctx.shoulder(hand)) - np.asarray(end[0])
                home[2] = 0.0
                home /= max(float(np.linalg.norm(home)), 1e-9)
                back = None
                for d in (-matrix_from_quat(end[1])[:, 2], home, home + np.array([0.0, 0.0, 1.0])):
                    away = (tuple(np.asarray(end[0]) + d / np.linalg.norm(d) * WITHDRAW_M), end[1])
                    back = cartesian_path(ctx, hand, jn, tuple(path[-1]), end, away, n=4, use_waist=waist)
                    if back is not None:
                        break
            if back is not None:
                steps.append(timed(ctx, jn, back, ctx.velocity(jn), slow=SLOW))
            return rec.done(steps, goal=tuple(float(v) for v in ctx.tool_pose_at(hand, jn, path[-1])[0]), joints=jn,
                            person=msg.goal_object, riders=tuple(on))
    return rec.fail(reason)


def _facing_point(msg: BehaviorMessage) -> np.ndarray:
    """What the offered part should face: the person's body for a held-out-hand goal, else the goal itself."""
    if msg.goal_name == "person_reach":
        body = next((o for o in (*msg.static_objects, *msg.dynamic_objects) if o.name == msg.goal_object), None)
        if body is not None:
            return np.asarray(body.pose.xyz, float)
    return np.asarray(msg.goal_position.xyz, float)  # type: ignore[union-attr]


def _support_poses(centre: np.ndarray, far: np.ndarray, half: float, other: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """Where the second hand steadies the object: around its far side, facing it, from that hand's side first."""
    out = []
    toward = 1.0 if other == "left_hand" else -1.0  # turn the far direction towards the supporting arm
    for ang in (1.2, 0.9, 1.5, 0.6):
        for pitch in (0.0, math.radians(25)):
            d = rot_z(toward * ang) @ far
            for down in (True, False):
                m = side_grasp(yaw_of(-d), down, pitch)
                out.append((centre - m[:, 2] * (half + 0.035), m))
    return out


def _transfer_dual(msg, ctx, rec, hand, held, names, q_up, cands, steps) -> MotionResult:
    """Both arms in ONE joint space: the holding hand to the goal, the other supporting beside it."""
    other = "right_hand" if hand == "left_hand" else "left_hand"
    both = names + arm_joints(other)
    q_other = ctx.joint_positions(arm_joints(other))
    start = tuple(q_up) + tuple(q_other)
    valid = ctx.validity(both, held=[held], hands_touching=[hand, other])
    obj = msg.target_object
    half = 0.5 * (obj.box[1][0] - obj.box[0][0])
    reason = NO_IK
    for m, p in cands:
        rec.candidates += 1
        q1 = ctx.ik(hand, p, quat_from_matrix(m), seeds=[q_up], quick=True)
        if q1 is None:
            continue
        far = m[:, 2].copy()
        far[2] = 0.0
        far /= max(np.linalg.norm(far), 1e-9)
        for p2, m2 in _support_poses(p, far, half, other):
            q2 = ctx.ik(other, p2, quat_from_matrix(m2), seeds=[q_other], quick=True)
            if q2 is None:
                continue
            goal = tuple(q1) + tuple(q2)
            with valid.preserved():
                if not valid(goal):
                    reason = GOAL_COLLISION
                    continue
            res = plan_path(ctx, rec, both, valid, start, [goal], len(rec.queries))
            if res.ok:
                steps.append(timed(ctx, both, res.path, ctx.velocity(both), slow=ARM_SPEED))
                steps.append(Step("handover", hand=f"{hand},{other}"))  # the person takes it; both hands open
                return rec.done(steps, goal=tuple(float(v) for v in p), joints=both, second_hand=tuple(float(v) for v in p2),
                                person=msg.goal_object)
            reason = res.reason or NO_PATH
    return rec.fail(reason)



# --- MoveArm ------------------------------------------------------------------------------------------
def move_arm(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Move the hand (and what it holds) to the goal pose, or back to its home posture if none."""
    rec = Recorder("MoveArm", opts)
    hand = msg.hand or "left_hand"
    names = arm_joints(hand)
    held = [msg.held_object] if msg.held_object else []
    valid = ctx.validity(names, held=held)
    start = ctx.joint_positions(names)
    if msg.goal_position is None:
        goal = ctx.home(names)
        res = plan_path(ctx, rec, names, valid, start, [goal])
        if not res.ok:
            return rec.fail(res.reason)
        return rec.done([timed(ctx, names, res.path, ctx.velocity(names), slow=ARM_SPEED)])
    tq = ctx.tool_pose(hand)[1]
    got = _reach_goal(ctx, rec, hand, [(matrix_from_quat(tq), np.asarray(msg.goal_position.xyz))], valid, names, start)
    if isinstance(got, str):
        return rec.fail(got)
    return rec.done([timed(ctx, names, got[1], ctx.velocity(names), slow=ARM_SPEED)])



def _pose_chain(ctx: Ctx, hand: str, names: tuple[str, ...], q0: tuple[float, ...], tool_poses, use_waist: bool = False):
    path = [q0]
    for p, q in tool_poses:
        nxt = ctx.ik(hand, p, q, seeds=[path[-1]], use_waist=use_waist)
        if nxt is None or max(abs(a - b) for a, b in zip(nxt, path[-1])) > 0.6:
            return None
        path.append(nxt)
    return path


def retreat(ctx: Ctx, rec: Recorder, hand: str, names: tuple[str, ...], q: tuple[float, ...], dist: float = PREGRASP_M,
            use_waist: bool = False) -> list | None:
    """Back the open hand out along its approach axis from configuration ``q``."""
    pose = ctx.tool_pose_at(hand, names, q)
    m = matrix_from_quat(pose[1])
    back = (tuple(np.asarray(pose[0]) - m[:, 2] * dist + np.array([0, 0, 0.03])), pose[1])
    return cartesian_path(ctx, hand, names, q, pose, back, n=4, use_waist=use_waist or len(names) > 6)

