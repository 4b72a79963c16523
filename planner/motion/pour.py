"""The PourObject behavior: bring the held drink's spout over the target's opening and tilt it there.

The pour is a rotation about a horizontal axis through the spout's lip, the lip held above the
target's contain box a little short of its centre (the stream leaves ahead of the lip and runs on).
The tilt is measured from upright (a carton may hang tipped in the hand) and starts from a pre-pour
pose already tipped by :data:`PRE_TILT`, so the held container hangs beside the target rather than
high above it: the lip only needs the clearance that keeps the container's body off the target's
rim (:func:`clearance`). The hand is wider than the body it holds, so each step of the tilt is
checked for collisions as it is made (the joint segment between steps too, with a middle waypoint
where joint interpolation strays); a step that touches something is lifted a little (the lip
comes down again on the next steps), up to a bound, and hardly at all while the drink runs. The
tilt slows down while the drink runs out: a fast stream overshoots the far rim.

Candidate pour poses vary the pour direction (a turn about the vertical: from which side of the
target the drink comes), a skew of the tip direction away from the spout (a wrist roll: the arm
cannot pitch a carton it holds from behind far enough) and whether the waist helps (the other hand
then keeps its place: leaning, it would swing into what stands on the table); the most natural
comes first. The first one whose whole tilt is continuous, collision free and keeps the lip over
the opening is carried to: the straight way first, OMPL when that is blocked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import lerp, matrix_from_quat, matrix_of, quat_from_matrix, rot_axis, rot_z, slerp, wrap_angle, yaw_of
from stamp.planner.motion.message import BehaviorMessage, ObjectMsg
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.results import GOAL_COLLISION, NO_IK, NOT_HELD, UNSUPPORTED, MotionResult, Recorder, Step
from stamp.planner.motion.skills import ARM_SPEED, LIFT_M, SLOW, arm_joints, lift_path, plan_path, timed
from stamp.sim.types import WAIST_JOINTS

POUR_TILT = math.radians(120.0)
PRE_TILT = math.radians(20.0)  # the pre-pour lean, inside the carrying limit below
CARRY_TILT = math.radians(30.0)  # a container with a drink in it stays this upright on its way
POUR_BACK = 0.02  # the lip this far short of the opening's centre: the stream leaves ahead of it and runs on
RIM_MARGIN = 0.015  # the container's body keeps this far off the target's rim
POUR_TILT_S = 4.0  # tilt slowly and evenly: the drink runs out gradually and lands in the target
FLOW_SLOW = 3.0  # the tilt runs this many times slower while the drink runs out
POUR_WAIT_S = 2.0  # let the drink run out before tilting back
LIP_HEIGHTS = (0.02,)  # the lip above the opening once the body is clear of the rim (lifted only where it must be: a higher stream splashes)
TURNS_DEG = (0, 25, -25, 50, -50, 80, -80, 110, -110)
SKEWS_DEG = (0, 30, -30, 50, -50)  # the tip direction turned from the spout: a wrist roll in the tilt
TILT_STEPS = 8  # IK waypoints of the tilt (12.5 degrees apart); the joint path between them is checked finely
RAISE_M = 0.015  # a tilt step that touches something is tried this much higher, ...
MAX_RAISE_M = 0.06  # ... up to this much
FLOW_TILT = math.radians(85.0)  # from this tilt on the drink may run out: lip over the opening, not raised
FLOW_RAISE_M = 0.015  # the most a step may be raised once the drink runs
OTHER_HAND = {"left_hand": "right_hand", "right_hand": "left_hand"}
JUMP_RAD = 0.6  # a larger joint change between two tilt steps is a branch flip, not a tilt
CHECK_RAD = 0.02  # joint spacing of the collision checks along the tilt
LIFTS_M = (LIFT_M, 0.05, 0.035)  # straight lifts off the table tried, the usual one first
CARRY_STEPS = 8  # IK waypoints of the straight carry to the pre-pour pose
TRIED_RAD = math.radians(10.0)  # a pour turned and tipped this near one that did not fill the cup counts as that one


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
        return np.asarray(spout.pose.xyz) + matrix_of(src.pose)[:, 0] * (spout.size[0] / 2)
    c = src.affordance("contain")
    if c is not None:
        return np.asarray(c.pose.xyz) + np.array([0.0, 0.0, c.size[2] / 2])
    return np.array([*src.pose.xyz[:2], src.box[1][2]])


@dataclass(frozen=True)
class TiltGeometry:
    """The held drink and its target, as the tilt needs them (world frame).

    :param op: the object's origin; :param r_obj: its orientation stood upright;
    :param lip_o: the lip in the object's frame; :param rel_p, rel_r: the tool pose in that frame;
    :param spout: unit horizontal direction from the object's axis to its lip (the pour direction);
    :param top: centre of the target's opening; :param reach: how far behind the lip its rim lies.
    """

    op: np.ndarray
    r_obj: np.ndarray
    lip_o: np.ndarray
    rel_p: np.ndarray
    rel_r: np.ndarray
    spout: np.ndarray
    height: float
    top: np.ndarray
    reach: float
    edge_o: np.ndarray = field(default_factory=lambda: np.zeros(3))  # half the spout's edge, along it (object frame)

    @staticmethod
    def of(src: ObjectMsg, lip_w: np.ndarray, top: np.ndarray, reach: float, tool: tuple) -> "TiltGeometry":
        """From the held object's message, its lip and the tool pose (all at the same moment).

        A drink may hang a little tipped in the hand; the tilt is measured from upright, so the
        object is first stood upright (the smallest rotation that does it) and its spout direction
        taken there: from its base the top of a tipped carton is off to one side by as much as
        its spout is.
        """
        op = np.asarray(src.pose.xyz, float)
        r_obj = matrix_of(src.pose)
        up = r_obj[:, 2]
        tip = math.acos(max(-1.0, min(1.0, float(up[2]))))
        if tip > 1e-6:
            r_obj = rot_axis(np.cross(up, [0.0, 0.0, 1.0]), tip) @ r_obj
        lip_o = matrix_of(src.pose).T @ (lip_w - op)
        d = r_obj @ np.array([lip_o[0], lip_o[1], 0.0])  # horizontal: r_obj's z is vertical now
        if np.linalg.norm(d) < 1e-3:  # no spout: pour over its rim towards the target
            d = np.asarray(top, float) - op
            d[2] = 0.0
        r_msg = matrix_of(src.pose)
        spout = src.affordance("pour")
        edge = np.array([0.0, spout.size[1] / 2, 0.0]) if spout is not None else np.zeros(3)
        return TiltGeometry(op, r_obj, lip_o, r_msg.T @ (np.asarray(tool[0]) - op), r_msg.T @ matrix_from_quat(tool[1]),
                            d / np.linalg.norm(d), src.box[1][2] - src.box[0][2], np.asarray(top, float), reach, edge)

    def pour_dir(self, turn: float) -> np.ndarray:
        """The horizontal direction the drink pours in once the object turns by ``turn``."""
        return rot_z(turn) @ self.spout

    def tool_at(self, turn: float, theta: float, lip: float, skew: float = 0.0) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Tool pose with the object turned by ``turn``, tipped by ``theta`` about its lip, the lip ``lip``
        above the opening plus the body's :func:`clearance`.

        ``skew`` turns the direction it tips in away from its spout: the wrist then rolls as much as
        it pitches (an arm that holds a carton from behind cannot pitch it far), and the drink leaves
        by the spout's corner.
        """
        d_t = rot_z(skew) @ self.pour_dir(turn)
        axis = np.cross([0.0, 0.0, 1.0], d_t)
        r_k = rot_axis(axis, theta) @ rot_z(turn) @ self.r_obj
        lip_k = self.top - d_t * POUR_BACK + np.array([0.0, 0.0, lip + clearance(theta, self.height, self.reach)])
        o_k = lip_k - r_k @ self.pivot(turn, skew)
        p = o_k + r_k @ self.rel_p
        return tuple(float(v) for v in p), quat_from_matrix(r_k @ self.rel_r)

    def pivot(self, turn: float, skew: float = 0.0) -> np.ndarray:
        """The point (object frame) the tilt turns about and holds over the pour point: the lip, or with
        a skew the corner of the spout's edge that the tilt lowers (the drink leaves there)."""
        if abs(skew) < 1e-9 or not self.edge_o.any():
            return self.lip_o
        d_t = rot_z(skew) @ self.pour_dir(turn)
        e_w = rot_z(turn) @ self.r_obj @ self.edge_o
        return self.lip_o + self.edge_o * (1.0 if float(np.dot(e_w, d_t)) > 0 else -1.0)


def tilts(n: int = TILT_STEPS) -> list[float]:
    """The tilt angles of the pour's waypoints, from :data:`PRE_TILT` to :data:`POUR_TILT`."""
    return [PRE_TILT + (POUR_TILT - PRE_TILT) * k / n for k in range(n + 1)]


def flow_weights(angles: Sequence[float]) -> list[float]:
    """Segment weights of a tilt through ``angles``: slower once the drink runs, so it leaves the spout
    gently (a fast stream overshoots the target's far rim)."""
    return [FLOW_SLOW if b > FLOW_TILT + 1e-9 else 1.0 for b in angles[1:]]


def pour_frames(src: ObjectMsg, lip_w: np.ndarray, top: np.ndarray, reach: float, turn: float, lip: float, tool: tuple,
                n: int = TILT_STEPS) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """Tool poses tilting ``src`` about its lip from :data:`PRE_TILT` to :data:`POUR_TILT` over ``top``.

    The object first turns by ``turn`` about the vertical, then tips about the horizontal axis that
    lowers its lip side; ``reach`` is how far behind the lip the target's rim lies.
    """
    geo = TiltGeometry.of(src, lip_w, top, reach, tool)
    return [geo.tool_at(turn, th, lip) for th in tilts(n)]


def steady(names: Sequence[str], path: Sequence[Sequence[float]], seconds: float, weights: Sequence[float] | None = None):
    """A trajectory through ``path`` at an even pace over ``seconds``: a pour must not stop and start.

    ``weights`` (one per segment) slow some segments down: each takes time in proportion to its
    joint change times its weight.
    """
    from stamp.sim.types import JointTrajectory

    lengths = [max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(path, path[1:])]
    if weights is not None:
        lengths = [dl * wt for dl, wt in zip(lengths, weights)]
    total = sum(lengths) or 1.0
    times = [0.0]
    for dl in lengths:
        times.append(times[-1] + seconds * dl / total)
    return JointTrajectory(tuple(names), tuple(times), tuple(tuple(q) for q in path))


def _free_segment(valid: Any, a: Sequence[float], b: Sequence[float]) -> bool:
    """``valid`` along the straight joint segment a -> b (b included, a not), every :data:`CHECK_RAD`.

    No saved state here (PyBullet's saveState costs ~10 ms with a drink's particles in the world):
    the caller puts the robot back with ``valid.set``.
    """
    n = max(1, int(math.ceil(max(abs(x - y) for x, y in zip(a, b)) / CHECK_RAD)))
    return all(valid(lerp(a, b, k / n)) for k in range(1, n + 1))


@dataclass(frozen=True)
class _Group:
    """The joints one candidate moves: the pouring arm (and the waist), and with the waist the other
    arm too, which keeps its hand where it is while the body leans (it would swing into what is
    on the table)."""

    names: tuple[str, ...]
    start: tuple[float, ...]  # after the lift
    now: tuple[float, ...]  # as the robot stands now
    valid: Any
    n_main: int  # how many of ``names`` the pouring hand's IK solves (waist and arm)
    other: str = ""  # the other hand, kept in place
    other_pose: tuple = ()


@dataclass
class _Search:
    """One pour search: the geometry, the hand and the joint groups with their validity functions."""

    ctx: Ctx
    rec: Recorder
    hand: str
    held: str
    geo: TiltGeometry
    half: float  # half the opening's width
    q_up: tuple[float, ...]  # the arm after the lift
    groups: dict[bool, _Group]

    def group(self, waist: bool) -> _Group:
        if waist not in self.groups:
            main = arm_joints(self.hand, waist)
            start = (self.ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(self.q_up)
            other = OTHER_HAND[self.hand] if waist else ""
            names = main + (arm_joints(other) if other else ())
            now = self.ctx.joint_positions(names)
            start += now[len(main):]
            pose = self.ctx.tool_pose(other) if other else ()
            self.groups[waist] = _Group(names, start, now, self.rec.watch(self.ctx.validity(names, held=[self.held])), len(main), other, pose)
        return self.groups[waist]

    def solve(self, g: _Group, pose: tuple, prev: tuple[float, ...], quick: bool, waist: bool) -> tuple[float, ...] | None:
        """The group's joints putting the tool at ``pose`` near ``prev`` (the other hand where it was), or None."""
        q = self.ctx.ik(self.hand, pose[0], pose[1], seeds=[prev[:g.n_main]], use_waist=waist, quick=quick)
        if q is None or not g.other:
            return q
        rest = prev[g.n_main:]
        g.valid.set(tuple(q) + tuple(rest))  # the waist where it will be: the other arm's IK starts from there
        qo = self.ctx.ik(g.other, g.other_pose[0], g.other_pose[1], seeds=[rest], quick=True)
        return tuple(q) + tuple(qo if qo is not None else rest)

    def lip_at(self, names: Sequence[str], q: Sequence[float], pivot: np.ndarray) -> np.ndarray:
        p, o = self.ctx.object_pose_at(self.held, self.hand, names, q)
        return np.asarray(p) + matrix_from_quat(o) @ pivot

    def flowing_ok(self, names: Sequence[str], q: Sequence[float], pivot: np.ndarray) -> bool:
        """While the drink runs: the lip (``pivot``) over the opening's inner part and above it.

        IK answers are good to 1 cm; that is enough to put the stream on the rim instead of in the cup.
        """
        lip = self.lip_at(names, q, pivot)
        return bool(np.linalg.norm(lip[:2] - self.geo.top[:2]) <= self.half - 0.008 and lip[2] > self.geo.top[2])

    def step(self, g: _Group, turn: float, th0: float, th: float, lip: float, prev: tuple[float, ...] | None,
             waist: bool, skew: float = 0.0) -> tuple[list[tuple[float, ...]] | None, bool]:
        """Waypoints from ``prev`` (tilted ``th0``) to tilt ``th`` with the lip ``lip`` up: (configs, reachable).

        A joint segment that touches something while both its ends are free gets a middle waypoint
        (joint interpolation strays from the arc about the lip); ``None`` with ``reachable`` True
        means collision, with False no IK (or a branch flip).
        """
        q = self.solve(g, self.geo.tool_at(turn, th, lip, skew), prev or g.start, prev is not None, waist)
        if q is None or (prev is not None and max(abs(a - b) for a, b in zip(q, prev)) > JUMP_RAD):
            return None, False
        if not g.valid(q):
            return None, True
        if prev is None or _free_segment(g.valid, prev, q):
            return [q], True
        mid = self.solve(g, self.geo.tool_at(turn, 0.5 * (th0 + th), lip, skew), prev, True, waist)
        if mid is not None and g.valid(mid) and _free_segment(g.valid, prev, mid) and _free_segment(g.valid, mid, q):
            return [mid, q], True
        return None, True

    def tilt(self, turn: float, lip: float, waist: bool, skew: float = 0.0) -> tuple[list[tuple[float, ...]] | None, list[float], str]:
        """The joint waypoints of the whole tilt for one candidate and their tilts, checked step by step,
        or (None, [], reason)."""
        g = self.group(waist)
        path: list[tuple[float, ...]] = []
        angles: list[float] = []
        raise_m = 0.0
        th0 = PRE_TILT
        try:
            for th in tilts():
                flowing = th >= FLOW_TILT - 1e-9
                while True:
                    got, reachable = self.step(g, turn, th0, th, lip + raise_m, path[-1] if path else None, waist, skew)
                    if got is not None:
                        break
                    if not reachable:
                        return None, [], NO_IK
                    raise_m += RAISE_M
                    if raise_m > (FLOW_RAISE_M if flowing else MAX_RAISE_M) + 1e-9:
                        return None, [], GOAL_COLLISION
                if flowing and not self.flowing_ok(g.names, got[-1], self.geo.pivot(turn, skew)):
                    return None, [], NO_IK
                path.extend(got)
                angles.extend([0.5 * (th0 + th), th][-len(got):])
                th0 = th
                raise_m = max(0.0, raise_m - RAISE_M)  # come down again as the body clears the rim
            return path, angles, ""
        finally:
            g.valid.set(g.now)  # the robot and the held drink back where they are


    def carry(self, g: _Group, goal: tuple[float, ...], waist: bool, valid: Any, n: int = CARRY_STEPS) -> list[tuple[float, ...]] | None:
        """The straight way to the pre-pour pose: the tool on a line (its turn slerped), the drink upright
        all along as ``valid`` demands; None if IK or a collision breaks it (OMPL then searches)."""
        a = self.ctx.tool_pose_at(self.hand, g.names, g.start)
        b = self.ctx.tool_pose_at(self.hand, g.names, goal)
        path = [g.start]
        try:
            for k in range(1, n):
                pose = (lerp(a[0], b[0], k / n), slerp(a[1], b[1], k / n))
                q = self.solve(g, pose, path[-1], True, waist)
                if q is None or max(abs(x - y) for x, y in zip(q, path[-1])) > JUMP_RAD:
                    return None
                path.append(q)
            path.append(goal)
            if max(abs(x - y) for x, y in zip(path[-1], path[-2])) > JUMP_RAD:
                return None
            ok = all(_free_segment(valid, p, q) for p, q in zip(path, path[1:]))
            return path if ok else None
        finally:
            valid.set(g.now)


@dataclass
class _Pour:
    """What a pour search starts from: the lift, the tilt search and the candidates (turn, skew, waist)."""

    hand: str
    held: str
    dest: ObjectMsg
    top: np.ndarray
    names: tuple[str, ...]
    lifted: list
    search: _Search
    cands: list[tuple[float, float, bool]]
    tilt_now: float


def _pour_setup(msg: BehaviorMessage, ctx: Ctx, rec: Recorder, baseline: bool = False) -> _Pour | MotionResult:
    """The lift and the tilt search of a pour from where the hand holds the drink now, or the failure."""
    hand, held = msg.hand or "left_hand", msg.held_object
    dest, src = msg.destination, msg.target_object
    if not held or src is None or src.name != held:
        return rec.fail(NOT_HELD)
    if dest is None:
        return rec.fail("no container to pour into", UNSUPPORTED, held)
    box = dest.affordance("contain")
    if box is None:
        return rec.fail(f"{dest.name} has no contain affordance", UNSUPPORTED, dest.name)
    lip_w = _lip_point(src)
    top = np.asarray(box.pose.xyz) + np.array([0.0, 0.0, box.size[2] / 2])
    half = 0.5 * min(box.size[0], box.size[1])
    # the target's rim (its wall around the contain box) lies this far behind the lip
    reach = half + 0.01 - POUR_BACK + RIM_MARGIN
    names = arm_joints(hand)
    lifted, rise = None, 0.0
    for rise in LIFTS_M:  # a carton taken high may meet the arm above it before the full lift
        lifted = lift_path(ctx, rec, msg, hand, names, held, rise)
        if lifted is not None:
            break
    if lifted is None:
        return rec.fail("cannot lift the object off its support", "blocked", held, hand)
    q_up = tuple(lifted[-1])
    with ctx.assume(names, q_up, {}):
        tool = ctx.tool_pose(hand)
    src_up = replace(src, pose=replace(src.pose, xyz=(src.pose.xyz[0], src.pose.xyz[1], src.pose.xyz[2] + rise)))
    geo = TiltGeometry.of(src_up, lip_w + np.array([0.0, 0.0, rise]), top, reach, tool)
    search = _Search(ctx, rec, hand, held, geo, half, q_up, {})
    # most natural first: the spout turned to face the target from where the hand holds the drink
    prefer = wrap_angle(yaw_of(top[:2] - np.asarray(tool[0][:2])) - yaw_of(geo.spout))
    turns = [prefer + math.radians(t) for t in TURNS_DEG]
    if baseline:
        turns.sort()
    tilt_now = math.acos(max(-1.0, min(1.0, math.cos(src.pose.rpy[0]) * math.cos(src.pose.rpy[1]))))
    cands = [(turn, math.radians(skew), waist) for turn in turns for skew in SKEWS_DEG for waist in (False, True)]
    # a pour carried out before that did not fill the cup is not repeated: another turn or tip is drawn
    done = [(float(t.get("turn", 0.0)), float(t.get("skew", 0.0))) for t in msg.tried if "turn" in t]
    cands = [c for c in cands if not any(abs(wrap_angle(c[0] - t)) < TRIED_RAD and abs(c[1] - k) < TRIED_RAD for t, k in done)]
    return _Pour(hand, held, dest, top, names, lifted, search, cands, tilt_now)


def pour_feasible(msg: BehaviorMessage, ctx: Ctx, rec: Recorder, tries: int = 8) -> bool:
    """Whether the pour of ``msg`` has a free, reachable tilt from where the hand holds the drink now,
    among its first ``tries`` candidates (the tilt only, no path to it): a grasp's look-ahead."""
    got = _pour_setup(msg, ctx, rec)
    if isinstance(got, MotionResult):
        return False
    for turn, skew, waist in got.cands[:tries]:
        for lip in LIP_HEIGHTS:
            tilt, _, why = got.search.tilt(turn, lip, waist, skew)
            if tilt is not None:
                return True
            if why == NO_IK:
                break
    return False


def pour_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Bring the held drink's lip over the target's contain box and tilt it there, then tilt back."""
    rec = Recorder("PourObject", opts)
    got = _pour_setup(msg, ctx, rec, baseline)
    if isinstance(got, MotionResult):
        return got
    hand, held, dest, top, names, lifted, search = got.hand, got.held, got.dest, got.top, got.names, got.lifted, got.search
    reason = NO_IK
    lift_step = timed(ctx, names, lifted, slow=SLOW)
    tilt_now = got.tilt_now
    cands = got.cands
    for turn, skew, waist in cands:  # the waist adds the reach a pour over the target may need
        for lip in LIP_HEIGHTS:
            rec.candidates += 1
            tilt, angles, why = search.tilt(turn, lip, waist, skew)
            if tilt is None:
                reason = why if why != NO_IK or reason == NO_IK else reason
                if why == NO_IK:
                    break  # out of reach: higher will not help
                continue
            g = search.group(waist)
            jn, start = g.names, g.start
            upright = ctx.validity(jn, held=[held], max_tilt=tilt_now + CARRY_TILT)
            way = None if baseline else search.carry(g, tilt[0], waist, upright)
            rec.watch(upright)
            if way is None:  # the straight way is blocked: search
                res = plan_path(ctx, rec, jn, upright, start, [tilt[0]])
                if not res.ok:
                    reason = res.reason
                    continue
                way = list(res.path)
            steps = [lift_step, timed(ctx, jn, way, slow=ARM_SPEED),
                     Step("move", steady(jn, tilt, POUR_TILT_S, flow_weights(angles))), Step("wait", seconds=POUR_WAIT_S),
                     timed(ctx, jn, list(reversed(tilt)), slow=SLOW)]
            return rec.done(steps, pour_point=tuple(float(v) for v in top), into=dest.name, turn=float(turn), lip=lip,
                            waist=waist, skew=float(skew), joints=jn)
    return rec.fail(reason, subject=dest.name, hand=hand)
