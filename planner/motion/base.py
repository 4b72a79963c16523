"""MoveBase: the omnidirectional base planned with RRT* in SE(2) over the 2D map of footprints."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from stamp.planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_z
from stamp.planner.motion.message import BehaviorMessage, free_handle
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.context import Ctx
from stamp.planner.motion.lookahead import (FEASIBLE, MOVABLE_IN_WAY, WAIST_BLIND, arm_actions, feasible_for_all, home_yaw_towards, stow_end,
                                      target_point)
from stamp.planner.motion.stand import AVOID_M, MAX_LOOK, stance_pool, stand_validity
from stamp.planner.motion.floor import BASE_CLEARANCE, base_validity, footprints, in_base_frame, path_free, rect_hits_box, yaw_in_limits
from stamp.planner.motion.transfer import LEVEL_TILT
from stamp.planner.motion.results import GOAL_COLLISION, NO_PATH, NO_STANCE, NO_WAY, MotionResult, Recorder, Step
from stamp.planner.motion.skills import arm_joints, cartesian_path, check_segments, lift_path, plan_path, riders, supports_of, timed
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, TOOL_LINKS, WAIST_JOINTS

CARRY_LIFT = 0.05  # a held object leaves its support by this much before the base drives
QUICK_BASE_S = 0.15  # s: the RRT-Connect try of a base path
# A floor-map check is a few box tests (tens of microseconds, against a few hundred for an arm's
# collision query), so a base query's budget in checks is its own: enough for RRT* to find the way
# round an open door's leaf, about a second at most.
QUICK_BASE_CHECKS = 4000
BASE_CHECKS = 25000
GOOD_BASE = 1.25  # RRT* stops at a path this much longer than the straight line (+20 cm)
RIDER_TILT = math.radians(6.0)  # a carried tray tilts no more than this while something stands on it
DRAW_TILT = LEVEL_TILT / 2  # ... and turns no more than this as it is lifted and drawn in (the handover's level way starts there)
STOWED = 0.15  # rad: an arm this near its home posture is left as it is
MAX_FALLBACK = 3  # stances where only a movable thing is in the way, tried in turn (a narrow way to one)


def _carry_in(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, held: str, raised: bool = False) -> list[Step] | None:
    """Lift what the hand holds off its support and draw it in towards the shoulder, so that it
    leaves a shelf or a cabinet before the base drives (it would be dragged along otherwise)."""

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


def _stow_arms(ctx: Ctx, rec: Recorder, msg: BehaviorMessage) -> list[Step] | None:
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
            carry = _carry_in(ctx, rec, msg, hand, held, raised=hand in raised)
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
    level as the waist turns them (:func:`_level_with_waist`)."""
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
            res = plan_path(ctx, rec, names, valid, back[-1], [goal])
            if not res.ok:
                continue
            if level:
                whole = _level_with_waist(ctx, names, [*back, *res.path[1:]], level)
                if whole is None:
                    continue
                return [timed(ctx, whole[0], whole[1], slow=0.5)]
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


FOLLOW_RAD = 0.05  # the waist and the free arm move at most this much between two waypoints the loads' arms follow


def _level_with_waist(ctx: Ctx, names: Sequence[str], path: Sequence[Sequence[float]],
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


def _carried_rects(ctx: Ctx, msg: BehaviorMessage, stow: Sequence[Step]) -> list[tuple]:
    """What the hands carry, where it is once the arms are stowed: its name, a base-frame rectangle
    (centre x, y, half sizes x, y) and its height range (z0, z1) in the world."""

    end: dict[str, float] = {}
    for st in stow:  # the joints as the stow steps leave them
        if st.trajectory is not None:
            end.update(zip(st.trajectory.joint_names, st.trajectory.positions[-1]))
    bx, by, byaw = ctx.joint_positions(BASE_JOINTS)
    c, s = math.cos(byaw), math.sin(byaw)
    objs = {o.name: o for o in msg.dynamic_objects}
    out = []
    for hand in TOOL_LINKS:
        held = ctx.held_by(hand)
        if not held or held not in objs:
            continue
        t0 = ctx.tool_pose(hand)
        t1 = ctx.tool_pose_at(hand, tuple(end), tuple(end.values())) if end else t0
        m0, m1 = matrix_from_quat(t0[1]), matrix_from_quat(t1[1])
        for name in (held, *riders(msg, held)):
            lo, hi = objs[name].box
            pts = []
            for corner in ((x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])):
                w = m1 @ (m0.T @ (np.asarray(corner) - np.asarray(t0[0]))) + np.asarray(t1[0])
                dx, dy = w[0] - bx, w[1] - by
                pts.append((dx * c + dy * s, -dx * s + dy * c, w[2]))
            xs, ys, zs = zip(*pts)
            out.append((name, (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, (max(xs) - min(xs)) / 2,
                        (max(ys) - min(ys)) / 2, min(zs), max(zs)))
    return out


def _carry_clear(valid: Callable[[Sequence[float]], bool], rects: Sequence[tuple], msg: BehaviorMessage,
                 clearance: float = BASE_CLEARANCE) -> Callable[[Sequence[float]], bool]:
    """``valid`` and what the hands carry (rigid with the base as it drives) meets nothing standing at its height."""
    if not rects:
        return valid
    carried = {r[0] for r in rects}
    # a person holding a hand out for it: what is carried goes to that hand, over the person's bounds
    # (the held-out arm); the base's own map keeps it off the body
    target = [msg.target_object] if msg.target_object and msg.goal_name != "person_hand" else []
    others = [o for o in (*msg.static_objects, *msg.dynamic_objects, *target) if o.name not in carried]
    checks = []
    for _, ox, oy, hx, hy, z0, z1 in rects:
        near = [(o.box[0][0], o.box[0][1], o.box[1][0], o.box[1][1]) for o in others
                if o.box[0][2] < z1 and o.box[1][2] > z0 + 0.005]  # at its height (not the support it just left)
        checks.append((ox, oy, hx + clearance, hy + clearance, near))

    def ok(q: Sequence[float]) -> bool:
        if not valid(q):
            return False
        c, s = math.cos(q[2]), math.sin(q[2])
        for ox, oy, hx, hy, near in checks:
            cx, cy = q[0] + ox * c - oy * s, q[1] + ox * s + oy * c
            if any(rect_hits_box(cx, cy, q[2], hx, hy, b) for b in near):
                return False
        return True

    return ok


def _offer_point(ctx: Ctx, msg: BehaviorMessage, stow: Sequence[Step]) -> tuple[float, float] | None:
    """Base-frame (x, y), once the arms are stowed, of the handle a person will take of what a hand
    holds by another handle (a tray); None when nothing is held that way."""

    objs = {o.name: o for o in msg.dynamic_objects}
    for hand in TOOL_LINKS:
        held = ctx.held_by(hand)
        if held not in objs:
            continue
        t0 = ctx.tool_pose(hand)
        free = free_handle(objs[held], t0[0])
        if free is None:
            continue
        end: dict[str, float] = {}
        for st in stow:
            if st.trajectory is not None:
                end.update(zip(st.trajectory.joint_names, st.trajectory.positions[-1]))
        t1 = ctx.tool_pose_at(hand, tuple(end), tuple(end.values())) if end else t0
        w = matrix_from_quat(t1[1]) @ (matrix_from_quat(t0[1]).T @ (free - np.asarray(t0[0]))) + np.asarray(t1[0])
        bx, by, yaw = ctx.joint_positions(BASE_JOINTS)
        dx, dy = w[0] - bx, w[1] - by
        return (dx * math.cos(yaw) + dy * math.sin(yaw), -dx * math.sin(yaw) + dy * math.cos(yaw))
    return None


def _escape(start: Sequence[float], valid: Callable[[Sequence[float]], bool],
            floor: Callable[[Sequence[float]], bool]) -> tuple[float, float, float] | None:
    """A pose a short straight step from ``start`` (back first, then sideways) that ``valid`` accepts,
    the step itself free on the floor map ``floor``: out of the sweep of a door the robot just opened."""
    x, y, yaw = start[0], start[1], start[2]
    for d in (0.05, 0.1, 0.15, 0.2, 0.3):
        for turn in (math.pi, 0.75 * math.pi, -0.75 * math.pi, 0.5 * math.pi, -0.5 * math.pi):
            q = (x + d * math.cos(yaw + turn), y + d * math.sin(yaw + turn), yaw)
            if valid(q) and path_free(floor, [tuple(start), q]):
                return q
    return None


def _held_name(ctx: Ctx) -> str | None:
    """What a robot hand holds (the first hand that holds something)."""

    return next((ctx.held_by(h) for h in TOOL_LINKS if ctx.held_by(h)), None)


def _held_off_centre(ctx: Ctx, msg: BehaviorMessage) -> float:
    """How far from the hand the frame of what it holds lies (a tray held by its handle: its middle is offered)."""

    objs = {o.name: o for o in msg.dynamic_objects}
    out = 0.0
    for hand in TOOL_LINKS:
        held = ctx.held_by(hand)
        if held in objs:
            t = ctx.tool_pose(hand)[0]
            out = max(out, math.hypot(t[0] - objs[held].pose.xyz[0], t[1] - objs[held].pose.xyz[1]))
    return out


def _base_path(rec: Recorder, bounds: tuple[float, float, float, float], valid: Callable[[Sequence[float]], bool],
               start: Sequence[float], goal: Sequence[float], opts: PlanOptions, seed: int):
    """A base path to ``goal``: a quick RRT-Connect first (shortcut-simplified), else RRT* with the whole
    budget (a narrow way round a door); a goal with no way there costs little either way."""
    from stamp.planner.motion.ompl_backend import plan_se2

    straight = math.dist(start[:2], goal[:2])
    quick = rec.add(plan_se2(bounds, valid, start, goal, replace(opts, planner="rrtconnect", time_limit=QUICK_BASE_S,
                                                                 max_checks=QUICK_BASE_CHECKS, seed=seed * 101 + len(rec.queries))))
    if quick.ok or opts.planner != "rrtstar":
        return quick  # shortcut-simplified: on a floor map with a few boxes it is near the shortest
    return rec.add(plan_se2(bounds, valid, start, goal, replace(opts, seed=seed * 101 + len(rec.queries), max_checks=BASE_CHECKS,
                                                                cost_threshold=GOOD_BASE * straight + 0.2)))


def _length(path: Sequence[Sequence[float]]) -> float:
    return sum(math.dist(a[:2], b[:2]) for a, b in zip(path, path[1:]))


def move_base(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """RRT* in SE(2) over the 2D map to a pose in front of the target, arriving along its approach line."""

    rec = Recorder("MoveBase", opts)
    stow = _stow_arms(ctx, rec, msg)
    if stow is None:
        return rec.fail("cannot lift the held object or bring the free arm home before driving", "blocked")
    boxes, leaves = footprints(msg)
    valid = base_validity(boxes, tall=leaves)
    start = ctx.joint_positions(BASE_JOINTS)
    escape: list[tuple[float, float, float]] = []
    if not valid(start):  # started touching: plan with no clearance rather than refuse to move
        valid = base_validity(boxes, 0.0, leaves)
        if not valid(start):  # next to the door it just opened: step back clear of its leaf first
            out = _escape(start, valid, base_validity(boxes, 0.0))
            if out is not None:
                escape, start = [start], out
            else:
                valid = base_validity(boxes, 0.0)
    rects = _carried_rects(ctx, msg, stow)
    carrying = _carry_clear(valid, rects, msg)
    if carrying(start):  # a carried tray reaches out in front: it must not meet a person or a shelf either
        valid = carrying
    carry = (lambda v: _carry_clear(v, rects, msg)) if valid is carrying else None
    goal_valid, offer_valid = stand_validity(msg, boxes, leaves, valid, carry, _held_off_centre(ctx, msg))
    serve = [] if baseline else arm_actions(msg)  # every arm action before the next base move
    nxt = serve[0] if serve else None
    point = target_point(nxt) if nxt is not None else None
    arms = stow_end(stow)
    # the natural stances first, then stances drawn round where the next arm action works
    sh = in_base_frame(ctx, ctx.shoulder(nxt.hand or "right_hand")) if nxt is not None else (0.0, 0.0)
    goals = stance_pool(msg, goal_valid, offer_valid, point, home_yaw_towards(start, point) if point is not None else 0.0, sh,
                        opts.seed, _offer_point(ctx, msg, stow), baseline, MAX_LOOK if serve else None)
    here = (float(start[0]), float(start[1]), float(start[2]))
    if serve and here not in goals and valid(here) and not any(math.hypot(here[0] - x, here[1] - y) < AVOID_M
                                                               for x, y in msg.avoid_stances):
        stay = [here]  # last of all: where the base stands, if the next arm action can be done from there
    else:
        stay = []
    if not goals and point is None:
        return rec.fail(GOAL_COLLISION if msg.target_object else "no goal position", NO_STANCE,
                        msg.target_object.name if msg.target_object else "")
    xs = [b[0] for b in boxes] + [b[2] for b in boxes] + [start[0], *(g[0] for g in goals)]
    ys = [b[1] for b in boxes] + [b[3] for b in boxes] + [start[1], *(g[1] for g in goals)]
    if point is not None:
        xs += [point[0] - 1.0, point[0] + 1.0]
        ys += [point[1] - 1.0, point[1] + 1.0]
    bounds = (min(xs) - 1.0, min(ys) - 1.0, max(xs) + 1.0, max(ys) + 1.0)
    base_opts = replace(opts, planner="rrtstar" if opts.planner == "rrtconnect" else opts.planner, simplify="shortcut")
    reason, kind = NO_PATH, NO_WAY
    # stances the arm alone serves first, then ones the waist must help at, then (last) ones where only a
    # movable thing stands in the next action's way (the plan will learn of it there); checked lazily
    pool = goals
    fallback: list[tuple[float, float, float]] = []
    tried: set[tuple[float, float, float]] = set()
    verdicts: dict[tuple[Any, ...], str] = {}

    def serving() -> Iterator[tuple[float, float, float]]:
        nonlocal reason, kind
        if not serve:
            yield from pool
            return
        order = [*((w, g) for w in (False, True) for g in pool), *((w, g) for g in stay for w in (False, True))]

        def arms_at(g: tuple[float, float, float]) -> dict[str, float]:  # staying, the arms need not stow: as they are
            return arms if g != here else dict(zip(arms, ctx.joint_positions(tuple(arms))))

        for waist, g in order:
            if g in tried:
                continue
            key = (g, waist if not all(m.behavior in WAIST_BLIND for m in serve) else None)
            if key not in verdicts:
                verdicts[key] = feasible_for_all(ctx, rec, g, serve, arms_at(g), msg.person_reach, waist)
            elif waist:
                continue  # the same verdict as without the waist: said already
            verdict = verdicts[key]
            if verdict == FEASIBLE:
                yield g
                continue
            rec.reject(f"{nxt.action} {verdict} from there{'' if waist else ' (arm alone)'}")  # type: ignore[union-attr]
            if verdict == MOVABLE_IN_WAY and g not in fallback:
                fallback.append(g)
        reason, kind = f"no stance from which {nxt.action} is feasible", NO_STANCE  # type: ignore[union-attr]
        yield from fallback[:MAX_FALLBACK]
        if len(serve) < 2:
            return
        # no stance serves every arm action before the next base move (the juice set aside from where the
        # milk behind it is out of reach): one that serves the first; what follows is then found
        # unreachable from there, and the next plan drives again for it
        for waist, g in order:
            if g not in tried and feasible_for_all(ctx, rec, g, serve[:1], arms_at(g), msg.person_reach, waist) == FEASIBLE:
                rec.reject(f"{nxt.action} feasible from there, not what follows it")  # type: ignore[union-attr]
                yield g

    for g in serving():
        if g in tried:
            continue
        tried.add(g)
        rec.candidates += 1
        if g == here:  # the next arm action can be done from here: no drive, no stow
            return rec.done([], goal=g)
        pre = (g[0] - 0.25 * math.cos(g[2]), g[1] - 0.25 * math.sin(g[2]), g[2])  # back off along the heading
        last = [pre, g]
        if not valid(pre):
            last = [g]
        res = _base_path(rec, bounds, valid, start, last[0], base_opts, opts.seed)
        if not res.ok:
            reason = res.reason
            continue
        path = escape + list(res.path)
        if len(last) == 2:
            yaw = path[-1][2]
            path.append((g[0], g[1], yaw))
        path = yaw_in_limits(path)
        if not path_free(valid, path[len(escape):]):
            reason = GOAL_COLLISION
            continue
        steps = [*stow, timed(ctx, BASE_JOINTS, path, slow=0.8, acc_factor=1.0)]
        return rec.done(steps, goal=g)
    subject = (nxt.target_object.name if nxt is not None and nxt.target_object is not None
               else msg.target_object.name if msg.target_object is not None else "")
    return rec.fail(reason, kind, subject, nxt.hand or "" if nxt is not None else "", stance=tuple(start))  # type: ignore[arg-type]

