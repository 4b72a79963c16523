"""The PourObject behavior: bring the held drink's spout over the target's opening and tilt it there.

The pour is a rotation about a horizontal axis through the spout's lip, the lip held just above
the target's contain box (a little short of its centre: the stream runs forward). The tilt starts
from a pre-pour pose already tipped by :data:`PRE_TILT` (what a carried drink may lean anyway), so
the held container hangs beside the target rather than high above it: the lip only needs the
clearance that keeps the container's body off the target's rim (:func:`clearance`), which lets the
arm pour low and close to the cup. Candidates vary the pour direction (a turn about the vertical),
the lip height and whether the waist helps; the first one whose IK chain is continuous, collision
free, ends with the lip over the opening and is reachable by OMPL from the lifted pose is taken.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np

from planner.motion.arm import ARM_SPEED, LIFT_M, SLOW, _pose_chain, _pose_of, arm_joints, lift
from planner.motion.geometry import matrix_from_quat, matrix_from_rpy, rot_axis, rot_z, wrap_angle, yaw_of
from planner.motion.message import BehaviorMessage, ObjectMsg
from planner.motion.ompl_backend import PlanOptions
from planner.motion.plan_util import GOAL_COLLISION, NO_IK, NOT_HELD, Ctx, MotionResult, Recorder, Step, check_segments, plan_path, timed
from sim.types import WAIST_JOINTS

POUR_TILT = math.radians(120.0)
PRE_TILT = math.radians(20.0)  # the pre-pour lean, inside the carrying limit below
CARRY_TILT = math.radians(30.0)  # a container with a drink in it stays this upright on its way
POUR_BACK = 0.035  # the lip stays this far short of the opening's centre (over its near half): the stream runs forward
RIM_MARGIN = 0.015  # the container's body keeps this far off the target's rim
POUR_TILT_S = 4.0  # tilt slowly and evenly: the drink runs out gradually and lands in the target
POUR_WAIT_S = 2.0  # let the drink run out before tilting back
LIP_HEIGHTS = (0.02, 0.035, 0.05)  # the lip above the opening once the body is clear of the rim
TURNS_DEG = (0, 25, -25, 50, -50, 80, -80)
TILT_STEPS = 16


def clearance(theta: float, height: float, reach: float) -> float:
    """How high the lip must be above the target's rim at tilt ``theta`` so the body misses the rim.

    The body hangs behind the lip (away from the pour direction); a point of its front wall at
    depth ``v`` below the lip sits ``v sin(theta)`` behind it and ``v cos(theta)`` below it, and is
    over the target while it is less than ``reach`` behind the lip.
    """
    if theta <= 1e-6:
        return height
    return max(0.0, min(height * math.cos(theta), reach * math.cos(theta) / math.sin(theta)))


def _lip_point(src: ObjectMsg) -> np.ndarray:
    """The spout's rim in the world: its box's outer edge along the object's front (x) axis."""
    spout = src.affordance("pour")
    if spout is not None:
        return np.asarray(spout.pose.xyz) + matrix_from_rpy(src.pose.rpy)[:, 0] * (spout.size[0] / 2)
    c = src.affordance("contain")
    if c is not None:
        return np.asarray(c.pose.xyz) + np.array([0.0, 0.0, c.size[2] / 2])
    return np.array([*src.pose.xyz[:2], src.box[1][2]])


def pour_frames(src: ObjectMsg, lip_w: np.ndarray, top: np.ndarray, reach: float, turn: float, lip: float, tool: tuple,
                n: int = TILT_STEPS) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """Tool poses tilting ``src`` about its lip from :data:`PRE_TILT` to :data:`POUR_TILT` over ``top``.

    The object first turns by ``turn`` about the vertical, then tips about the horizontal axis that
    lowers its lip side; ``reach`` is how far behind the lip the target's rim lies.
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
    height = src.box[1][2] - src.box[0][2]
    pour_point = top - d_t * POUR_BACK + np.array([0.0, 0.0, lip])
    out = []
    for k in range(n + 1):
        th = PRE_TILT + (POUR_TILT - PRE_TILT) * k / n
        r_k = rot_axis(axis, th) @ rz @ r_obj
        lip_k = pour_point + np.array([0.0, 0.0, clearance(th, height, reach)])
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


def _lip_over(ctx: Ctx, hand: str, held: str, names: Sequence[str], q: Sequence[float], lip_o: np.ndarray,
              top: np.ndarray, half: float) -> bool:
    """Whether, at ``q``, the lip (in the object frame ``lip_o``) is over the opening and above it.

    IK answers are good to 1 cm; that is enough to put the lip over the rim instead of the opening.
    """
    p, o = ctx.object_pose_at(held, hand, names, q)
    lip = np.asarray(p) + matrix_from_quat(o) @ lip_o
    return bool(np.linalg.norm(lip[:2] - top[:2]) <= half and lip[2] > top[2])


def pour_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Bring the held drink's lip over the target's contain box and tilt it there, then tilt back."""
    rec = Recorder("PourObject", opts)
    hand, held = msg.hand or "left_hand", msg.held_object
    dest, src = msg.destination, msg.target_object
    if not held or src is None or src.name != held:
        return rec.fail(NOT_HELD)
    if dest is None:
        return rec.fail("no container to pour into")
    box = dest.affordance("contain")
    if box is None:
        return rec.fail(f"{dest.name} has no contain affordance")
    lip_w = _lip_point(src)
    top = np.asarray(box.pose.xyz) + np.array([0.0, 0.0, box.size[2] / 2])
    half = 0.5 * min(box.size[0], box.size[1])
    # the target's rim (its wall around the contain box) lies this far behind the lip
    reach = half + 0.01 - POUR_BACK + RIM_MARGIN
    names = arm_joints(hand)
    lifted = lift(ctx, rec, msg, hand, names, held)
    if lifted is None:
        return rec.fail("cannot lift the object off its support")
    q_up = lifted[-1]
    with ctx.assume(names, q_up, {}):
        tool = ctx.tool_pose(hand)
    src_up = replace(src, pose=replace(src.pose, xyz=(src.pose.xyz[0], src.pose.xyz[1], src.pose.xyz[2] + LIFT_M)))
    lip_up = lip_w + np.array([0.0, 0.0, LIFT_M])
    lip_o = matrix_from_rpy(src.pose.rpy).T @ (lip_w - np.asarray(src.pose.xyz))
    d = lip_w[:2] - np.asarray(src.pose.xyz[:2])
    # most natural first: the spout turned to face the target from where the hand holds the drink
    prefer = wrap_angle(yaw_of(top[:2] - np.asarray(tool[0][:2])) - (yaw_of(d) if np.linalg.norm(d) > 1e-3 else 0.0))
    turns = [prefer + math.radians(t) for t in TURNS_DEG]
    if baseline:
        turns.sort()
    reason = NO_IK
    lift_step = timed(ctx, names, lifted, ctx.velocity(names), slow=SLOW)
    tilt_now = math.acos(max(-1.0, min(1.0, math.cos(src.pose.rpy[0]) * math.cos(src.pose.rpy[1]))))
    for turn in turns:
        for lip in LIP_HEIGHTS:
            for waist in (False, True):  # the waist adds the reach a pour over the target may need
                jn = arm_joints(hand, waist)
                start = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(q_up)
                rec.candidates += 1
                tools = pour_frames(src_up, lip_up, top, reach, turn, lip, tool)
                q0 = ctx.ik(hand, tools[0][0], tools[0][1], seeds=[start], use_waist=waist)
                if q0 is None:
                    continue
                tilt = _pose_chain(ctx, hand, jn, q0, tools[1:], use_waist=waist)
                if tilt is None or not _lip_over(ctx, hand, held, jn, tilt[-1], lip_o, top, POUR_BACK + 0.01):
                    continue
                if not check_segments(ctx.validity(jn, held=[held]), tilt, step=0.02):
                    reason = GOAL_COLLISION
                    continue
                res = plan_path(ctx, rec, jn, ctx.validity(jn, held=[held], max_tilt=tilt_now + CARRY_TILT),
                                start, [q0], len(rec.queries))
                if not res.ok:
                    reason = res.reason
                    continue
                vel = ctx.velocity(jn)
                steps = [lift_step, timed(ctx, jn, res.path, vel, slow=ARM_SPEED),
                         Step("move", steady(jn, tilt, POUR_TILT_S)), Step("wait", seconds=POUR_WAIT_S),
                         timed(ctx, jn, list(reversed(tilt)), vel, slow=SLOW)]
                return rec.done(steps, pour_point=tuple(float(v) for v in top), into=dest.name, turn=float(turn), lip=lip,
                                waist=waist, joints=jn)
    return rec.fail(reason)
