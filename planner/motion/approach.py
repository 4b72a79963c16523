"""ApproachToObject: the open hand to a grasp of the target, checked as the whole pick before it moves;
and OpenCloseHand, the predefined gripper motion.

The pick is stance (where the base stands) x grasp x IK x the last straight stretch x closing and
lifting with the object attached (or, for a door's handle, the door's swing). Grasps come from the
sampler over the target's holdable affordance boxes (:func:`stamp.planner.motion.samplers.grasps`), the
most natural first; each pre-grasp pose may have several IK solutions. The first candidate whose
whole pick is free is planned to with OMPL. When none is, the failure says why as data: out of
reach, or blocked (and by what), for the task planner's rules to act on.
"""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import replace
from typing import Any, Iterator, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.followup import after_drive, before_drive, handover_follows, pours_of
from stamp.planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_axis
from stamp.planner.motion.message import AffordanceMsg, BehaviorMessage, ObjectMsg
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.pour import pour_feasible
from stamp.planner.motion.results import (BLOCKED, GOAL_COLLISION, NO_IK, NO_PATH, NO_WAY, UNREACHABLE, UNSUPPORTED, MotionResult,
                                    Recorder, Step)
from stamp.planner.motion.samplers import Grasp, grasps
from stamp.planner.motion.skills import (ARM_SPEED, LIFT_M, PREGRASP_M, SLOW, arm_joints, cartesian_path, check_segments,
                                   ik_solutions, lift_blocked, lift_rises, open_close_hand_step, plan_path, pose_chain, retreat, riders, support_surfaces, supports_of, timed, touching)

TIGHT_M = 0.015  # an open hand this near something starts by backing out of it (the planner would search a narrow passage)
MAX_GRASPS = 36  # grasp candidates tried per joint group (arm, arm and waist)
GRASP_BUDGET = 8000  # collision checks the grasp search may spend, OMPL's included
WAIST_REACH_M = 0.15  # the waist adds about this much to an arm's reach
LOADED_GRAZE_M = 0.003  # the open fingers press a target with something standing on it no deeper than this
PRESS_M = 0.008  # ... and any other movable target no deeper than this (deeper, a finger pins it to its support and the arm stalls)
PASS_BY_M = 0.008  # the way to a pre-grasp keeps this clear of the target: at arm speed the arm lags its plan by a few mm
DOOR_STEP_RAD = math.radians(6.0)
DOOR_OPEN_RAD = math.radians(90.0)
DOOR_AJAR_RAD = math.radians(10.0)
DOOR_START_RAD = math.radians(25.0)  # the stretch of the door's arc a grasp of its handle must allow


def holdable_parts(obj: ObjectMsg, kind: str = "") -> list[AffordanceMsg]:
    """The affordance boxes of ``obj`` a hand may close on (of ``kind`` only, when a constraint names one)."""
    return [a for a in obj.affordances if a.holdable and (not kind or a.kind == kind or a.name == kind)]


def floor_under(msg: BehaviorMessage, obj: ObjectMsg) -> float:
    """The support surface under ``obj``: the top of what it stands on, else its own bottom."""
    return max((top for _, top in support_surfaces(msg, obj)), default=obj.box[0][2])


def door_swing_ok(ctx: Ctx, hand: str, names: tuple[str, ...], q: tuple[float, ...], obj: ObjectMsg, waist: bool) -> bool:
    """From a grasp of ``obj``'s door handle at ``q``: the hand can start the door's arc (open if it is
    closed, closed if it is open) -- the rest of the skill the grasp is for. The first stretch only:
    further on the base may turn about the hinge with the door (the door behavior plans that)."""
    if obj.hinge is None or obj.door_angle is None:
        return True
    point, axis = np.asarray(obj.hinge[0]), np.asarray(obj.hinge[1])
    target = DOOR_OPEN_RAD if obj.door_angle < DOOR_AJAR_RAD else 0.0
    delta = max(-DOOR_START_RAD, min(DOOR_START_RAD, target - obj.door_angle))
    n = max(2, int(math.ceil(abs(delta) / DOOR_STEP_RAD)))
    tp, tq = ctx.tool_pose_at(hand, names, q)
    m0 = matrix_from_quat(tq)
    poses = []
    for k in range(1, n + 1):
        r = rot_axis(axis, delta * k / n)
        poses.append((tuple(point + r @ (np.asarray(tp) - point)), quat_from_matrix(r @ m0)))
    return pose_chain(ctx, hand, q, poses, use_waist=waist) is not None


class _Candidates:
    """The grasp sampler's draws, kept so a second joint group (with the waist) tries the same ones."""

    def __init__(self, source: Iterator[Grasp], baseline: bool, seed: int) -> None:
        self.source = source
        self.drawn: list[Grasp] = []
        self.baseline = baseline
        self.seed = seed

    def first(self, n: int) -> list[Grasp]:
        while len(self.drawn) < n:
            nxt = next(self.source, None)
            if nxt is None:
                break
            self.drawn.append(nxt)
        out = self.drawn[:n]
        if self.baseline:  # the plain comparison: no natural order
            out = list(out)
            random.Random(self.seed).shuffle(out)
        return out


class _WaistHeld:
    """A validity function over waist and arm used for the arm alone, the waist held at ``w``."""

    def __init__(self, valid: Any, w: tuple[float, ...]) -> None:
        self.valid, self.w = valid, w

    def __call__(self, q: Sequence[float]) -> bool:
        return self.valid(self.w + tuple(q))

    def preserved(self) -> Any:
        return self.valid.preserved()

    @property
    def last_hit(self) -> str:
        return self.valid.last_hit


def _touching(ctx: Ctx, msg: BehaviorMessage, obj: ObjectMsg, names: Sequence[str]) -> Any:
    """The validity of the pick's last stretch, where the fingers may touch the target. A movable target
    may be pushed a little as they close round it, no more: a finger pressing deeper into it from above
    pins it to what it stands on, and the arm stops short of the grasp. One that carries something (the
    milk on a tray) may only be grazed: fingers pressing into its handle lift and tilt it, and what
    stands on it tips over or is left leaning. A fixed one (a door's handle) does not move."""
    if obj.static:
        return ctx.validity(names, ignore=[obj.name])
    return ctx.validity(names, graze={obj.name: LOADED_GRAZE_M if riders(msg, obj.name) else PRESS_M})


def _back_out(ctx: Ctx, hand: str, names: tuple[str, ...], start: tuple[float, ...], valid: Any, waist: bool) -> list | None:
    """Waypoints backing the open hand out of a tight spot: up (clear of a carton's top), else along its axis.

    The first waypoints may still touch what the hand let go; the end must be free, and so must
    the rest of the way once it is (a shelf above stops a rise)."""
    pose = ctx.tool_pose(hand)
    tries = [cartesian_path(ctx, hand, names, start, pose, ((pose[0][0], pose[0][1], pose[0][2] + rise), pose[1]),
                            n=5, use_waist=waist) for rise in (0.15, 0.08)]
    tries.append(retreat(ctx, hand, names, start))
    for back in tries:
        if back is None:
            continue
        with valid.preserved():
            ok = [valid(q) for q in back]
        if ok[-1] and all(ok[ok.index(True):]) and check_segments(valid, back[ok.index(True):]):
            return back
    return None


def _pick_checks(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, obj: ObjectMsg, hand: str, names: tuple[str, ...],
                 g: Grasp, q_pre: tuple[float, ...], strict: Any, touch: Any, waist: bool) -> tuple[list, str] | str:
    """The rest of the pick from a free pre-grasp ``q_pre``: the straight last stretch (clear of the
    target until the fingers close round it), then closing and lifting with the object (or the door's
    swing). The final stretch's waypoints and the grasp pose, or why not (a failure reason)."""
    pre = ctx.tool_pose_at(hand, names, q_pre)
    grasp = g.pose()
    final = cartesian_path(ctx, hand, names, q_pre, pre, grasp, n=5, use_waist=waist)
    if final is None:
        rec.reject("no straight way in")
        return NO_IK
    # the open fingers reach the part untouched; only closing may graze it
    if not check_segments(strict, final[:-2]):
        rec.reject(f"the way in meets {strict.last_hit}")
        return GOAL_COLLISION
    if not check_segments(touch, final[-3:]):
        rec.reject(f"the grasp meets {touch.last_hit}")
        return GOAL_COLLISION
    q_grasp = final[-1]
    if not obj.static:  # closing on it and lifting it, the object (and what stands on it) moving with the hand
        on = riders(msg, obj.name)
        with ctx.assume(names, q_grasp, {o: hand for o in (obj.name, *on)}):
            tp = ctx.tool_pose(hand)
            hit, up = "", None
            support, beside = supports_of(msg, obj), [o.name for o in touching(msg, obj)]
            for rise in lift_rises(msg, obj, LIFT_M):  # straight up, or up and away from a neighbour it touches
                up = cartesian_path(ctx, hand, names, q_grasp, tp, (tuple(float(a + b) for a, b in zip(tp[0], rise)), tp[1]),
                                    n=3, use_waist=waist)
                hit = lift_blocked(ctx, rec, names, [obj.name, *on], support, up, beside) if up is not None else ""
                if hit is None:
                    break
            if up is None:
                rec.reject("no straight lift")
                return NO_IK
            if hit is not None:
                rec.reject(f"the lift meets {hit}")
                return GOAL_COLLISION
            # the rest of the skill the grasp is for: a pour from here, a handover after the drive
            pour = next((m for m in pours_of(before_drive(msg), obj.name) if (m.hand or hand) == hand), None)
            if pour is not None and not pour_feasible(replace(pour, held_object=obj.name), ctx, rec):
                rec.reject("no pour from this grasp")
                return NO_IK
            later = after_drive(msg, obj.name)
            if later is not None and not handover_follows(ctx, *later, hand, names, q_grasp, grasp, rec.opts.seed):
                rec.reject("no handover from this grasp")
                return NO_IK
    elif not door_swing_ok(ctx, hand, names, q_grasp, obj, waist):
        rec.reject("the door's swing out of reach")
        return NO_IK
    return final, grasp


def approach_to_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Move the open gripper to a grasp of the target whose whole pick (or door swing) is free."""
    rec = Recorder("ApproachToObject", opts, budget=GRASP_BUDGET)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None:
        return rec.fail("no target object", UNSUPPORTED, hand=hand)
    parts = holdable_parts(obj, msg.target_affordance)
    if not parts:
        what = f"{msg.target_affordance} affordance" if msg.target_affordance else "part a hand can hold"
        return rec.fail(f"{obj.name} has no {what}", UNSUPPORTED, obj.name, hand)
    cands = _Candidates(grasps(parts, ctx.hand_geometry(hand), ctx.shoulder(hand), floor_under(msg, obj), opts.seed),
                        baseline, opts.seed)
    reason, reachable = NO_IK, False
    for waist in (False, True):
        names = arm_joints(hand, waist)
        start = ctx.joint_positions(names)
        valid = rec.watch(ctx.validity(names))
        with valid.preserved():
            free = valid(start)
            # free, but round what it just let go (a carton put down): planning out of there is a narrow passage
            tight = not free or not ctx.validity(names, margin=TIGHT_M)(start)
        back = _back_out(ctx, hand, names, start, valid, waist) if tight else None
        if back is None and tight and waist:  # the arm alone backs out (turning the waist swings the other arm round)
            w = tuple(start[:len(start) - len(arm_joints(hand))])
            arm_back = _back_out(ctx, hand, arm_joints(hand), tuple(start[len(w):]), _WaistHeld(valid, w), False)
            back = [w + tuple(q) for q in arm_back] if arm_back is not None else None
        if back is None and not free:
            reason = GOAL_COLLISION
            continue
        first: list[Step] = []
        if back is not None:
            first = [timed(ctx, names, back, slow=SLOW)]
            start = back[-1]
        reach = ctx.reach(hand) + (WAIST_REACH_M if waist else 0.0)
        shoulder = np.asarray(ctx.shoulder(hand))
        with ctx.assume(names, start, {}):
            strict = rec.watch(ctx.validity(names))
            touch = rec.watch(_touching(ctx, msg, obj, names))
            roomy = rec.watch(ctx.validity(names, clear={obj.name: PASS_BY_M}))
            for g in cands.first(MAX_GRASPS):
                if rec.over_budget():
                    break
                if float(np.linalg.norm(g.pose(PREGRASP_M)[0] - shoulder)) > reach or float(np.linalg.norm(g.pos - shoulder)) > reach:
                    rec.reject("out of the arm's reach")
                    continue
                rec.candidates += 1
                solved = False
                for q_pre in ik_solutions(ctx, hand, g.pose(PREGRASP_M), seeds=[start[-6:]], use_waist=waist, n=2):
                    reachable = solved = True
                    with strict.preserved():
                        if not strict(q_pre):
                            reason = GOAL_COLLISION
                            rec.reject(f"the pre-grasp meets {strict.last_hit}")
                            continue
                    got = _pick_checks(ctx, rec, msg, obj, hand, names, g, q_pre, strict, touch, waist)
                    if isinstance(got, str):
                        reason = got if got != NO_IK or reason == NO_IK else reason
                        continue
                    # fast past the target with room for the arm's lag, where the start and the pre-grasp leave it
                    with roomy.preserved():
                        way = roomy if roomy(start) and roomy(q_pre) else strict
                    res = plan_path(ctx, rec, names, way, start, [q_pre])
                    if not res.ok:
                        reason = res.reason or NO_PATH
                        rec.reject("no path to the pre-grasp")
                        continue
                    final, grasp = got
                    steps = [*first, timed(ctx, names, res.path, slow=ARM_SPEED), timed(ctx, names, final, slow=SLOW)]
                    return rec.done(steps, grasp=(tuple(float(v) for v in grasp[0]), tuple(grasp[1])), joints=names,
                                    part=g.part, waist=waist)
                if not solved:
                    rec.reject("no IK for the pre-grasp")
    kind = {NO_IK: UNREACHABLE, GOAL_COLLISION: BLOCKED}.get(reason, NO_WAY)
    if not reachable:
        kind, reason = UNREACHABLE, NO_IK
    return rec.fail(reason, kind, obj.name, hand, exclude=())


def pick_feasible(ctx: Ctx, msg: BehaviorMessage, rec: Recorder, n: int = MAX_GRASPS) -> bool:
    """Whether a grasp of ``msg``'s target among the first ``n`` passes the whole pick from where the base
    stands -- a free pre-grasp, the way in, the lift with the object and the skill it is for (a pour
    here) -- with no path planned: what a relocation asks of its place before it lets go there."""
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None:
        return True
    parts = holdable_parts(obj, msg.target_affordance)
    if not parts:
        return True  # the pick will report what is missing
    shoulder = np.asarray(ctx.shoulder(hand))
    cands = _Candidates(grasps(parts, ctx.hand_geometry(hand), shoulder, floor_under(msg, obj), rec.opts.seed), False, rec.opts.seed)
    for waist in (False, True):
        names = arm_joints(hand, waist)
        reach = ctx.reach(hand) + (WAIST_REACH_M if waist else 0.0)
        strict = rec.watch(ctx.validity(names))
        touch = rec.watch(_touching(ctx, msg, obj, names))
        for g in cands.first(n):
            if rec.over_budget():
                return False
            if float(np.linalg.norm(g.pose(PREGRASP_M)[0] - shoulder)) > reach or float(np.linalg.norm(g.pos - shoulder)) > reach:
                continue
            for q_pre in ik_solutions(ctx, hand, g.pose(PREGRASP_M), use_waist=waist, n=1):
                with strict.preserved():
                    if not strict(q_pre):
                        continue
                if not isinstance(_pick_checks(ctx, rec, msg, obj, hand, names, g, q_pre, strict, touch, waist), str):
                    return True
    return False


def grasp_in_reach(ctx: Ctx, msg: BehaviorMessage, obj: ObjectMsg, hand: str, kind: str = "", n: int = 6,
                   rec: Recorder | None = None, waist: bool = True) -> tuple[bool, bool, tuple[str, ...]]:
    """Whether some of the ``n`` most natural grasps of ``obj`` (in reach of ``hand`` from where the base
    stands) has a free pre-grasp and a free straight way in -- the first part of a pick, no path planned.

    :param waist: whether the waist may help (else the arm alone).
    :returns: (free, reached: some pre-grasp had an IK solution, what the reached ones met)"""
    parts = holdable_parts(obj, kind)
    if not parts:
        return True, True, ()  # nothing to say: the behavior will report what is missing
    shoulder = np.asarray(ctx.shoulder(hand))
    cands = list(itertools.islice(grasps(parts, ctx.hand_geometry(hand), shoulder, floor_under(msg, obj)), 3 * n))
    reached = False
    hits: list[str] = []
    for bend in ((False, True) if waist else (False,)):
        names = arm_joints(hand, bend)
        reach = ctx.reach(hand) + (WAIST_REACH_M if bend else 0.0)
        strict = ctx.validity(names)
        touch = _touching(ctx, msg, obj, names)
        if rec is not None:
            rec.watch(strict)
            rec.watch(touch)
        for g in [g for g in cands if float(np.linalg.norm(g.pos - shoulder)) <= reach][:n]:
            for q in ik_solutions(ctx, hand, g.pose(PREGRASP_M), use_waist=bend, n=1):
                reached = True
                with strict.preserved():
                    if not strict(q):
                        hits.append(strict.last_hit)
                        continue
                way = cartesian_path(ctx, hand, names, q, g.pose(PREGRASP_M), g.pose(), n=4, use_waist=bend)
                if way is None:
                    continue
                if not check_segments(strict, way[:-2]):
                    hits.append(strict.last_hit)
                elif not check_segments(touch, way[-3:]):
                    hits.append(touch.last_hit)
                else:
                    return True, True, ()
    return False, reached, tuple(dict.fromkeys(h for h in hits if h and h not in ("self", obj.name)))


def open_close_hand(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """The predefined gripper motion: close (grasp) or open (release)."""
    rec = Recorder("OpenCloseHand", opts)
    return rec.done([open_close_hand_step(msg.action, msg.hand or "left_hand")])
