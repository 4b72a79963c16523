"""The behavior modules: one motion planner per kind of primitive action (paper §2.2.3).

Each behavior turns a :class:`BehaviorMessage` into a :class:`MotionResult`: it generates goal
candidates from the message (object pose, affordance boxes, constraints), orders them (most
natural first), solves IK per candidate and plans the first feasible one with OMPL (straight line
first). ``baseline=True`` disables the straight-line try and the candidate ordering, for the
benchmark's plain comparison. Registry: :data:`BEHAVIORS` by name; :func:`behavior_for` maps a
primitive action to its behavior when the action library does not say.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

from planner.motion.geometry import matrix_from_quat, matrix_from_rpy, quat_from_matrix, rot_axis, rot_z, side_grasp, wrap_angle, yaw_of
from planner.motion.message import BehaviorMessage, ObjectMsg
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import (GOAL_COLLISION, NO_IK, NO_PATH, NOT_HELD, Ctx, MotionResult, Recorder, Step,
                                      cartesian_path, check_segments, plan_path, timed)
from sim.types import ARM_JOINTS, WAIST_JOINTS

PREGRASP_M = 0.10  # the final approach: a straight 10 cm along the tool axis
LIFT_M = 0.07
HAND_CLEARANCE = 0.055
HAND_APPROACH = 0.06  # the last straight stretch down onto the person's palm  # the object's grasp point above the person's palm
ARM_SPEED = 0.6  # fraction of the joint velocity limits used for free motions
SLOW = 0.25  # ... and for contact motions (final approach, tilt, door arc)

Behavior = Callable[[BehaviorMessage, Ctx, PlanOptions, bool], MotionResult]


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
                start: tuple[float, ...]) -> tuple[tuple[float, ...], tuple[float, ...]] | str:
    """First candidate tool pose (matrix, position) with IK and a planned path: (goal q, path) or a reason.

    IK runs in two passes: a quick one from the start posture over every candidate, then the full
    seeded one; an unreachable candidate costs little in the first pass.
    """
    reason = NO_IK
    for quick in (True, False):
        for m, p in cands:
            rec.candidates += 1
            q = ctx.ik(hand, p, quat_from_matrix(m), seeds=[start[-6:]], use_waist=len(names) > 6, quick=quick)
            if q is None:
                continue
            with valid.preserved():
                free = valid(q)
            if not free:
                reason = GOAL_COLLISION
                continue
            res = plan_path(ctx, rec, names, valid, start, [q], len(rec.queries))
            if res.ok:
                return q, res.path  # type: ignore[return-value]
            reason = res.reason or NO_PATH
        if reason != NO_IK:
            break  # reachable candidates exist; the full pass would find the same ones
    return reason


def _grasp_angles(baseline: bool) -> list[tuple[float, float]]:
    """(yaw offset, downward pitch) of grasp approaches: straight and level first, unless baseline."""
    grid = [(math.radians(y), math.radians(p)) for y in (-60, -40, -20, 0, 20, 40, 60) for p in (0, 25)]
    return grid if baseline else sorted(grid, key=lambda a: abs(a[0]) + 0.5 * a[1])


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
    # no named part: the frontal grasp still closes on the part made for wrapping, if the object has one
    body = aff or obj.affordance("wrap")
    centre = np.asarray(body.pose.xyz) if body else _centre(obj)
    shoulder = np.asarray(ctx.shoulder(hand))
    if aff is not None and aff.kind == "grasp":  # a handle: come from outside, towards the object's centre
        base_yaw = yaw_of(_centre(obj) - centre)
    else:  # a side grasp from the robot's direction
        base_yaw = yaw_of(centre - shoulder)
    cands = []
    for off, pitch in _grasp_angles(baseline):
        for down in (True, False):
            m = side_grasp(base_yaw + off, down, pitch)
            cands.append((m, centre - m[:, 2] * PREGRASP_M))
    for waist in (False, True):
        names = arm_joints(hand, waist)
        start = ctx.joint_positions(names)
        valid = ctx.validity(names)
        touch = ctx.validity(names, ignore=[obj.name])
        got = _reach_goal(ctx, rec, hand, cands, valid, names, start)
        if isinstance(got, str):
            reason = got
            continue
        q_pre, path = got
        pre_pose = ctx.tool_pose_at(hand, names, q_pre)
        m = matrix_from_quat(pre_pose[1])
        grasp_pose = (tuple(np.asarray(pre_pose[0]) + m[:, 2] * PREGRASP_M), pre_pose[1])
        final = cartesian_path(ctx, hand, names, q_pre, pre_pose, grasp_pose, n=5, use_waist=waist)
        if final is None or not check_segments(touch, final):
            reason = NO_IK if final is None else GOAL_COLLISION
            continue
        vel = ctx.velocity(names)
        return rec.done([timed(ctx, names, path, vel, slow=ARM_SPEED), timed(ctx, names, final, vel, slow=SLOW)],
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


def lift(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, names: tuple[str, ...], held: str, height: float = LIFT_M):
    """A straight lift of the held object off its support (the support may touch it at the start)."""
    q0 = ctx.joint_positions(names)
    pose0 = ctx.tool_pose(hand)
    pose1 = ((pose0[0][0], pose0[0][1], pose0[0][2] + height), pose0[1])
    path = cartesian_path(ctx, hand, names, q0, pose0, pose1, n=4)
    if path is None:
        return None
    support = _support_of(msg, msg.target_object) if msg.target_object else []
    v = ctx.validity(names, held=[held], ignore=support)
    return path if check_segments(v, path) else None


def _handover_points(msg: BehaviorMessage, ctx: Ctx, hand: str, dual: bool = False) -> list[np.ndarray]:
    """Where to offer the object: above the person's extended hand, or held out from the shoulder towards the person."""
    goal = msg.goal_position
    if goal is None:
        return []
    g = np.asarray(goal.xyz, float)
    if msg.goal_name == "person_hand":
        return [g + np.array([0.0, 0.0, HAND_CLEARANCE]), g + np.array([0.0, 0.0, HAND_CLEARANCE + 0.01])]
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
    """Carry the held object to the person (or the extended hand), turned as the affordance asks."""
    rec = Recorder("TransferObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    if not held or msg.target_object is None:
        return rec.fail(NOT_HELD)
    obj = msg.target_object
    points = _handover_points(msg, ctx, hand, msg.robot_group.startswith("dual"))
    if not points:
        return rec.fail("no goal position")
    person = np.asarray(msg.goal_position.xyz)  # type: ignore[union-attr]
    tp, tq = ctx.tool_pose(hand)
    m_tool = matrix_from_quat(tq)
    obj_c = np.asarray(obj.pose.xyz)
    aff = obj.affordance(msg.target_affordance) if msg.target_affordance else None
    if msg.target_affordance and aff is None:
        return rec.fail(f"{obj.name} has no {msg.target_affordance} affordance")
    rel = np.asarray(tp) - obj_c  # tool offset from the object's frame (rotates with the object)
    cands = []
    for point in points:
        if aff is not None:  # turn so the part faces the person; within 15 degrees (the social check allows 20)
            part = wrap_angle(yaw_of(person - point) - yaw_of(np.asarray(aff.pose.xyz) - obj_c))
            turns = [part + math.radians(d) for d in (0, -8, 8, -15, 15)]
        elif msg.robot_group.startswith("dual"):  # hold it from the side, its far side open to the other hand
            s_other = np.asarray(ctx.shoulder("right_hand" if hand == "left_hand" else "left_hand"))
            across = wrap_angle(yaw_of(s_other - np.asarray(ctx.shoulder(hand))) - yaw_of(m_tool[:, 2]))
            turns = [across, across - 0.4 * np.sign(across), 0.0]
        else:  # hold it out pointing at the person, or as it is held now
            ahead = wrap_angle(yaw_of(person - point) - yaw_of(m_tool[:, 2]))
            turns = [ahead, ahead / 2, 0.0, ahead + 0.3, ahead - 0.3]
        for rank, t in enumerate(turns):
            r = rot_z(t)
            cands.append((rank, r @ m_tool, point + r @ rel))
    if baseline:
        cands.sort(key=lambda c: tuple(c[2]))
    elif msg.robot_group.startswith("dual"):
        cands.sort(key=lambda c: c[0])  # the side hold at every point before any other turn
    cands = [(m, p) for _, m, p in cands]
    names = arm_joints(hand)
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
    return rec.done(steps, goal=tuple(float(v) for v in ctx.tool_pose_at(hand, names, got[0])[0]), joints=names)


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
                return rec.done(steps, goal=tuple(float(v) for v in p), joints=both, second_hand=tuple(float(v) for v in p2))
            reason = res.reason or NO_PATH
    return rec.fail(reason)


# --- MoveBase ---------------------------------------------------------------------------------------
BASE_HALF = (0.25, 0.23)  # the base's footprint (half sizes, m) as the 2D map sees it
BASE_CLEARANCE = 0.03
WORK_GAP = 0.3  # room between the base and a floor-standing target, for the arms to work in
BASE_HEIGHT = 0.35  # objects whose box starts above this pass over the base (things on tables)


def _footprints(msg: BehaviorMessage) -> list[tuple[float, float, float, float]]:
    """The 2D map: xy boxes of everything the base could hit."""
    out = []
    for o in (*msg.static_objects, *msg.dynamic_objects, *([msg.target_object] if msg.target_object else [])):
        if o.box[0][2] < BASE_HEIGHT:
            out.append((o.box[0][0], o.box[0][1], o.box[1][0], o.box[1][1]))
    return out


def base_validity(boxes: Sequence[tuple[float, float, float, float]], clearance: float = BASE_CLEARANCE) -> Callable[[Sequence[float]], bool]:
    """(x, y, yaw) -> the base rectangle, grown by ``clearance``, overlaps no box (separating axes)."""
    hx, hy = BASE_HALF[0] + clearance, BASE_HALF[1] + clearance

    def valid(q: Sequence[float]) -> bool:
        x, y, yaw = q[0], q[1], q[2]
        c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
        ex, ey = hx * c + hy * s, hx * s + hy * c  # the rotated rectangle's xy half extents
        for x0, y0, x1, y1 in boxes:
            bx, by = (x0 + x1) / 2, (y0 + y1) / 2
            bhx, bhy = (x1 - x0) / 2, (y1 - y0) / 2
            dx, dy = x - bx, y - by
            if abs(dx) > ex + bhx or abs(dy) > ey + bhy:
                continue  # separated along a world axis
            ca, sa = math.cos(yaw), math.sin(yaw)
            # the base's own axes
            if abs(dx * ca + dy * sa) > hx + bhx * abs(ca) + bhy * abs(sa):
                continue
            if abs(-dx * sa + dy * ca) > hy + bhx * abs(sa) + bhy * abs(ca):
                continue
            return False
        return True

    return valid


def base_goal(msg: BehaviorMessage, valid: Callable[[Sequence[float]], bool], baseline: bool, standoff: float = 0.32) -> list[tuple[float, float, float]]:
    """Base poses facing the target from its approach side, as close as the map allows."""
    if msg.goal_position is not None and msg.target_object is None:
        g = msg.goal_position
        return [(g.xyz[0], g.xyz[1], g.rpy[2])]
    tgt = msg.target_object
    if tgt is None:
        return []
    c = _centre(tgt) if msg.goal_name != "person_hand" else np.asarray(msg.goal_position.xyz)  # type: ignore[union-attr]
    cur = msg.current_position.xyz if msg.current_position else (0.0, 0.0, 0.0)
    home = yaw_of(np.asarray(cur[:2]) - c[:2])  # from the target towards where the robot is now
    found = []
    offsets = [math.radians(d) for d in range(-150, 181, 30)]
    for off in offsets:
        a = home + off
        u = np.array([math.cos(a), math.sin(a)])
        for k in range(45):  # march out until the footprint is free, but stay within reach
            d = standoff + 0.02 * k
            q = (float(c[0] + u[0] * d), float(c[1] + u[1] * d), wrap_angle(a + math.pi))
            if valid(q):
                found.append((d + 0.15 * abs(off), q))
                break
    if baseline:
        return [q for _, q in found]
    return [q for _, q in sorted(found)]


def move_base(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """RRT* in SE(2) over the 2D map to a pose in front of the target, arriving along its approach line."""
    from planner.motion.ompl_backend import plan_se2
    from sim.types import BASE_JOINTS

    rec = Recorder("MoveBase", opts)
    boxes = _footprints(msg)
    valid = base_validity(boxes)
    start = ctx.joint_positions(BASE_JOINTS)
    if not valid(start):  # started touching: plan with no clearance rather than refuse to move
        valid = base_validity(boxes, 0.0)
    goal_valid = valid
    tgt = msg.target_object
    if tgt is not None and tgt.box[0][2] < BASE_HEIGHT:  # standing on the floor (a person, a fridge): leave room to work
        g = WORK_GAP
        grown = [b for b in boxes if b != (tgt.box[0][0], tgt.box[0][1], tgt.box[1][0], tgt.box[1][1])]
        grown.append((tgt.box[0][0] - g, tgt.box[0][1] - g, tgt.box[1][0] + g, tgt.box[1][1] + g))
        goal_valid = base_validity(grown)
    goals = base_goal(msg, goal_valid, baseline)
    if not goals:
        return rec.fail(GOAL_COLLISION if msg.target_object else "no goal position")
    xs = [b[0] for b in boxes] + [b[2] for b in boxes] + [start[0], *(g[0] for g in goals)]
    ys = [b[1] for b in boxes] + [b[3] for b in boxes] + [start[1], *(g[1] for g in goals)]
    bounds = (min(xs) - 1.0, min(ys) - 1.0, max(xs) + 1.0, max(ys) + 1.0)
    base_opts = replace(opts, planner="rrtstar" if opts.planner == "rrtconnect" else opts.planner, simplify="shortcut")
    reason = NO_PATH
    for g in goals:
        rec.candidates += 1
        pre = (g[0] - 0.25 * math.cos(g[2]), g[1] - 0.25 * math.sin(g[2]), g[2])  # back off along the heading
        last = [pre, g]
        if not valid(pre):
            last = [g]
        res = rec.add(plan_se2(bounds, valid, start, last[0], replace(base_opts, seed=opts.seed * 101 + len(rec.queries),
                                                                          cost_threshold=1.2 * math.dist(start[:2], last[0][:2]) + 0.5)))
        if not res.ok:
            reason = res.reason
            continue
        path = list(res.path)
        if len(last) == 2:
            yaw = path[-1][2]
            path.append((g[0], g[1], yaw))
        steps = [timed(ctx, BASE_JOINTS, path, ctx.velocity(BASE_JOINTS), acc_factor=1.0, slow=0.8)]
        return rec.done(steps, goal=g)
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


# --- PourObject -------------------------------------------------------------------------------------
POUR_TILT = math.radians(120.0)
POUR_BACK = 0.02  # the spout stays this far short of the opening's centre: the stream runs forward
CARRY_TILT = math.radians(30.0)  # a container with a drink in it stays this upright on its way
POUR_TILT_S = 3.0  # tilt slowly and evenly: the drink runs out gradually and lands in the target
POUR_WAIT_S = 2.0  # let the drink run out before tilting back


def _pose_chain(ctx: Ctx, hand: str, names: tuple[str, ...], q0: tuple[float, ...], tool_poses, use_waist: bool = False):
    path = [q0]
    for p, q in tool_poses:
        nxt = ctx.ik(hand, p, q, seeds=[path[-1]], use_waist=use_waist)
        if nxt is None or max(abs(a - b) for a, b in zip(nxt, path[-1])) > 0.6:
            return None
        path.append(nxt)
    return path


def _pour_frames(src: ObjectMsg, lip_w: np.ndarray, top: np.ndarray, turn: float, lip: float, tool: tuple, n: int = 14):
    """Tool poses tilting ``src`` so its lip ends just above ``top`` (the target's opening).

    The object turns by ``turn`` about the vertical, then tips about the horizontal axis that
    lowers its lip side, the lip kept over the target's opening.
    """
    op = np.asarray(src.pose.xyz)
    r_obj = matrix_from_rpy(src.pose.rpy)
    lip_o = r_obj.T @ (lip_w - op)  # the lip in the object frame
    d = lip_w - op
    d[2] = 0.0
    if np.linalg.norm(d) < 1e-3:  # no spout: pour over its rim towards the target
        d = top - op
        d[2] = 0.0
    d /= np.linalg.norm(d)
    rz = rot_z(turn)
    d_t = rz @ d
    axis = np.cross([0.0, 0.0, 1.0], d_t)
    m_tool = matrix_from_quat(tool[1])
    rel_p = r_obj.T @ (np.asarray(tool[0]) - op)
    rel_r = r_obj.T @ m_tool
    pour_point = top + np.array([0.0, 0.0, lip])
    height = src.box[1][2] - src.box[0][2]
    out = []
    for k in range(n + 1):
        th = POUR_TILT * k / n
        r_k = rot_axis(axis, th) @ rz @ r_obj
        # the lip goes over the target first, high enough that the body (hanging below the lip
        # while nearly upright) clears the rim; it sinks to the pour height as the drink starts to run
        clear = max(0.0, height * math.cos(th)) + 0.01
        lip_k = pour_point + np.array([0.0, 0.0, clear]) - d_t * (POUR_BACK + (0.06 if k == 0 else 0.0))
        o_k = lip_k - r_k @ lip_o
        out.append(_pose_of(r_k @ rel_r, o_k + r_k @ rel_p))
    return out


def steady(names: Sequence[str], path: Sequence[Sequence[float]], seconds: float):
    """A trajectory through ``path`` at an even pace over ``seconds``: a pour must not stop and start."""
    from sim.types import JointTrajectory

    lengths = [max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(path, path[1:])]
    total = sum(lengths) or 1.0
    times = [0.0]
    for dl in lengths:
        times.append(times[-1] + seconds * dl / total)
    return JointTrajectory(tuple(names), tuple(times), tuple(tuple(q) for q in path))


def pour_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Bring the held drink's lip over the target's contain box and tilt it there, then tilt back."""
    rec = Recorder("PourObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    dest = msg.destination
    src = msg.target_object
    if not held or src is None or src.name != held:
        return rec.fail(NOT_HELD)
    if dest is None:
        return rec.fail("no container to pour into")
    box = dest.affordance("contain")
    if box is None:
        return rec.fail(f"{dest.name} has no contain affordance")
    spout = src.affordance("pour")
    if spout is not None:  # the spout's rim: its box's outer edge along the object's front (x) axis
        r_src = matrix_from_rpy(src.pose.rpy)
        lip_w = np.asarray(spout.pose.xyz) + r_src[:, 0] * (spout.size[0] / 2)
    else:
        c = src.affordance("contain")
        lip_w = np.asarray(c.pose.xyz) + np.array([0, 0, c.size[2] / 2]) if c else np.array([*src.pose.xyz[:2], src.box[1][2]])
    top = np.asarray(box.pose.xyz) + np.array([0.0, 0.0, box.size[2] / 2])
    names = arm_joints(hand)
    lifted = lift(ctx, rec, msg, hand, names, held)
    if lifted is None:
        return rec.fail("cannot lift the object off its support")
    q_up = lifted[-1]
    with ctx.assume(names, q_up, {}):
        tool = ctx.tool_pose(hand)
    src_up = replace(src, pose=replace(src.pose, xyz=(src.pose.xyz[0], src.pose.xyz[1], src.pose.xyz[2] + LIFT_M)))
    lip_up = lip_w + np.array([0.0, 0.0, LIFT_M])
    d = lip_w[:2] - np.asarray(src.pose.xyz[:2])
    prefer = wrap_angle(yaw_of(top[:2] - np.asarray(tool[0][:2])) - (yaw_of(d) if np.linalg.norm(d) > 1e-3 else 0.0))
    turns = [prefer + math.radians(t) for t in (0, 30, -30, 60, -60, 90, -90)]
    if baseline:
        turns.sort()
    reason = NO_IK
    lift_step = timed(ctx, names, lifted, ctx.velocity(names), slow=SLOW)
    tilt_now = math.acos(max(-1.0, min(1.0, math.cos(src.pose.rpy[0]) * math.cos(src.pose.rpy[1]))))
    for waist in (False, True):  # the waist adds the reach a pour over the target may need
        jn = arm_joints(hand, waist)
        start = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(q_up)
        valid = ctx.validity(jn, held=[held])
        vel = ctx.velocity(jn)
        for turn in turns:
            for lip in (0.03, 0.06, 0.09):
                rec.candidates += 1
                tools = _pour_frames(src_up, lip_up, top, turn, lip, tool)
                q0 = ctx.ik(hand, tools[0][0], tools[0][1], seeds=[start], use_waist=waist)
                if q0 is None:
                    continue
                tilt = _pose_chain(ctx, hand, jn, q0, tools[1:], use_waist=waist)
                if tilt is None:
                    continue
                if not check_segments(valid, tilt, step=0.02):
                    reason = GOAL_COLLISION
                    continue
                res = plan_path(ctx, rec, jn, ctx.validity(jn, held=[held], max_tilt=tilt_now + CARRY_TILT), start, [q0], len(rec.queries))
                if not res.ok:
                    reason = res.reason
                    continue
                steps = [lift_step, timed(ctx, jn, res.path, vel, slow=ARM_SPEED),
                         Step("move", steady(jn, tilt, POUR_TILT_S)), Step("wait", seconds=POUR_WAIT_S),
                         timed(ctx, jn, list(reversed(tilt)), vel, slow=SLOW)]
                return rec.done(steps, pour_point=tuple(float(v) for v in top), into=dest.name, turn=float(turn), lip=lip, joints=jn)
    return rec.fail(reason)


# --- PlaceObject: putup_object, putin_object, relocate's put-down ------------------------------------------
def _place_candidates(msg: BehaviorMessage, obj: ObjectMsg, baseline: bool) -> list[np.ndarray]:
    """Where the held object's centre may go: on the destination's support/contain box, or set aside."""
    half_h = 0.5 * (obj.box[1][2] - obj.box[0][2])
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
        return pts if baseline else sorted(pts, key=lambda p: float(np.linalg.norm(p[:2] - here[:2])) if aff and aff.size[0] > 0.4 else 0.0)
    # aside: sideways from where it stands, away from what it blocked, on the same surface
    c = np.asarray(obj.pose.xyz)
    z = c[2] + 0.015  # the object's frame sits at its base
    offs = _ordered([-0.2, -0.15, -0.1, 0.1, 0.15, 0.2], baseline)
    return [np.array([c[0], c[1] + d, z]) for d in offs] + [np.array([c[0] + d, c[1], z]) for d in offs]


def place_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Carry the held object above its place, then lower it straight down onto it (putup/putin)."""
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
    m = matrix_from_quat(tq)
    reason = NO_IK
    vel = ctx.velocity(names)
    for c in _place_candidates(msg, obj, baseline):
        rec.candidates += 1
        above = c + np.array([0.0, 0.0, 0.06])
        q_above = ctx.ik(hand, above + rel, tq, seeds=[q_up])
        if q_above is None:
            continue
        down = cartesian_path(ctx, hand, names, q_above, (tuple(above + rel), tq), (tuple(c + rel), tq), n=3)
        if down is None or not check_segments(touch, down):
            reason = GOAL_COLLISION if down is not None else NO_IK
            continue
        res = plan_path(ctx, rec, names, valid, q_up, [q_above], len(rec.queries))
        if not res.ok:
            reason = res.reason
            continue
        return rec.done([timed(ctx, names, lifted, vel, slow=SLOW), timed(ctx, names, res.path, vel, slow=ARM_SPEED),
                         timed(ctx, names, down, vel, slow=SLOW)], place=tuple(float(v) for v in c))
    return rec.fail(reason)


def retreat(ctx: Ctx, rec: Recorder, hand: str, names: tuple[str, ...], q: tuple[float, ...], dist: float = PREGRASP_M) -> list | None:
    """Back the open hand out along its approach axis from configuration ``q``."""
    pose = ctx.tool_pose_at(hand, names, q)
    m = matrix_from_quat(pose[1])
    back = (tuple(np.asarray(pose[0]) - m[:, 2] * dist + np.array([0, 0, 0.03])), pose[1])
    return cartesian_path(ctx, hand, names, q, pose, back, n=4)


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
        put = place_object(replace(msg, held_object=obj.name, destination=None), ctx, opts, baseline)
    rec.queries += list(put.queries)
    rec.checks += put.checks
    if not put.ok:
        return rec.fail(put.reason)
    q_put = put.steps[-1].trajectory.positions[-1]  # type: ignore[union-attr]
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
