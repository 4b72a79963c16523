"""Before the base drives: empty arms go home and what the hands carry is lifted off its support and
drawn in (the stow of :func:`stamp.planner.motion.base.move_base`); a load something rides on (the milk
on a tray) stays level on the way, the waist's moves included."""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_z
from stamp.planner.motion.lookahead import stow_end
from stamp.planner.motion.message import BehaviorMessage
from stamp.planner.motion.results import Recorder, Step
from stamp.planner.motion.skills import arm_joints, cartesian_path, check_segments, lift_path, plan_path, riders, supports_of, timed
from stamp.planner.motion.transfer import LEVEL_TILT
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, WAIST_JOINTS

CARRY_LIFT = 0.05  # a held object leaves its support by this much before the base drives
RIDER_TILT = math.radians(6.0)  # a carried tray tilts no more than this while something stands on it
DRAW_TILT = LEVEL_TILT / 2  # ... and turns no more than this as it is lifted and drawn in (the handover's level way starts there)
STOWED = 0.15  # rad: an arm this near its home posture is left as it is


def carry_in(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, held: str, raised: bool = False) -> list[Step] | None:
    """Lift what the hand holds off its support and draw it in towards the shoulder, so that it
    leaves a shelf or a cabinet before the base drives (it would be dragged along otherwise);
    ``raised``: it is off its support already and is only drawn in."""

    names = arm_joints(hand)
    q0 = ctx.joint_positions(names)
    on = riders(msg, held)
    with ctx.assume(names, q0, {o: hand for o in [held, *on]}):
        return _carry_in_held(ctx, rec, msg, hand, [held, *on], raised)


def _carry_in_held(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, carried: list[str],
                   raised: bool = False) -> list[Step] | None:

    names = arm_joints(hand)
    orn = ctx.tool_pose(hand)[1]
    level = RIDER_TILT if len(carried) > 1 else None  # what rides on a tray stays on while the tray stays level
    got = ([], ctx.joint_positions(WAIST_JOINTS), [ctx.joint_positions(names)], ctx.tool_pose(hand)[0]) if raised else \
        _carry_lift(ctx, rec, msg, hand, carried, level)  # (``raised``: off its support already)
    if got is None:
        return None
    steps, w0, lifted, up = got
    both = tuple(WAIST_JOINTS) + names
    # then the waist upright and the object drawn in, held in front of the shoulder
    start = tuple(w0) + tuple(lifted[-1])
    w_home = ctx.home(WAIST_JOINTS)
    yaw = ctx.joint_positions(BASE_JOINTS)[2]
    fwd = np.array([math.cos(yaw), math.sin(yaw)])
    valid = ctx.validity(both, held=carried, max_tilt=level)
    if level is not None:  # a loaded tray: straight, level moves only (a joint path would tip it on the way)
        drawn = _draw_in_level(ctx, hand, names, lifted[-1], up, orn, fwd, valid)
        if drawn is not None:
            steps.append(timed(ctx, names, drawn, slow=0.3))
        return steps
    goal = _carry_pose(ctx, hand, names, w_home, lifted[-1], up, orn, fwd, valid)
    if goal is None:
        return steps  # lifted, at least: nothing drags
    # out of a cabinet the free path is narrow: draw the object straight back towards the shoulder first
    p_up = np.asarray(up)
    for back in (0.2, 0.15, 0.1):
        end = (p_up[0] - fwd[0] * back, p_up[1] - fwd[1] * back, p_up[2])
        drawn = cartesian_path(ctx, hand, both, start, (up, orn), (end, orn), n=6, use_waist=True)
        if drawn is not None and check_segments(valid, drawn):
            steps.append(timed(ctx, both, drawn, slow=0.4))
            return steps
    res = plan_path(ctx, rec, both, valid, start, [tuple(w_home) + tuple(goal)])
    if res.ok:
        steps.append(timed(ctx, both, res.path, slow=0.4))
    return steps


def _carry_lift(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, carried: list[str],
                level: float | None) -> tuple[list[Step], tuple[float, ...], list[tuple[float, ...]], tuple[float, ...]] | None:
    """The lift before a drive: its steps, the waist and the arm's waypoints after it, and where the tool
    ends; None if the load cannot be lifted. What rides on the held object lifts with it; only the held
    one is checked, and its support may touch it. Straight up by the arm alone; an arm
    stretched deep into a cabinet with the waist's help (not under a loaded tray, kept level by the arm
    alone); else the grasp's own lift: off the support first, then clear of everything, up and away from
    a neighbour it stands against (the juice set down beside the milk) -- an object carried in the air
    already (the drive before lifted it) stands on nothing, and that lift only adds clearance."""
    held = carried[0]
    obj = next(o for o in msg.dynamic_objects if o.name == held)
    names = arm_joints(hand)
    q0 = ctx.joint_positions(names)
    w0 = ctx.joint_positions(WAIST_JOINTS)
    p0, orn = ctx.tool_pose(hand)
    up = (p0[0], p0[1], p0[2] + CARRY_LIFT)
    valid = ctx.validity(names, held=[held], ignore=supports_of(msg, obj) + carried[1:])
    # (a loaded tray kept level on the way up: IK's usual 10 degrees would tip what stands on it)
    lifted = cartesian_path(ctx, hand, names, q0, (p0, orn), (up, orn), n=3, turn_tol=DRAW_TILT if level is not None else None)
    if lifted is not None and check_segments(valid, lifted):
        return [timed(ctx, names, lifted, slow=0.25)], w0, lifted, up
    if level is None:
        both = tuple(WAIST_JOINTS) + names
        waisted = cartesian_path(ctx, hand, both, w0 + q0, (p0, orn), (up, orn), n=3, use_waist=True)
        if waisted is not None and check_segments(ctx.validity(both, held=[held], ignore=supports_of(msg, obj)), waisted):
            return ([timed(ctx, both, waisted, slow=0.25)], tuple(waisted[-1][:len(WAIST_JOINTS)]),
                    [tuple(q[len(WAIST_JOINTS):]) for q in waisted], up)
    lifted = lift_path(ctx, rec, msg, hand, names, held, height=CARRY_LIFT, riding=carried[1:])
    if lifted is None:
        return None
    end = tuple(float(v) for v in ctx.tool_pose_at(hand, names, lifted[-1])[0])
    return ([timed(ctx, names, lifted, slow=0.25)] if len(lifted) > 1 else []), w0, lifted, end


def _carry_pose(ctx: Ctx, hand: str, names: tuple[str, ...], w_home: Sequence[float], seed: Sequence[float], up: Sequence[float],
                orn: Sequence[float], fwd: np.ndarray, valid: Callable[[Sequence[float]], bool]) -> tuple[float, ...] | None:
    """Arm joints that hold the object as it is carried (held as now, in front of the shoulder with the
    waist upright), free of what stands near (a person beside the table): the nearest of a few reaches,
    heights and sideways offsets that is free, or the first one with an IK solution if none is."""
    first = None
    with ctx.assume(WAIST_JOINTS, w_home, {}):
        sh = np.asarray(ctx.shoulder(hand))
        side = np.array([-fwd[1], fwd[0]])
        out = 1.0 if float(np.dot(sh[:2] - np.asarray(ctx.joint_positions(BASE_JOINTS)[:2]), side)) > 0 else -1.0
        for lat in (0.0, 0.08 * out, 0.16 * out):
            for reach in (0.34, 0.4, 0.28):
                for dz in (0.0, 0.08):
                    p = (sh[0] + fwd[0] * reach + side[0] * lat, sh[1] + fwd[1] * reach + side[1] * lat, up[2] + dz)
                    q = ctx.ik(hand, p, orn, seeds=[seed])
                    if q is None:
                        continue
                    if valid(tuple(w_home) + tuple(q)):
                        return q
                    first = first or q
    return first


def _draw_in_level(ctx: Ctx, hand: str, names: tuple[str, ...], q: tuple[float, ...], up: Sequence[float], orn: Sequence[float],
                   fwd: np.ndarray, valid: Callable[[Sequence[float]], bool]) -> list[tuple[float, ...]] | None:
    """The held object moved straight, orientation kept, to in front of the shoulder (or part way there)."""

    sh = np.asarray(ctx.shoulder(hand))
    for reach in (0.34, 0.4, 0.28):
        end = (sh[0] + fwd[0] * reach, sh[1] + fwd[1] * reach, up[2])
        path = cartesian_path(ctx, hand, names, q, (up, orn), (end, orn), n=8, turn_tol=DRAW_TILT)
        if path is None:
            continue
        full = [tuple(ctx.joint_positions(WAIST_JOINTS)) + tuple(p) for p in path]
        if check_segments(valid, full):
            return path
    return None


def stow_arms(ctx: Ctx, rec: Recorder, msg: BehaviorMessage) -> list[Step] | None:
    """Empty arms left out (on a door handle just let go, beside what they put down) back off and go
    home before the base drives; the arms that carry something draw it in (planned with the empty arms
    out of its way). An empty arm whose home the carried load occupies (the hand that set the milk on
    the tray the other hand holds) backs off first and goes home once the load is drawn in.

    The waist carries both arms: where an empty arm needs it on its way home while the other hand holds
    a load that something rides on, that load is lifted off its support first and kept level, moving
    with the body, as the waist turns (a waist straightened under a tray taken with the waist bent would
    tip what stands on it)."""

    steps: list[Step] = []
    later: list[str] = []
    raised: set[str] = set()  # hands whose loads are lifted already
    carrying = [(h, held) for h in ARM_JOINTS if (held := ctx.held_by(h)) and any(o.name == held and not o.static for o in msg.dynamic_objects)]
    level = [(h, [held, *on]) for h, held in carrying if (on := riders(msg, held))]  # loads kept level
    for hand in ARM_JOINTS:
        if ctx.held_by(hand):
            continue  # it carries its load in below, or a door handle stays held
        if max(abs(a - b) for a, b in zip(ctx.joint_positions(arm_joints(hand)), ctx.home(arm_joints(hand)))) < STOWED:
            continue
        home_steps = _free_arm_home(ctx, rec, hand, waist=not level)
        if home_steps is None and level and not raised:
            home_steps = _home_beside_level_loads(ctx, rec, msg, hand, level)
            raised |= {h for h, _ in level} if home_steps is not None else set()
        if home_steps is None and any(ctx.held_by(h) for h in ARM_JOINTS):  # a load the other arm holds may stand there
            home_steps = _free_arm_home(ctx, rec, hand, home=False)  # out of the way for now
            later.append(hand)
        if home_steps is None:
            return None
        steps += home_steps
    if not carrying:
        return steps
    end = stow_end(steps)
    with ctx.assume(tuple(end), tuple(end.values()), {}):
        for hand, held in carrying:
            carry = carry_in(ctx, rec, msg, hand, held, raised=hand in raised)
            if carry is None:
                return None
            steps += carry
        end = stow_end(steps)
        with ctx.assume(tuple(end), tuple(end.values()), {}):
            for hand in later:
                names = arm_joints(hand)
                res = plan_path(ctx, rec, names, ctx.validity(names), ctx.joint_positions(names), [ctx.home(names)])
                if not res.ok:
                    return None
                steps.append(timed(ctx, names, res.path, slow=0.6))
    return steps


def _free_arm_home(ctx: Ctx, rec: Recorder, hand: str, home: bool = True, waist: bool = True,
                   level: Sequence[tuple[str, list[str]]] = ()) -> list[Step] | None:
    """An empty arm backs off what it let go and goes home (``home`` False: only backs off to where it
    is free; ``waist`` False: with the arm alone), or None. With ``level`` (a hand and the load it holds,
    what rides on it included) the arm goes home with the waist only, those arms keeping their loads
    level as the waist turns them (:func:`level_with_waist`); where they cannot follow the waist all the
    way home, it is straightened only part of the way (:data:`WAIST_PARTS`), the free arm at its home."""
    pose = ctx.tool_pose(hand)
    axis = matrix_from_quat(pose[1])[:, 2]
    # out of the handle it let go: back along the approach axis (or level, or up), then home; an arm
    # wound near a joint limit by a door's arc may need the waist for the first straight centimetres
    moves = [axis * -0.10, axis * -0.15, np.array([-axis[0], -axis[1], 0.0]) * 0.1, np.array([0.0, 0.0, 0.06]), axis * -0.05, None]
    for use_waist in ((True,) if level else (False, True) if waist else (False,)):
        names = arm_joints(hand, use_waist)
        q, goal = ctx.joint_positions(names), ctx.home(names)
        valid = ctx.validity(names)
        for dv in moves:
            back = [q] if dv is None else cartesian_path(ctx, hand, names, q, pose, (tuple(np.asarray(pose[0]) + dv), pose[1]),
                                                         n=4, use_waist=use_waist)
            if back is None:
                continue
            with valid.preserved():
                if not valid(back[-1]):
                    continue
            if not home:
                if dv is None or use_waist:
                    continue  # it must move off, with the arm alone (the carried load's arm plans with the waist)
                return [timed(ctx, names, back, slow=0.5)]
            if level:  # the waist straightened all the way, or (its loads' arms cannot follow so far) part of the way
                nw = len(WAIST_JOINTS)
                for part in (1.0, *WAIST_PARTS):
                    bent = tuple(a + (b - a) * part for a, b in zip(q[:nw], goal[:nw])) + tuple(goal[nw:])
                    res = plan_path(ctx, rec, names, valid, back[-1], [bent])
                    whole = level_with_waist(ctx, names, [*back, *res.path[1:]], level) if res.ok else None
                    if whole is not None:
                        return [timed(ctx, whole[0], whole[1], slow=0.5)]
                continue
            res = plan_path(ctx, rec, names, valid, back[-1], [goal])
            if not res.ok:
                continue
            return [timed(ctx, names, back, slow=0.5), timed(ctx, names, res.path, slow=0.6)]
    return None


def _home_beside_level_loads(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str,
                             level: Sequence[tuple[str, list[str]]]) -> list[Step] | None:
    """An empty arm that needs the waist on its way home beside loads kept level: it backs off with the
    arm alone, the loads are lifted off their supports, then it goes home with the waist while their arms
    keep them level; the steps, or None."""
    steps = _free_arm_home(ctx, rec, hand, home=False)
    if steps is None:
        return None
    end = stow_end(steps)
    with ctx.assume(tuple(end), tuple(end.values()), {}):
        for h, carried in level:
            with ctx.assume(arm_joints(h), ctx.joint_positions(arm_joints(h)), {o: h for o in carried}):
                got = _carry_lift(ctx, rec, msg, h, carried, RIDER_TILT)
            if got is None:
                return None
            steps += got[0]
        end = stow_end(steps)
        with ctx.assume(tuple(end), tuple(end.values()), {}):
            home = _free_arm_home(ctx, rec, hand, level=level)
    return None if home is None else steps + home


WAIST_PARTS = (0.75, 0.5)  # how far a waist bent by a grasp is straightened where its level loads' arms cannot follow it home
FOLLOW_RAD = 0.05  # the waist and the free arm move at most this much between two waypoints the loads' arms follow


def level_with_waist(ctx: Ctx, names: Sequence[str], path: Sequence[Sequence[float]],
                     level: Sequence[tuple[str, list[str]]]) -> tuple[tuple[str, ...], list[tuple[float, ...]]] | None:
    """``path`` over ``names`` (the waist first) with the arms that hold ``level`` loads solved at each
    waypoint to carry them along with the body (where the waist would take them) but level, turned only
    about the vertical (within the draw-in's tilt bound): the joints and waypoints of the whole move,
    checked with the loads held; None where those arms cannot follow or the move meets something."""
    dense: list[tuple[float, ...]] = [tuple(path[0])]
    for a, b in zip(path, path[1:]):
        k = max(1, math.ceil(max(abs(x - y) for x, y in zip(a, b)) / FOLLOW_RAD))
        dense += [tuple(x + (y - x) * j / k for x, y in zip(a, b)) for j in range(1, k + 1)]
    holders = [(h, arm_joints(h), matrix_from_quat(ctx.tool_pose(h)[1])) for h, _ in level]
    carried = {o: h for h, objs in level for o in objs}
    seeds = {h: tuple(ctx.joint_positions(arm)) for h, arm, _ in holders}
    tracked: list[tuple[float, ...]] = []
    for q in dense:
        row = list(q)
        with ctx.assume(names, q, carried):
            for h, arm, r0 in holders:
                p, orn = ctx.tool_pose(h)  # where the waist takes the tool with the arm as it was
                turn = matrix_from_quat(orn) @ r0.T
                yaw = math.atan2(turn[1, 0], turn[0, 0])
                want = quat_from_matrix(rot_z(yaw) @ r0)
                qa = ctx.ik(h, p, want, seeds=[seeds[h]], quick=True, turn_tol=DRAW_TILT, pos_tol=0.01)
                if qa is None or max(abs(x - y) for x, y in zip(qa, seeds[h])) > 4 * FOLLOW_RAD:
                    return None
                seeds[h] = tuple(qa)
                row += qa
        tracked.append(tuple(row))
    joints = (*names, *(n for _, arm, _ in holders for n in arm))
    h0 = level[0][0]
    with ctx.assume(arm_joints(h0), ctx.joint_positions(arm_joints(h0)), carried):
        valid = ctx.validity(joints, held=list(carried), max_tilt=RIDER_TILT)
        if not check_segments(valid, tracked):
            return None
    return joints, tracked
