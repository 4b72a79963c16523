"""The behavior manager: a behavior message in, a planned motion out; and its execution in the World.

:class:`BehaviorManager` owns the link to the simulated robot (:class:`SimContext`, the behaviors'
:class:`~planner.motion.plan_util.Ctx`), picks the behavior module the message names, and runs it
with seeded options. :func:`world_view` reads the plain perception data a message is built from.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import replace
from typing import Any, Iterator, Mapping, Sequence

from planner.motion.behaviors import get_behavior
from planner.motion.message import HELD_OFF_CENTRE, AffordanceMsg, BehaviorMessage, ObjectMsg, Pose6D, WorldView
from planner.motion.ompl_backend import JointSpace, PlanOptions
from planner.motion.plan_util import MotionResult
from sim.collision import make_validity_fn
from sim.types import ARM_JOINTS, FINGER_JOINTS, TOOL_LINKS, WAIST_JOINTS, ExecResult

FOOTPRINT_HEIGHT = 0.35  # m: a link starting above this passes over the robot's base (a person's held-out arm)
IK_SPREAD = 2  # spread seed postures tried after the given seeds and the current pose
IK_STALLED_M = 0.03  # an IK seed still this far from the target after three rounds, and not closing in, is given up

Config = tuple[float, ...]


def _rpy(q: Sequence[float]) -> tuple[float, float, float]:
    x, y, z, w = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return (roll, pitch, yaw)


def world_view(world: Any) -> WorldView:
    """Perception as plain data (world frame): object poses, boxes, affordances, hands, doors."""
    c = world.client
    objects: dict[str, ObjectMsg] = {}
    person_hands: dict[str, dict[str, tuple[float, float, float]]] = {}
    extended: dict[str, str] = {}
    door_angles: dict[str, float] = {}
    for name, b in world.bodies.items():
        pos, orn = world.body_pose(name)
        lo, hi = [1e9] * 3, [-1e9] * 3
        flo, fhi = [1e9] * 2, [-1e9] * 2  # the floor footprint: links that reach down to the base's height
        for link in range(-1, c.getNumJoints(b.id)):
            a0, a1 = c.getAABB(b.id, link)
            lo = [min(u, v) for u, v in zip(lo, a0)]
            hi = [max(u, v) for u, v in zip(hi, a1)]
            if a0[2] < FOOTPRINT_HEIGHT:
                flo = [min(u, v) for u, v in zip(flo, a0[:2])]
                fhi = [max(u, v) for u, v in zip(fhi, a1[:2])]
        footprint = (flo[0], flo[1], fhi[0], fhi[1]) if flo[0] < 1e9 else None
        affs = []
        for a in b.spec.affordances:
            p, q, size = world.affordance_world(name, a.name)
            affs.append(AffordanceMsg(a.name, a.kind, Pose6D(tuple(p), _rpy(q)), tuple(size)))  # type: ignore[arg-type]
        hinge = None
        angle = None
        for part, j in b.revolute.items():
            spec = next(p for p in b.spec.parts if p.name == part)
            if spec.side:  # a person's arm: its hand is what matters
                continue
            ls = c.getLinkState(b.id, j, computeForwardKinematics=True)
            m = c.getMatrixFromQuaternion(ls[5])
            ax = spec.joint.axis if spec.joint else (0, 0, 1)
            axis = tuple(m[3 * r] * ax[0] + m[3 * r + 1] * ax[1] + m[3 * r + 2] * ax[2] for r in range(3))
            hinge = (tuple(ls[4]), axis)
            angle = float(c.getJointState(b.id, j)[0])
            door_angles[name] = angle
        for part in b.spec.parts:  # a person's hand: a sided part rigidly attached to its arm
            if part.side and part.joint is not None and part.name not in b.revolute:
                fp, fq = world.part_frame(name, part.name)
                hp = c.multiplyTransforms(fp, fq, part.pose.xyz, (0, 0, 0, 1))[0]
                person_hands.setdefault(name, {})[part.side] = tuple(hp)  # type: ignore[assignment]
        for part, j in b.revolute.items():  # an arm held out: its joint nearer the upper (extended) limit
            spec = next(p for p in b.spec.parts if p.name == part)
            if spec.side and spec.joint is not None:
                mid = 0.5 * (spec.joint.lower + spec.joint.upper)
                if c.getJointState(b.id, j)[0] > mid + 1e-6 and spec.joint.upper > spec.joint.initial:
                    extended[name] = spec.side
        objects[name] = ObjectMsg(name, Pose6D(tuple(pos), _rpy(orn)), (tuple(lo), tuple(hi)), tuple(affs),  # type: ignore[arg-type]
                                  static=b.spec.mass == 0.0, hinge=hinge, door_angle=angle,  # type: ignore[arg-type]
                                  footprint=footprint)
    tools = {h: Pose6D(tuple(world.tool_pose(h)[0]), _rpy(world.tool_pose(h)[1])) for h in TOOL_LINKS}  # type: ignore[arg-type]
    holding = {h: world.held_by(h) for h in TOOL_LINKS if world.held_by(h)}
    base = world.robot.base_pose()
    reach = {name: world.person_reach(name) for name in person_hands}
    arc = {name: {side: tuple(pts) for side, pts in world.person_arm_arc(name).items()} for name in person_hands}
    return WorldView(objects, tuple(base), tools, holding, person_hands, extended, door_angles, reach, arc)  # type: ignore[arg-type]


def _offered_part(world: Any, held: str, hands: Sequence[str]) -> tuple[float, ...]:
    """Where the person takes ``held``: its grasp part farthest from the robot's hands when they hold
    it far from its middle (a tray's other handle), else the object's frame."""
    tools = [world.tool_pose(h)[0] for h in hands]
    frame = world.body_pose(held)[0]
    if min(math.dist(t[:2], frame[:2]) for t in tools) <= HELD_OFF_CENTRE:
        return tuple(frame)
    parts = [world.affordance_world(held, a.name)[0] for a in world.built(held).spec.affordances if a.kind == "grasp"]
    far = max(parts, key=lambda p: min(math.dist(p, t) for t in tools), default=None)
    return tuple(far) if far is not None and min(math.dist(far, t) for t in tools) > 2 * HELD_OFF_CENTRE else tuple(frame)


class SimContext:
    """The behaviors' view of the simulated robot (IK, FK, joint data, validity functions)."""

    def __init__(self, world: Any) -> None:
        self.world = world
        self.robot = world.robot
        self._assumed: dict[str, str] = {}
        self._reaches: dict[str, float] = {}

    def joint_positions(self, names: Sequence[str]) -> Config:
        return self.robot.joint_positions(names)

    def space(self, names: Sequence[str]) -> JointSpace:
        lims = [self.robot.limits[n] for n in names]
        return JointSpace(tuple(names), tuple(lo for lo, _ in lims), tuple(hi for _, hi in lims))

    def velocity(self, names: Sequence[str]) -> Config:
        return tuple(self.robot.max_velocity[n] for n in names)

    def home(self, names: Sequence[str]) -> Config:
        home = dict(zip(self.robot.home_names(), self.robot.home_values()))
        return tuple(home.get(n, 0.0) for n in names)

    def ik(self, hand: str, pos: Sequence[float], orn: Sequence[float] | None, seeds: Sequence[Sequence[float]] = (),
           use_waist: bool = False, quick: bool = False) -> Config | None:
        """Arm (and waist) values reaching a tool pose within 1 cm and 10 degrees, or None.

        Like ``sim.robot.Robot.ik`` (damped least squares, other joints frozen, answers verified by
        forward kinematics) but cheaper on failure: a target beyond the arm's reach is refused at
        once, and only the given seeds, the current pose and a few spread postures are tried.
        """
        chain = (list(WAIST_JOINTS) if use_waist else []) + list(ARM_JOINTS[hand])
        shoulder = self.world.link_pose(f"{hand.split('_')[0]}_shoulder")[0]
        if math.dist(shoulder, pos) > self._reach(hand) + (0.15 if use_waist else 0.0):
            return None
        r = self.robot
        c = self.world.client
        movable = r.movable
        damping = [0.05 if n in chain else 100.0 for n in movable]
        col = {n: k for k, n in enumerate(movable)}
        saved = r.joint_positions(movable)
        link = r.tool_link(hand)
        tries = [*[tuple(s)[-len(chain):] for s in seeds if len(s) >= len(chain)], r.joint_positions(chain),
                 *([] if quick else r._builtin_seeds(chain)[:IK_SPREAD])]
        try:
            for seed in tries:
                r.set_joint_positions(chain, seed)
                prev = math.inf
                for it in range(8):
                    # no null-space limits: with them PyBullet pulls toward restPoses and stalls short of the target
                    kw: dict[str, Any] = dict(jointDamping=damping, maxNumIterations=60, residualThreshold=1e-5)
                    args = (r.id, link, list(pos)) + ((list(orn),) if orn is not None else ())
                    sol = c.calculateInverseKinematics(*args, **kw)
                    q = tuple(min(max(sol[col[n]], r.limits[n][0]), r.limits[n][1]) for n in chain)
                    r.set_joint_positions(chain, q)
                    if r._reached(link, pos, orn, 0.003, math.radians(3.0)):
                        break
                    err = math.dist(r.link_pose(link)[0], pos)
                    if it >= 2 and err > IK_STALLED_M and err > 0.8 * prev:
                        break  # stuck well short of the target (a joint at its limit): this seed will not get there
                    prev = err
                if r._reached(link, pos, orn, 0.01, math.radians(10.0)):
                    return r.joint_positions(chain)
            return None
        finally:
            r.set_joint_positions(movable, saved)

    def _reach(self, hand: str) -> float:
        if hand not in self._reaches:
            names = ARM_JOINTS[hand]
            saved = self.robot.joint_positions(names)
            self.robot.set_joint_positions(names, [0.0] * len(names))  # the arm hangs straight: full length
            side = hand.split("_")[0]
            self._reaches[hand] = math.dist(self.world.link_pose(f"{side}_shoulder")[0], self.world.tool_pose(hand)[0]) + 0.02
            self.robot.set_joint_positions(names, saved)
        return self._reaches[hand]

    def tool_pose(self, hand: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self.world.tool_pose(hand)

    def shoulder(self, hand: str) -> tuple[float, ...]:
        return self.world.link_pose(f"{hand.split('_')[0]}_shoulder")[0]

    def tool_pose_at(self, hand: str, names: Sequence[str], q: Sequence[float]) -> tuple[tuple[float, ...], tuple[float, ...]]:
        saved = self.robot.joint_positions(names)
        self.robot.set_joint_positions(names, q)
        try:
            return self.world.tool_pose(hand)
        finally:
            self.robot.set_joint_positions(names, saved)

    def object_pose_at(self, name: str, hand: str, names: Sequence[str], q: Sequence[float]) -> tuple[tuple[float, ...], tuple[float, ...]]:
        c = self.world.client
        tp, tq = self.world.tool_pose(hand)
        op, oq = self.world.body_pose(name)
        rel = c.multiplyTransforms(*c.invertTransform(tp, tq), op, oq)
        at = self.tool_pose_at(hand, names, q)
        return c.multiplyTransforms(at[0], at[1], rel[0], rel[1])

    def validity(self, names: Sequence[str], held: Sequence[str] = (), ignore: Sequence[str] = (),
                 hands_touching: Sequence[str] = (), max_tilt: float | None = None, margin: float = 0.0) -> Any:
        return make_validity_fn(self.world, names, held=list(held), ignore=ignore, hands=self._assumed or None,
                                touching_hands=hands_touching, max_tilt=max_tilt, margin=margin)

    @contextlib.contextmanager
    def assume(self, names: Sequence[str], q: Sequence[float], holding: Mapping[str, str]) -> Iterator[None]:
        """Plan as if the arm were at ``q`` holding ``holding`` (object -> hand); the world is restored after."""
        c = self.world.client
        sid = c.saveState()
        saved = dict(self._assumed)
        self.robot.set_joint_positions(names, q)
        self._assumed = dict(holding)
        try:
            yield
        finally:
            self._assumed = saved
            c.restoreState(sid)
            c.removeState(sid)


class BehaviorManager:
    """Plans a behavior message with its behavior module, and executes the result in the World.

    :param world: the ``sim.world.World`` the robot lives in.
    :param options: planner options (seed, time limit per query, resolution, simplification).
    :param baseline: plain OMPL (no straight-line try, no candidate ordering) for comparisons.
    """

    def __init__(self, world: Any, options: PlanOptions | None = None, baseline: bool = False) -> None:
        self.world = world
        self.ctx = SimContext(world)
        self.options = options or PlanOptions()
        self.baseline = baseline
        if baseline:
            self.options = replace(self.options, straight_first=False)

    def plan(self, msg: BehaviorMessage, seed: int | None = None) -> MotionResult:
        """Plan ``msg``; the world is the same afterwards. Failures are results with a reason."""
        opts = self.options if seed is None else replace(self.options, seed=seed)
        behavior = get_behavior(msg.behavior)
        sid = self.world.client.saveState()
        try:
            return behavior(msg, self.ctx, opts, self.baseline)
        finally:
            self.world.client.restoreState(sid)
            self.world.client.removeState(sid)
            self.world.robot.hold_current()

    def execute(self, result: MotionResult) -> ExecResult:
        """Run the planned steps in the World: trajectories, gripper motions, waits."""
        if not result.ok:
            return ExecResult(False, 0.0, result.reason)
        total = 0.0
        notes = []
        for step in result.steps:
            if step.kind == "move" and step.trajectory is not None:
                r = self.world.follow(step.trajectory)
            elif step.kind == "close_hand":
                r = self.world.close_hand(step.hand)
            elif step.kind == "open_hand":
                r = self.world.open_hand(step.hand)
            elif step.kind == "handover":
                r = self.handover(str(result.details.get("person", "")), step.hand.split(","))
            else:
                t0 = self.world.sim_time
                self.world.step_seconds(step.seconds)
                r = ExecResult(True, self.world.sim_time - t0)
            total += r.sim_time
            if r.message:
                notes.append(r.message)
            if not r.ok:
                return ExecResult(False, total, r.message)
        return ExecResult(True, total, "; ".join(notes))

    def handover(self, person: str, hands: Sequence[str]) -> ExecResult:
        """The person takes what ``hands`` hold: holds out the nearer hand, takes it; then the grippers open."""
        w = self.world
        held = next((w.held_by(h) for h in hands if w.held_by(h)), None)
        if held is None:
            return ExecResult(False, 0.0, "nothing to hand over: the hand holds nothing")
        if person not in w.bodies:
            return ExecResult(False, 0.0, f"no person to hand {held} to")
        reach = w.person_reach(person)
        if not reach:
            return ExecResult(False, 0.0, f"{person} has no hand to take {held} with")
        centre = _offered_part(w, held, hands)
        side = min(sorted(reach), key=lambda s: math.dist(reach[s], centre))  # the hand nearer the object
        w.person_reach_to(person, side, centre, avoid=held)  # the person reaches out for it
        t0 = w.sim_time
        if w.person_take(person, held) is None:
            return ExecResult(False, w.sim_time - t0, f"the person could not take {held}")
        total = 0.0
        for h in hands:
            r = w.open_hand(h)
            total += r.sim_time
            if not r.ok:
                return ExecResult(False, total, r.message)
        return ExecResult(True, total, "")

    def finger_joints(self, hand: str) -> tuple[str, ...]:
        return FINGER_JOINTS[hand]
