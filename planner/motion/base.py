"""MoveBase: the omnidirectional base planned with RRT* in SE(2) over the 2D map of footprints."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from stamp.planner.motion.geometry import matrix_from_quat
from stamp.planner.motion.message import BehaviorMessage, free_handle
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.context import Ctx
from stamp.planner.motion.lookahead import (FEASIBLE, MOVABLE_IN_WAY, WAIST_BLIND, arm_actions, feasible_for_all, home_yaw_towards, stow_end,
                                      target_point)
from stamp.planner.motion.stand import AVOID_M, MAX_LOOK, stance_pool, stand_validity
from stamp.planner.motion.floor import BASE_CLEARANCE, base_validity, footprints, in_base_frame, path_free, rect_hits_box, yaw_in_limits
from stamp.planner.motion.carry import stow_arms
from stamp.planner.motion.results import GOAL_COLLISION, NO_PATH, NO_STANCE, NO_WAY, MotionResult, Recorder, Step
from stamp.planner.motion.skills import riders, timed
from stamp.sim.types import BASE_JOINTS, TOOL_LINKS

QUICK_BASE_S = 0.15  # s: the RRT-Connect try of a base path
# A floor-map check is a few box tests (tens of microseconds, against a few hundred for an arm's
# collision query), so a base query's budget in checks is its own: enough for RRT* to find the way
# round an open door's leaf, about a second at most.
QUICK_BASE_CHECKS = 4000
BASE_CHECKS = 25000
GOOD_BASE = 1.25  # RRT* stops at a path this much longer than the straight line (+20 cm)
MAX_FALLBACK = 3  # stances where only a movable thing is in the way, tried in turn (a narrow way to one)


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
    stow = stow_arms(ctx, rec, msg)
    if stow is None:
        return rec.fail("cannot lift the held object or bring the free arm home before driving", "blocked")
    boxes, tall = footprints(msg)
    valid = base_validity(boxes, tall=tall)
    start = ctx.joint_positions(BASE_JOINTS)
    escape: list[tuple[float, float, float]] = []
    if not valid(start):  # started touching: plan with no clearance rather than refuse to move
        valid = base_validity(boxes, 0.0, tall)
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
    goal_valid, offer_valid = stand_validity(msg, boxes, tall, valid, carry, _held_off_centre(ctx, msg))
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

