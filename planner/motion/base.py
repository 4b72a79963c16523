"""MoveBase: the omnidirectional base planned with RRT* in SE(2) over the 2D map of footprints."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

from planner.motion.geometry import wrap_angle, yaw_of
from planner.motion.message import BehaviorMessage
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import (GOAL_COLLISION, NO_PATH, Ctx, MotionResult, Recorder,
                                      timed)
from planner.motion.arm import _centre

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


