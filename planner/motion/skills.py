"""Planning steps the behaviors share: joint groups, OMPL queries, straight Cartesian moves, IK
solutions, lifts and retreats, timing, and what stands on what.

Every function takes the robot through the :class:`~stamp.planner.motion.context.Ctx` protocol (the
simulator's public planning interface) and records its work in a
:class:`~stamp.planner.motion.results.Recorder`.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import lerp, matrix_from_quat, matrix_of, quat_from_matrix, rpy_of, slerp
from stamp.planner.motion.message import BehaviorMessage, ObjectMsg, Pose6D
from stamp.planner.motion.ompl_backend import JointSpace, PathResult, plan_joints
from stamp.planner.motion.results import Recorder, Step
from stamp.planner.motion.timing import time_parameterize
from stamp.sim.types import ARM_JOINTS, WAIST_JOINTS

Config = tuple[float, ...]

PREGRASP_M = 0.10  # the final approach: a straight 10 cm along the tool axis
LIFT_M = 0.07  # a held object leaves its support by this much
TOUCH_M = 0.005  # boxes this near count as touching (a neighbour a lift would scrape)
LIFT_AWAY_M = 0.02  # ... which the lift then moves away from
ARM_SPEED = 0.6  # fraction of the joint velocity limits used for free motions
SLOW = 0.25  # ... and for contact motions (final approach, lift, tilt, door arc)
JUMP_RAD = 0.6  # a larger joint change between two waypoints of a straight move is a branch flip
SUPPORT_GAP_M = 0.03  # an object's bottom this near a box's top, over it, stands on it
DISTINCT_RAD = 0.35  # two IK solutions differ when some joint differs by more than this


def arm_joints(hand: str, waist: bool = False) -> tuple[str, ...]:
    """The joints that move ``hand``: its arm, after the waist when ``waist``."""
    return (WAIST_JOINTS if waist else ()) + ARM_JOINTS[hand]


def other_hand(hand: str) -> str:
    return "right_hand" if hand == "left_hand" else "left_hand"


def centre(o: ObjectMsg) -> np.ndarray:
    """The centre of an object's bounds (world)."""
    return (np.asarray(o.box[0]) + np.asarray(o.box[1])) / 2


def joint_space(ctx: Ctx, names: Sequence[str]) -> JointSpace:
    """The planning space of a joint group, with the robot's limits."""
    lo, hi = ctx.limits(names)
    return JointSpace(tuple(names), lo, hi)


def plan_path(ctx: Ctx, rec: Recorder, names: Sequence[str], valid: Any, start: Config, goals: Sequence[Config]) -> PathResult:
    """One OMPL query (seeded per behavior and query index), recorded."""
    seeded = replace(rec.opts, seed=rec.opts.seed * 101 + len(rec.queries))
    with valid.preserved():
        return rec.add(plan_joints(joint_space(ctx, names), valid, start, goals, seeded), valid)


def check_segments(valid: Any, path: Sequence[Config], step: float = 0.01) -> bool:
    """Every segment of ``path`` collision-free at joint spacing ``step`` (rad)."""
    with valid.preserved():
        for a, b in zip(path, path[1:]):
            n = max(1, int(math.ceil(math.dist(a, b) / step)))
            for k in range(1, n + 1):
                if not valid(lerp(a, b, k / n)):
                    return False
    return True


def cartesian_path(ctx: Ctx, hand: str, names: Sequence[str], q0: Config, pose0: tuple[Sequence[float], Sequence[float]],
                   pose1: tuple[Sequence[float], Sequence[float]], n: int = 6, use_waist: bool = False,
                   turn_tol: float | None = None) -> list[Config] | None:
    """Joint waypoints moving the tool on a straight line (and slerped orientation) pose0 -> pose1
    (``turn_tol``: each waypoint's turn within this of the line's, as :meth:`Ctx.ik` takes it)."""
    path = [tuple(q0)]
    for k in range(1, n + 1):
        t = k / n
        q = ctx.ik(hand, lerp(pose0[0], pose1[0], t), slerp(pose0[1], pose1[1], t), seeds=[path[-1]], use_waist=use_waist,
                   quick=True, turn_tol=turn_tol)
        if q is None or max(abs(a - b) for a, b in zip(q, path[-1])) > JUMP_RAD:  # a branch flip is no straight move
            return None
        path.append(tuple(q))
    return path


def pose_chain(ctx: Ctx, hand: str, q0: Config, tool_poses: Sequence[tuple[Sequence[float], Sequence[float]]],
               use_waist: bool = False) -> list[Config] | None:
    """IK through tool poses, each seeded by the last; None at the first gap or branch flip."""
    path = [tuple(q0)]
    for p, q in tool_poses:
        nxt = ctx.ik(hand, p, q, seeds=[path[-1]], use_waist=use_waist, quick=True)
        if nxt is None or max(abs(a - b) for a, b in zip(nxt, path[-1])) > JUMP_RAD:
            return None
        path.append(tuple(nxt))
    return path


def ik_solutions(ctx: Ctx, hand: str, pose: tuple[Sequence[float], Sequence[float]], seeds: Sequence[Sequence[float]] = (),
                 use_waist: bool = False, n: int = 2, pos_tol: float | None = None) -> Iterator[Config]:
    """Up to ``n`` distinct IK solutions of a tool pose: from the seeds and the current posture first
    (quick), then from spread postures; each differs from the ones before in some joint (``pos_tol``:
    how near the position, as :meth:`Ctx.ik` takes it)."""
    found: list[Config] = []
    for quick in (True, False):
        q = ctx.ik(hand, pose[0], pose[1], seeds=seeds, use_waist=use_waist, quick=quick, avoid=found, pos_tol=pos_tol)
        if q is None:
            if quick:
                continue
            return
        if all(max(abs(a - b) for a, b in zip(q, f)) > DISTINCT_RAD for f in found):
            found.append(tuple(q))
            yield tuple(q)
        if len(found) >= n:
            return


def timed(ctx: Ctx, names: Sequence[str], path: Sequence[Config], slow: float = 1.0, acc_factor: float = 2.0) -> Step:
    """A move step: the path timed under the joints' velocity limits (scaled by ``slow``)."""
    v = [max(1e-3, x * slow) for x in ctx.velocity(names)]
    return Step("move", time_parameterize(names, path, v, [acc_factor * x for x in v]))


def retreat(ctx: Ctx, hand: str, names: tuple[str, ...], q: Config, dist: float = PREGRASP_M) -> list[Config] | None:
    """Back the open hand out along its approach axis (and up a little) from configuration ``q``."""
    pose = ctx.tool_pose_at(hand, names, q)
    m = matrix_from_quat(pose[1])
    back = (tuple(np.asarray(pose[0]) - m[:, 2] * dist + np.array([0, 0, 0.03])), pose[1])
    return cartesian_path(ctx, hand, names, q, pose, back, n=4, use_waist=len(names) > 6)


def supports_of(msg: BehaviorMessage, obj: ObjectMsg) -> list[str]:
    """Objects ``obj`` rests on: their box top near its bottom, overlapping it in xy, or a support
    surface of theirs under it (a shelf inside a cabinet)."""
    return [name for name, _ in support_surfaces(msg, obj)]


def support_surfaces(msg: BehaviorMessage, obj: ObjectMsg) -> list[tuple[str, float]]:
    """What ``obj`` rests on and the height of the surface it rests on there."""
    out = []
    for o in (*msg.static_objects, *msg.dynamic_objects, *((msg.destination,) if msg.destination else ())):
        if o.name == obj.name:
            continue
        overlap = all(o.box[0][i] < obj.box[1][i] and obj.box[0][i] < o.box[1][i] for i in (0, 1))
        if not overlap:
            continue
        if o.box[0][2] < obj.box[0][2] + 0.01 and abs(o.box[1][2] - obj.box[0][2]) < SUPPORT_GAP_M:
            out.append((o.name, o.box[1][2]))
            continue
        shelf = next((a for a in o.affordances if a.kind == "support" and _stands_on(obj, a)), None)
        if shelf is not None:  # a shelf inside a cabinet: the cabinet's box top is far above it
            out.append((o.name, shelf.pose.xyz[2] - shelf.size[2] / 2))
    return out


def _stands_on(obj: ObjectMsg, a: Any) -> bool:
    """``obj``'s bottom is on the support affordance ``a``'s surface, its centre over the surface."""
    return abs(a.pose.xyz[2] - a.size[2] / 2 - obj.box[0][2]) < SUPPORT_GAP_M and over_surface(a, centre(obj))


def over_surface(a: Any, p: Sequence[float]) -> bool:
    """The point ``p`` lies over (or under) the affordance box ``a``, in the box's own frame."""
    loc = matrix_of(a.pose).T @ (np.asarray(p) - np.asarray(a.pose.xyz))
    return abs(loc[0]) <= a.size[0] / 2 and abs(loc[1]) <= a.size[1] / 2


def riders(msg: BehaviorMessage, held: str) -> list[str]:
    """Movable things standing on ``held`` (the milk on a carried tray): they travel with it.

    They stand on its support part (bottom near its top, centre over it), or on its box."""
    everything = (*msg.static_objects, *msg.dynamic_objects, *((msg.target_object,) if msg.target_object else ()))
    support = next((o for o in everything if o.name == held), None)
    if support is None:
        return []
    aff = support.affordance("support")
    top = aff.pose.xyz[2] + aff.size[2] / 2 if aff is not None else support.box[1][2]
    out = []
    for o in msg.dynamic_objects:
        c = centre(o)
        over = all(support.box[0][i] < c[i] < support.box[1][i] for i in (0, 1))
        if o.name != held and over and abs(o.box[0][2] - top) < SUPPORT_GAP_M:
            out.append(o.name)
    return out


def lift_path(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, names: tuple[str, ...], held: str,
              height: float = LIFT_M, riding: Sequence[str] = ()) -> list[Config] | None:
    """A straight lift of the held object off its support (the support may touch it at the start);
    ``riding`` (planned as held by the same hand) goes up with it."""
    q0 = ctx.joint_positions(names)
    pose0 = ctx.tool_pose(hand)
    obj = next((o for o in (msg.target_object, *msg.dynamic_objects) if o is not None and o.name == held), None)
    support = supports_of(msg, obj) if obj is not None else []
    beside = [o.name for o in touching(msg, obj)]
    for rise in lift_rises(msg, obj, height):
        pose1 = (tuple(float(a + b) for a, b in zip(pose0[0], rise)), pose0[1])
        path = cartesian_path(ctx, hand, names, q0, pose0, pose1, n=4)
        if obj is not None and not support:  # carried in the air already: the lift only adds clearance, if it is free
            free = path is not None and lift_blocked(ctx, rec, names, [held, *riding], (), path) is None
            return path if free else [tuple(q0)]
        if path is not None and lift_blocked(ctx, rec, names, [held, *riding], support, path, beside) is None:
            return path
    return None


def touching(msg: BehaviorMessage, obj: ObjectMsg | None) -> list[ObjectMsg]:
    """The neighbours ``obj`` stands against (the milk and the juice side by side on a shelf): boxes beside
    it within TOUCH_M, not under it (its support), above it, or round it (a cabinet)."""
    out: list[ObjectMsg] = []
    if obj is None:
        return out
    for o in (*msg.static_objects, *msg.dynamic_objects, *((msg.destination,) if msg.destination else ())):
        if o.name == obj.name or o.box[1][2] <= obj.box[0][2] + 0.01 or o.box[0][2] >= obj.box[1][2]:
            continue
        gap = max(max(o.box[0][i] - obj.box[1][i], obj.box[0][i] - o.box[1][i]) for i in (0, 1))
        inside = all(o.box[0][i] <= obj.box[0][i] and obj.box[1][i] <= o.box[1][i] for i in (0, 1))
        if gap < TOUCH_M and not inside:
            out.append(o)
    return out


def lift_rises(msg: BehaviorMessage, obj: ObjectMsg | None, height: float) -> list[tuple[float, float, float]]:
    """How a lift moves the object: straight up; and, when it stands against a neighbour, up and a
    little away from what it touches."""
    out = [(0.0, 0.0, height)]
    if obj is None:
        return out
    away = np.zeros(2)
    c = (np.asarray(obj.box[0][:2]) + np.asarray(obj.box[1][:2])) / 2
    for o in touching(msg, obj):
        d = c - (np.asarray(o.box[0][:2]) + np.asarray(o.box[1][:2])) / 2
        away += d / max(float(np.linalg.norm(d)), 1e-9)
    n = float(np.linalg.norm(away))
    if n > 1e-6:
        out.append((float(away[0] / n * LIFT_AWAY_M), float(away[1] / n * LIFT_AWAY_M), height))
    return out


def lift_blocked(ctx: Ctx, rec: Recorder, names: Sequence[str], carried: Sequence[str], support: Sequence[str],
                 path: Sequence[Config], beside: Sequence[str] = ()) -> str | None:
    """What a lift ``path`` of the carried objects meets ("" if unknown), None if it is free: off the
    support and the neighbours ``beside`` it, which may touch it at the start, then free of everything,
    the support too (a cabinet's shelf is one body with its walls and ceiling)."""
    off = rec.watch(ctx.validity(names, held=list(carried), ignore=[*support, *beside]))
    if not check_segments(off, path[:2] if support else path):
        return off.last_hit or ""
    if not (support or beside) or len(path) < 3:
        return None
    free = rec.watch(ctx.validity(names, held=list(carried)))
    # from the first waypoint on (checked itself too: the repeated first point is a zero-length segment)
    return None if check_segments(free, [path[1], *path[1:]]) else free.last_hit or ""


def held_as_now(ctx: Ctx, msg: BehaviorMessage, hand: str) -> ObjectMsg | None:
    """The held object of ``msg`` where the hand holds it now (the message saw it elsewhere: before a base
    move the look-ahead plans for): moved rigidly from the message's tool pose to the current one."""
    obj = msg.target_object
    if obj is None or msg.current_position is None:
        return obj
    tool = ctx.tool_pose(hand)
    r_then, r_now = matrix_of(msg.current_position), matrix_from_quat(tool[1])
    off = r_then.T @ (np.asarray(obj.pose.xyz) - np.asarray(msg.current_position.xyz))
    return moved_rigidly(obj, r_now @ r_then.T, np.asarray(tool[0]) + r_now @ off, turn_box=False)


def moved_object(obj: ObjectMsg, pose: tuple) -> ObjectMsg:
    """``obj`` as perceived once its frame stands at ``pose`` (position, quaternion; world): its affordance
    boxes and bounds moved with it (what a place is judged with before the object is put there)."""
    turn = matrix_from_quat(pose[1]) @ matrix_of(obj.pose).T
    return moved_rigidly(obj, turn, np.asarray(pose[0], float), turn_box=True)


def moved_rigidly(obj: ObjectMsg, turn: np.ndarray, p: np.ndarray, turn_box: bool) -> ObjectMsg:
    """``obj`` turned by ``turn`` about its frame and its frame brought to ``p``; the bounds shifted (and,
    ``turn_box``, the bounds of the turned box)."""
    o = np.asarray(obj.pose.xyz, float)

    def at(x: np.ndarray) -> np.ndarray:
        return p + turn @ (x - o)

    def moved(pose: Pose6D) -> Pose6D:  # a point of the object, rigidly with it
        r = turn @ matrix_of(pose)
        return Pose6D(tuple(float(v) for v in at(np.asarray(pose.xyz))), rpy_of(r), quat_from_matrix(r))

    lo, hi = np.asarray(obj.box[0], float), np.asarray(obj.box[1], float)
    if turn_box:
        corners = np.array([at(np.array([x, y, z])) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        lo, hi = corners.min(axis=0), corners.max(axis=0)
    else:  # (the bounds moved, not turned)
        shift = p - o
        lo, hi = lo + shift, hi + shift
    rot = turn @ matrix_of(obj.pose)
    affs = tuple(replace(a, pose=moved(a.pose)) for a in obj.affordances)
    return replace(obj, pose=Pose6D(tuple(float(v) for v in p), rpy_of(rot), quat_from_matrix(rot)),
                    box=(tuple(float(v) for v in lo), tuple(float(v) for v in hi)), affordances=affs)


def open_close_hand_step(action: str, hand: str) -> Step:
    """The predefined gripper motion of the paper's OpenCloseHand: close on a grasp, open to release."""
    return Step("close_hand" if action.startswith(("close_hand", "grasp")) else "open_hand", hand=hand)


def reach_goal(ctx: Ctx, rec: Recorder, hand: str, cands: Sequence[tuple[np.ndarray, np.ndarray]], valid: Any,
               names: tuple[str, ...], start: Config, accept: Callable[[Config], Any] | None = None,
               pos_tol: float | None = None) -> tuple[Any, ...] | str:
    """The first candidate tool pose (rotation matrix, position) with an IK solution that is free, passes
    ``accept`` and is reached by a planned path: (goal q, path, what accept returned), or a failure reason.

    Several distinct IK solutions of a candidate are tried. ``accept(q)`` (the final straight stretch
    from a pre-grasp, say) returns what the caller needs next, or a reason (a str) to go on. ``pos_tol``:
    how near each candidate's position the tool must come (None: :meth:`Ctx.ik`'s own).
    """
    from stamp.planner.motion.geometry import quat_from_matrix
    from stamp.planner.motion.results import GOAL_COLLISION, NO_IK, NO_PATH

    reason = NO_IK
    rec.watch(valid)
    for m, p in cands:
        if rec.over_budget():
            break
        rec.candidates += 1
        for q in ik_solutions(ctx, hand, (tuple(p), quat_from_matrix(m)), seeds=[start[-6:]], use_waist=len(names) > 6,
                              pos_tol=pos_tol):
            with valid.preserved():
                free = valid(q)
            if not free:
                reason = GOAL_COLLISION
                continue
            extra = accept(q) if accept is not None else None
            if isinstance(extra, str):
                reason = extra
                continue
            res = plan_path(ctx, rec, names, valid, start, [q])
            if res.ok:
                return q, res.path, extra
            reason = res.reason or NO_PATH
    return reason
