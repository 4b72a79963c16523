"""TransferObject: carry the held object to the person and hand it over (one arm, both arms in one
joint space, or a loaded tray kept level); and MoveArm, a free move of the hand.

Where the object is offered comes from the message (the person's extended hand, or where the
person's nearer hand reaches when held out, along its arm's sweep); how it is turned comes from the
constraints (the affordance to face the person). The last step is the ``handover``: the person
takes it and the robot's hand(s) open.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import levelling, matrix_from_quat, matrix_of, quat_from_matrix, rot_axis, rot_z, side_grasp, wrap_angle, yaw_of
from stamp.planner.motion.message import HELD_OFF_CENTRE, BehaviorMessage, Pose6D, free_handle
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.results import GOAL_COLLISION, NO_IK, NO_PATH, NOT_HELD, MotionResult, Recorder, Step
from stamp.planner.motion.skills import (ARM_SPEED, SLOW, arm_joints, cartesian_path, check_segments, held_as_now, lift_path, other_hand,
                                   plan_path, reach_goal, riders, timed)
from stamp.sim.types import BASE_JOINTS, WAIST_JOINTS

HAND_CLEARANCE = 0.055  # the held object's frame (its base) above the centre of the person's palm
HAND_APPROACH = 0.06  # the last straight stretch down onto the person's palm
LEVEL_TILT = math.radians(3.0)  # a loaded tray tilts no more than this on its way to the person
WITHDRAW_M = 0.08  # the open hand backs off the handle it let go this far
LEVEL_SPEED = 0.3  # ... and moves gently (what stands on it is not held)
OFFER_TOL = 0.004  # an object offered where the person will reach out to comes this near the offer first
LOOK_OFFERS = 24  # offer poses of a handover tried by a look-ahead from a candidate stance
ROLLS = (math.pi / 2, -math.pi / 2, math.pi / 4, -math.pi / 4)  # turns about the offered part's axis (nothing to spill)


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
        # (a tray to the bottom of the sweep, the hand under its flat middle; anything else not there, where the
        # hand cannot come up under it)
        sweep = msg.person_reach[1:] if level else msg.person_reach[1:-1]
        lower = [np.asarray(p, float) + lift + u * d for p in sweep for d in (0.03, 0.0)]
        return out + lower if not level else lower + out
    s = np.asarray(ctx.shoulder(hand), float)
    if dual:  # both hands work in front of the chest, between the shoulders
        s = 0.5 * (s + np.asarray(ctx.shoulder("right_hand" if hand == "left_hand" else "left_hand"), float))
    d = g[:2] - s[:2]
    dist = float(np.linalg.norm(d))
    u = d / max(dist, 1e-9)
    if dual:  # two hands meet in front of the chest: halfway between straight ahead and the person
        yaw = ctx.joint_positions(BASE_JOINTS)[2]
        u = u + np.array([math.cos(yaw), math.sin(yaw)])
        u /= max(float(np.linalg.norm(u)), 1e-9)
    out = []
    for r in (0.36, 0.44, 0.28):
        r = min(r, dist - 0.3)  # stay out of the person's body
        for z in (0.98, 0.9, 1.06):
            out.append(np.array([s[0] + u[0] * r, s[1] + u[1] * r, z]))
    return out


def offer_poses(msg: BehaviorMessage, ctx: Ctx, hand: str, baseline: bool = False) -> list[tuple[np.ndarray, np.ndarray]] | str:
    """Tool poses (rotation, position) that offer the held object at the handover points, turned as the
    constraints ask, the most natural first; or why there are none."""
    held = msg.held_object
    obj = msg.target_object
    assert obj is not None
    points = _handover_points(msg, ctx, hand, msg.robot_group.startswith("dual"), level=bool(riders(msg, held)))
    if not points:
        return "no goal position"
    person = _facing_point(msg)
    tp, tq = ctx.tool_pose(hand)
    m_tool = matrix_from_quat(tq)
    obj_c = np.asarray(obj.pose.xyz)
    aff = obj.affordance(msg.target_affordance) if msg.target_affordance else None
    if msg.target_affordance and aff is None:
        return f"{obj.name} has no {msg.target_affordance} affordance"
    rel = np.asarray(tp) - obj_c  # tool offset from the object's frame (rotates with the object)
    free = free_handle(obj, tp)
    on = riders(msg, held)
    # an object with no part that holds anything, and nothing standing on it, need not stay the way up it was taken
    rollable = not on and not any(a.spills for a in obj.affordances)
    if free is not None:  # held by one handle (a tray): the person takes the other, so that one goes to the hand
        rel = np.asarray(tp) - free
    if on:  # what stands on it is offered level: the tilt the carry left (within its own bound) is taken out
        fix = levelling(matrix_of(obj.pose))
        m_tool, rel = fix @ m_tool, fix @ rel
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
        if aff is not None and rollable:  # nothing in it or on it to spill: it may also turn about the part's axis
            for rank, t in enumerate(turns[:3]):
                axis = rot_z(t) @ (np.asarray(aff.pose.xyz) - obj_c)
                if float(np.linalg.norm(axis)) < 1e-6:
                    continue
                for roll in ROLLS:
                    r = rot_axis(axis / np.linalg.norm(axis), roll) @ rot_z(t)
                    cands.append((len(turns) + rank, r @ m_tool, point + r @ rel))
    if baseline:
        cands.sort(key=lambda c: tuple(c[2]))
    elif msg.robot_group.startswith("dual") or free is not None:
        # the side hold (two hands) or the tray as it is carried (the base stood for it) at every point before any other turn
        cands.sort(key=lambda c: c[0])
    return [(m, p) for _, m, p in cands]


def other_sweeps(msg: BehaviorMessage) -> list[BehaviorMessage]:
    """A handover to a person who holds no hand out, offered along the sweep of each of their other arms
    (the message's own goal is the nearer arm's)."""
    if msg.goal_name != "person_reach":
        return []
    return [replace(msg, goal_position=Pose6D(tuple(float(v) for v in arc[0])), person_reach=arc)
            for arc in msg.person_arcs
            if arc and not (msg.goal_position is not None and np.allclose(arc[0], msg.goal_position.xyz))]


def offer_in_reach(ctx: Ctx, nxt: BehaviorMessage, hand: str, also: Sequence[Sequence[float]] = (), waist: bool = False) -> bool:
    """Some of the first offer poses of a handover (at the person's held-out hand, either hand) has an IK
    solution for the hand holding the object as it holds it now, with what it carries clear of everything
    (no path); with ``waist``, the waist may help (the handover's second try: a carried load may have left
    it bent). The offer poses of each of the person's arms are solved together (``ik_many``)."""
    on = riders(nxt, nxt.held_object)
    with ctx.assume((), (), {o: hand for o in on}):
        return _offer_in_reach(ctx, nxt, hand, on, also, waist)


def _offer_in_reach(ctx: Ctx, nxt: BehaviorMessage, hand: str, on: Sequence[str], also: Sequence[Sequence[float]], waist: bool) -> bool:
    held = held_as_now(ctx, nxt, hand)
    level = LEVEL_TILT if on else None  # a loaded tray: offered as level as it is carried
    # the goal free: a tray held by one handle offered too near (its other handle at the person's hand) meets the
    # robot; an object not held yet (a grasp looking ahead at its handover) is left out, only the arm is checked
    carried = [nxt.held_object, *on] if nxt.held_object and ctx.held_by(hand) == nxt.held_object else []
    left = [] if carried or not nxt.held_object else [nxt.held_object, *on]
    valid = ctx.validity(arm_joints(hand, waist), held=carried, ignore=left, max_tilt=level if carried else None)
    variants = [nxt, *other_sweeps(nxt)]  # which of the person's hands takes it is chosen once the robot stands there
    shoulder = np.asarray(ctx.shoulder(hand))
    variants.sort(key=lambda v: float(np.linalg.norm(np.asarray(v.goal_position.xyz) - shoulder)) if v.goal_position else 0.0)
    for v in variants:
        cands = offer_poses(replace(v, target_object=held), ctx, hand)
        if isinstance(cands, str):
            continue
        # round the offer points (10 cm apart: the person's arm's sweep, not the small offsets at each point)
        # taking their turns in order: the first turn at every point, then the second, ... -- in reach only
        buckets: dict[tuple[float, ...], list[tuple[np.ndarray, np.ndarray]]] = {}
        for m, p in cands:
            if float(np.linalg.norm(p - shoulder)) <= ctx.reach(hand):
                buckets.setdefault(tuple(np.round(np.asarray(p) / 0.1)), []).append((m, p))
        picks = [b[i] for i in range(max((len(b) for b in buckets.values()), default=0)) for b in buckets.values() if i < len(b)]
        picks = picks[:LOOK_OFFERS]
        answers = ctx.ik_many(hand, [(tuple(p), quat_from_matrix(m)) for m, p in picks], use_waist=waist, turn_tol=level)
        for (m, p), q in zip(picks, answers):
            if q is None:
                continue
            with valid.preserved():
                if not valid(q):
                    continue
            if not (level and carried):
                return True
            # a loaded tray also needs a level way there (the joint-space fallback rarely finds one in time)
            jn = arm_joints(hand, waist)
            if _level_lines(ctx, hand, jn, ctx.joint_positions(jn), ctx.tool_pose(hand), (tuple(p), quat_from_matrix(m)),
                            waist, valid) is not None:
                return True
    return False


def transfer_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Carry the held object to the person's hand (extended, or where it reaches when held out), turned as the
    affordance asks; a final ``handover`` step has the person take it and the hand(s) open. A person who
    has not held a hand out may take it with either: the hand nearer the object first, then the other
    (the base move's look-ahead accepted a stance that serves either)."""
    first = _transfer_to(msg, ctx, opts, baseline)
    if first.ok or baseline:
        return first
    spent = first.planning_time
    for variant in other_sweeps(msg):
        other = _transfer_to(variant, ctx, opts)
        spent += other.planning_time
        if other.ok:
            return replace(other, planning_time=spent)
    return replace(first, planning_time=spent)


def _transfer_to(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    rec = Recorder("TransferObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    if not held or msg.target_object is None:
        return rec.fail(NOT_HELD, subject=held, hand=hand)
    cands = offer_poses(msg, ctx, hand, baseline)
    if isinstance(cands, str):
        return rec.fail(cands, "unsupported", held, hand)
    names = arm_joints(hand)
    on = riders(msg, held)
    if on:  # a loaded tray: what stands on it is carried with it, and it stays level
        with ctx.assume(names, ctx.joint_positions(names), {o: hand for o in on}):
            return _transfer_level(msg, ctx, rec, hand, held, on, names, cands)
    lifted = lift_path(ctx, rec, msg, hand, names, held)
    if lifted is None:
        return rec.fail("cannot lift the object off its support", "blocked", held, hand)
    steps = [timed(ctx, names, lifted, slow=SLOW)]
    q_up = lifted[-1]
    into_hand = msg.goal_name == "person_hand"
    if msg.robot_group.startswith("dual"):
        return _transfer_dual(msg, ctx, rec, hand, held, names, q_up,
                              [(m, p + _above(p)) for m, p in cands] if into_hand else cands, steps)
    got: tuple | str = NO_IK
    # an offer where the person's hand will reach out to (their raised arm cannot come nearer) with nothing
    # to turn to the person: every offer pose within a few mm first, else within IK's usual 1 cm (at the
    # edge of the arm's reach); where the constraints turn a part to the person, the offer poses in their
    # order (the part's turn first); onto an extended hand the object is lowered anyway
    tols = (OFFER_TOL, None) if msg.goal_name == "person_reach" and not msg.target_affordance else (None,)
    alone = baseline or offer_in_reach(ctx, msg, hand)
    # into an extended hand: planned to just above it, then lowered onto the palm; where the arm does not
    # reach above it (a hand held out at the edge of its reach), to just short of it on the robot's side,
    # then brought in level
    shoulder = np.asarray(ctx.shoulder(hand))
    ways = [_above, lambda p: _towards(shoulder, p)] if into_hand else [lambda p: np.zeros(3)]  # offset from an offer point
    for way in ways:
        near = [(m, p + way(p)) for m, p in cands]
        for tol in tols:
            for waist in (False, True):  # the arm alone first; the waist helps when the carried load left it bent
                if not waist and not alone:
                    continue  # no offer pose the arm alone reaches (the look-ahead's quick test): the waist must help
                names = arm_joints(hand, waist)
                start = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(q_up)
                valid = rec.watch(ctx.validity(names, held=[held]))
                lower = _lowering(ctx, rec, msg, hand, held, names, waist, way) if into_hand else None
                got = reach_goal(ctx, rec, hand, near, valid, names, start, accept=lower, pos_tol=tol)
                if not isinstance(got, str):
                    break
            if not isinstance(got, str):
                break
        if isinstance(got, str):
            continue
        steps.append(timed(ctx, names, got[1], slow=ARM_SPEED))
        if into_hand:  # then straight down onto the palm (or in level to it), found free before the arm moved
            steps.append(timed(ctx, names, got[2], slow=SLOW))
            got = (got[2][-1], got[1])
        break
    if isinstance(got, str):
        return rec.fail(got, subject=held, hand=hand)
    steps.append(Step("handover", hand=hand))
    return rec.done(steps, goal=tuple(float(v) for v in ctx.tool_pose_at(hand, names, got[0])[0]), joints=names,
                    person=msg.goal_object)


def _lowering(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, held: str, names: tuple[str, ...], waist: bool,
              way: Callable[[np.ndarray], np.ndarray]) -> Callable[[tuple[float, ...]], list[tuple[float, ...]] | str]:
    """The last stretch of a handover into a held-out palm, as ``reach_goal``'s acceptance of a goal above
    (or short of) it: from that goal ``q``, the straight move that takes ``way`` back (the held object may
    touch the person's hand), with the same joints (the waist too where it helped); the path, or why not."""
    touching: list = []  # its validity, made once a goal is there to check (most tries find none)

    def lower(q: tuple[float, ...]) -> list[tuple[float, ...]] | str:
        pose = ctx.tool_pose_at(hand, names, q)
        last = (tuple(np.asarray(pose[0]) - way(np.asarray(pose[0]))), pose[1])
        down = cartesian_path(ctx, hand, names, q, pose, last, n=3, use_waist=waist)
        if down is None:
            return NO_IK
        if not touching:
            touching.append(rec.watch(ctx.validity(names, held=[held], ignore=[msg.goal_object] if msg.goal_object else [])))
        return down if check_segments(touching[0], down) else GOAL_COLLISION
    return lower


def _above(p: np.ndarray) -> np.ndarray:
    """Where the object is lowered onto a held-out palm from: ``HAND_APPROACH`` above the offer point ``p``."""
    return np.array([0.0, 0.0, HAND_APPROACH])


def _towards(shoulder: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The last level stretch into a held-out hand: ``HAND_APPROACH`` from ``p`` towards the robot's shoulder."""
    d = np.append(np.asarray(shoulder[:2], float) - np.asarray(p[:2], float), 0.0)
    return d / max(float(np.linalg.norm(d)), 1e-9) * HAND_APPROACH


def _transfer_level(msg: BehaviorMessage, ctx: Ctx, rec: Recorder, hand: str, held: str, on: list[str], names: tuple[str, ...],
                    cands: Sequence[tuple[np.ndarray, np.ndarray]]) -> MotionResult:
    """Carry a loaded support (the tray with the milk) to the handover: straight moves that keep it level
    (turning only about the vertical), else a joint path checked for tilt; the waist helps reach up.
    Then the person takes it."""
    carried = [held, *on]
    lifted = lift_path(ctx, rec, msg, hand, names, held, riding=on)
    if lifted is None:
        return rec.fail("cannot lift the object off its support", "blocked", held, hand)
    steps = [timed(ctx, names, lifted, slow=SLOW)]
    reason = NO_IK
    for waist in (False, True):
        jn = arm_joints(hand, waist)
        q_up = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(lifted[-1])
        pose_up = ctx.tool_pose_at(hand, jn, q_up)
        valid = rec.watch(ctx.validity(jn, held=carried, max_tilt=LEVEL_TILT))
        for m, p in cands:
            rec.candidates += 1
            q = ctx.ik(hand, p, quat_from_matrix(m), seeds=[q_up], use_waist=waist, quick=True, turn_tol=LEVEL_TILT)
            if q is None:
                continue
            with valid.preserved():
                if not valid(q):
                    reason = GOAL_COLLISION
                    continue
            path = _level_lines(ctx, hand, jn, q_up, pose_up, (tuple(p), quat_from_matrix(m)), waist, valid)
            if path is None:
                res = plan_path(ctx, rec, jn, valid, q_up, [q])
                if not res.ok:
                    reason = res.reason or NO_PATH
                    continue
                path = list(res.path)
            steps += [timed(ctx, jn, path, slow=LEVEL_SPEED), Step("handover", hand=hand)]
            with ctx.assume(jn, path[-1], {}):  # the open hand then leaves the handle the person now holds
                end = ctx.tool_pose_at(hand, jn, path[-1])
                home = np.asarray(ctx.shoulder(hand)) - np.asarray(end[0])
                home[2] = 0.0
                home /= max(float(np.linalg.norm(home)), 1e-9)
                back = None
                axis = -matrix_from_quat(end[1])[:, 2]  # back along the approach (half as far at the edge of reach), rising; home
                up = np.array([0.0, 0.0, 1.0])
                for d, dist in ((axis, WITHDRAW_M), (axis, WITHDRAW_M / 2), (axis + up, WITHDRAW_M), (home, WITHDRAW_M),
                                (home + up, WITHDRAW_M)):
                    away = (tuple(np.asarray(end[0]) + d / np.linalg.norm(d) * dist), end[1])
                    back = cartesian_path(ctx, hand, jn, tuple(path[-1]), end, away, n=4, use_waist=waist)
                    if back is not None:
                        break
            if back is not None:
                steps.append(timed(ctx, jn, back, slow=SLOW))
            return rec.done(steps, goal=tuple(float(v) for v in ctx.tool_pose_at(hand, jn, path[-1])[0]), joints=jn,
                            person=msg.goal_object, riders=tuple(on))
    return rec.fail(reason, subject=held, hand=hand)


def _level_lines(ctx: Ctx, hand: str, jn: tuple[str, ...], q0: tuple[float, ...], pose0: tuple, pose1: tuple, waist: bool,
                 valid: object) -> list[tuple[float, ...]] | None:
    """Straight moves of the tool, kept level, from ``pose0`` to ``pose1``: the line between them, else up (or
    down) first and then across, else across first and then up; joint waypoints checked free, or None."""
    a, b = np.asarray(pose0[0], float), np.asarray(pose1[0], float)
    for via in (None, (a[0], a[1], b[2]), (b[0], b[1], a[2])):
        legs = [(pose0, pose1)] if via is None else [(pose0, (via, pose0[1])), ((via, pose0[1]), pose1)]
        path: list[tuple[float, ...]] | None = [tuple(q0)]
        for s, e in legs:
            n = max(2, int(math.ceil(math.dist(s[0], e[0]) / 0.03)))
            leg = cartesian_path(ctx, hand, jn, path[-1], s, e, n=n, use_waist=waist, turn_tol=LEVEL_TILT)
            if leg is None:
                path = None
                break
            path += leg[1:]
        if path is not None and len(path) > 1 and check_segments(valid, path):
            return path
    return None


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
    other = other_hand(hand)
    both = names + arm_joints(other)
    q_other = ctx.joint_positions(arm_joints(other))
    start = tuple(q_up) + tuple(q_other)
    valid = rec.watch(ctx.validity(both, held=[held], hands_touching=[hand, other]))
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
            res = plan_path(ctx, rec, both, valid, start, [goal])
            if res.ok:
                steps.append(timed(ctx, both, res.path, slow=ARM_SPEED))
                steps.append(Step("handover", hand=f"{hand},{other}"))  # the person takes it; both hands open
                return rec.done(steps, goal=tuple(float(v) for v in p), joints=both, second_hand=tuple(float(v) for v in p2),
                                person=msg.goal_object)
            reason = res.reason or NO_PATH
    return rec.fail(reason, subject=held, hand=hand)



# --- MoveArm ------------------------------------------------------------------------------------------
def move_arm(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Move the hand (and what it holds) to the goal pose, or back to its home posture if none."""
    rec = Recorder("MoveArm", opts)
    hand = msg.hand or "left_hand"
    names = arm_joints(hand)
    held = [msg.held_object] if msg.held_object else []
    valid = rec.watch(ctx.validity(names, held=held))
    start = ctx.joint_positions(names)
    if msg.goal_position is None:
        goal = ctx.home(names)
        res = plan_path(ctx, rec, names, valid, start, [goal])
        if not res.ok:
            return rec.fail(res.reason, hand=hand)
        return rec.done([timed(ctx, names, res.path, slow=ARM_SPEED)])
    tq = ctx.tool_pose(hand)[1]
    got = reach_goal(ctx, rec, hand, [(matrix_from_quat(tq), np.asarray(msg.goal_position.xyz))], valid, names, start)
    if isinstance(got, str):
        return rec.fail(got, hand=hand)
    return rec.done([timed(ctx, names, got[1], slow=ARM_SPEED)])
