"""The simulator's planning interface: what the behavior manager may ask of the simulated robot.

:class:`PlanningScene` answers kinematic and geometric queries on a :class:`~stamp.sim.world.World`
without stepping its physics: joint values and limits, forward and inverse kinematics, validity
functions over joint groups (``stamp.sim.collision``), the gripper's shape, and "what if" contexts that
put the arm, a held object or another object somewhere for the duration of a check and put
everything back afterwards. The planner calls these methods only; PyBullet stays inside ``sim``.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any, Iterator, Mapping, Sequence

from stamp.sim import bullet
from stamp.sim.collision import ValidityFn, make_validity_fn
from stamp.sim.kinematics import Chain
from stamp.sim.robot import pose_within
from stamp.sim.types import ARM_JOINTS, TOOL_LINKS, WAIST_JOINTS, HandGeometry, Pose7

MANY_SEEDS = 6  # the robot's seed postures each pose of ik_many starts from (besides the posture now)
IK_SPREAD = 2  # spread seed postures tried after the given seeds and the current pose
IK_STALLED_M = 0.03  # an IK seed still this far from the target after three rounds, and not closing in, is given up
WAIST_REACH_M = 0.15  # the waist adds about this much to an arm's reach
IK_POS_TOL_M = 0.01  # an IK answer's tool within this of the pose, and within IK_TURN_TOL_RAD (unless told otherwise)
IK_TURN_TOL_RAD = math.radians(10.0)
IK_MEMO = 8192  # IK seeds' ends a scene keeps (then it starts afresh): planning asks the same pose from the same posture often

Config = tuple[float, ...]


def _floats(v: Sequence[float]) -> Config:
    return tuple(float(x) for x in v)


def _distinct(seeds: Sequence[Config]) -> list[Config]:
    """The seeds without repeats, in order: a seed met before ends where it did (the solvers are deterministic)."""
    out: list[Config] = []
    for s in seeds:
        if not any(max(abs(a - b) for a, b in zip(s, t)) < 1e-9 for t in out):
            out.append(tuple(s))
    return out


class PlanningScene:
    """Kinematic and collision queries on a world's robot, for planning (no physics steps).

    :param world: the :class:`stamp.sim.world.World` the robot lives in.
    """

    def __init__(self, world: Any, judge: Any = None) -> None:
        self.world = world
        self.robot = world.robot
        self.judge = judge  # poses -> the states the rules infer with objects there (None: no knowledge to ask)
        self._assumed: dict[str, str] = {}
        self._reaches: dict[str, float] = {}
        self._wrists: dict[str, tuple[float, Config]] = {}
        self._hands: dict[str, HandGeometry] = {}
        self._chains: dict[tuple[str, bool], Chain] = {}
        self._ik_memo: dict[tuple[Any, ...], tuple[Config, tuple[Any, Any]]] = {}
        self.ik_memo_hits = 0

    # --- joints ---------------------------------------------------------------------------------
    def joint_positions(self, names: Sequence[str]) -> Config:
        return self.robot.joint_positions(names)

    def limits(self, names: Sequence[str]) -> tuple[Config, Config]:
        """Lower and upper limits of the named joints."""
        lims = [self.robot.limits[n] for n in names]
        return tuple(lo for lo, _ in lims), tuple(hi for _, hi in lims)

    def velocity(self, names: Sequence[str]) -> Config:
        return tuple(self.robot.max_velocity[n] for n in names)

    def home(self, names: Sequence[str]) -> Config:
        home = dict(zip(self.robot.home_names(), self.robot.home_values()))
        return tuple(home.get(n, 0.0) for n in names)

    # --- kinematics -----------------------------------------------------------------------------
    def tool_pose(self, hand: str) -> Pose7:
        return self.world.tool_pose(hand)

    def shoulder(self, hand: str) -> tuple[float, ...]:
        return self.world.link_pose(f"{hand.split('_')[0]}_shoulder")[0]

    def tool_pose_at(self, hand: str, names: Sequence[str], q: Sequence[float]) -> Pose7:
        saved = self.robot.joint_positions(names)
        self.robot.set_joint_positions(names, q)
        try:
            return self.world.tool_pose(hand)
        finally:
            self.robot.set_joint_positions(names, saved)

    def object_pose_at(self, name: str, hand: str, names: Sequence[str], q: Sequence[float]) -> Pose7:
        """Where ``name``, held rigidly by ``hand`` as it is now, would be with the joints at ``q``."""
        tp, tq = self.world.tool_pose(hand)
        op, oq = self.world.body_pose(name)
        rel = bullet.multiply(*bullet.invert(tp, tq), op, oq)
        at = self.tool_pose_at(hand, names, q)
        return bullet.multiply(at[0], at[1], rel[0], rel[1])

    def reach(self, hand: str) -> float:
        """How far the tool point gets from the shoulder (the arm straight)."""
        self._arm_lengths(hand)
        return self._reaches[hand]

    def _arm_lengths(self, hand: str) -> tuple[float, Config]:
        """The tool's reach from the shoulder and the wrist's (the last arm joint's origin), the arm
        straight, and where the wrist is in the tool's frame (fixed: nothing moves between them)."""
        if hand not in self._wrists:
            names = ARM_JOINTS[hand]
            saved = self.robot.joint_positions(names)
            self.robot.set_joint_positions(names, [0.0] * len(names))  # the arm hangs straight: full length
            try:
                shoulder = self.shoulder(hand)
                tp, tq = self.world.tool_pose(hand)
                self._reaches[hand] = math.dist(shoulder, tp) + 0.02
                wrist = self.robot.link_pose(self.robot.joint_index[names[-1]])[0]
                at = bullet.multiply(*bullet.invert(tp, tq), wrist, (0.0, 0.0, 0.0, 1.0))[0]
                self._wrists[hand] = (math.dist(shoulder, wrist) + 0.005, tuple(at))
            finally:
                self.robot.set_joint_positions(names, saved)
        return self._wrists[hand]

    def beyond_reach(self, hand: str, pos: Sequence[float], orn: Sequence[float] | None, use_waist: bool = False,
                     turn_tol: float | None = None, pos_tol: float | None = None) -> bool:
        """Whether the tool cannot be put at the pose within the tolerances: the tool point beyond the arm's
        reach (with the waist: beyond what it adds, about), or, for a pose with a turn and the waist as it
        is, the wrist it implies beyond the wrist's reach. The wrist test is exact: it turns down no pose
        that has an answer (a pose it passes may still have none)."""
        shoulder = self.shoulder(hand)
        if math.dist(shoulder, pos) > self.reach(hand) + (WAIST_REACH_M if use_waist else 0.0):
            return True
        if orn is None or use_waist:
            return False
        wrist_reach, at = self._arm_lengths(hand)
        wrist = bullet.multiply(tuple(pos), tuple(orn), at, (0.0, 0.0, 0.0, 1.0))[0]
        # a tool within pos_tol and turn_tol of the pose has its wrist within this of ``wrist``
        slack = (IK_POS_TOL_M if pos_tol is None else pos_tol) + math.hypot(*at) * (IK_TURN_TOL_RAD if turn_tol is None else turn_tol)
        return math.dist(shoulder, wrist) > wrist_reach + slack

    def hand_geometry(self, hand: str) -> HandGeometry:
        """The gripper's palm and open finger pads in its tool frame (read off the robot model once)."""
        if hand not in self._hands:
            self._hands[hand] = self.robot.hand_geometry(hand)
        return self._hands[hand]

    def ik(self, hand: str, pos: Sequence[float], orn: Sequence[float] | None, seeds: Sequence[Sequence[float]] = (),
           use_waist: bool = False, quick: bool = False, avoid: Sequence[Sequence[float]] = (),
           turn_tol: float | None = None, pos_tol: float | None = None) -> Config | None:
        """Arm (and waist) values reaching a tool pose within 1 cm and 10 degrees (``pos_tol``, m, and
        ``turn_tol``, rad: other bounds; a seed that ends outside them gives way to the next), or None.

        Damped least squares (other joints frozen, answers verified by forward kinematics), cheap on
        failure: a target beyond the arm's reach, or whose wrist lies beyond the wrist's
        (:meth:`beyond_reach`), is refused at once, and only the given seeds, the current pose and
        (unless ``quick``) a few spread postures are tried. Where a seed ended is kept for the same
        robot posture: asked again, it is not solved again. An answer within 0.35 rad (every joint) of
        one in ``avoid`` is passed over: the caller wants another solution.
        """
        chain = (list(WAIST_JOINTS) if use_waist else []) + list(ARM_JOINTS[hand])
        if self.beyond_reach(hand, pos, orn, use_waist, turn_tol, pos_tol):
            return None
        return self._solve_ik(hand, chain, pos, orn, seeds, quick, avoid, turn_tol, pos_tol)

    def _solve_ik(self, hand: str, chain: list[str], pos: Sequence[float], orn: Sequence[float] | None,
                  seeds: Sequence[Sequence[float]], quick: bool, avoid: Sequence[Sequence[float]],
                  turn_tol: float | None, pos_tol: float | None) -> Config | None:
        r = self.robot
        c = self.world.client
        movable = r.movable
        damping = [0.05 if n in chain else 100.0 for n in movable]
        col = {n: k for k, n in enumerate(movable)}
        saved = r.joint_positions(chain)  # IK itself moves no joint; only the chain is set while solving
        link = r.tool_link(hand)
        ptol = IK_POS_TOL_M if pos_tol is None else pos_tol
        ttol = IK_TURN_TOL_RAD if turn_tol is None else turn_tol
        # IK is kinematics alone: from the same seed, with the rest of the robot (base, other joints) posed
        # the same, a pose ends where it ended before. Look-aheads ask again for each scene they imagine,
        # and a quick try's seeds come again in the full one.
        in_chain = set(chain)
        rest = (tuple(v for n, v in zip(movable, r.joint_positions(movable)) if n not in in_chain),
                c.getBasePositionAndOrientation(r.id))
        target = (hand, len(chain), _floats(pos), None if orn is None else _floats(orn))
        # the given seeds, the posture now, the home posture (arms forward-down: where most grasps start
        # from), then (unless quick) a few spread postures
        tries = _distinct([*[tuple(s)[-len(chain):] for s in seeds if len(s) >= len(chain)], saved,
                           *r.builtin_seeds(chain)[:1 if quick else 1 + IK_SPREAD + (2 if avoid else 0)]])
        try:
            for seed in tries:
                key = (target, _floats(seed), rest)
                end = self._ik_memo.get(key)
                if end is None:
                    end = self._from_seed(chain, link, pos, orn, seed, damping, col)
                    if len(self._ik_memo) >= IK_MEMO:
                        self._ik_memo.clear()
                    self._ik_memo[key] = end
                else:
                    self.ik_memo_hits += 1
                q, (p, o) = end
                if pose_within(p, o, pos, orn, ptol, ttol):
                    if any(max(abs(a - b) for a, b in zip(q, f)) <= 0.35 for f in avoid):
                        continue
                    return q
            return None
        finally:
            r.set_joint_positions(chain, saved)

    def _from_seed(self, chain: list[str], link: int, pos: Sequence[float], orn: Sequence[float] | None, seed: Config,
                   damping: list[float], col: dict[str, int]) -> tuple[Config, tuple[Any, Any]]:
        """Where PyBullet's IK takes the chain from ``seed`` (rounds of 60 iterations until within 3 mm and 3
        degrees, or stalled), and the tool link's pose there."""
        r = self.robot
        c = self.world.client
        r.set_joint_positions(chain, seed)
        prev = math.inf
        for it in range(8):
            # no null-space limits: with them PyBullet pulls toward restPoses and stalls short of the target
            kw: dict[str, Any] = dict(jointDamping=damping, maxNumIterations=60, residualThreshold=1e-5)
            args = (r.id, link, list(pos)) + ((list(orn),) if orn is not None else ())
            sol = c.calculateInverseKinematics(*args, **kw)
            q = tuple(min(max(sol[col[n]], r.limits[n][0]), r.limits[n][1]) for n in chain)
            r.set_joint_positions(chain, q)
            if r.reached(link, pos, orn, 0.003, math.radians(3.0)):
                break
            err = math.dist(r.link_pose(link)[0], pos)
            if it >= 2 and err > IK_STALLED_M and err > 0.8 * prev:
                break  # stuck well short of the target (a joint at its limit): this seed will not get there
            prev = err
        return r.joint_positions(chain), r.link_pose(link)

    def ik_many(self, hand: str, poses: Sequence[tuple[Sequence[float], Sequence[float] | None]], use_waist: bool = False,
                turn_tol: float | None = None, pos_tol: float | None = None) -> list[Config | None]:
        """Arm (and waist) values for each tool pose of ``poses`` (within :meth:`ik`'s tolerances), or None
        for a pose with none found: all poses solved at once (:class:`stamp.sim.kinematics.Chain`), each
        from the posture now, the home posture and the spread postures; every answer checked by
        forward kinematics. For a look-ahead over many poses, most out of reach: a pose that has no
        solution costs a small part of what :meth:`ik` spends on it."""
        chain = (list(WAIST_JOINTS) if use_waist else []) + list(ARM_JOINTS[hand])
        r = self.robot
        key = (hand, use_waist)
        if key not in self._chains:
            lims = [r.limits[n] for n in chain]
            self._chains[key] = Chain(self.world.client, r.id, [r.joint_index[n] for n in chain], r.tool_link(hand),
                                      [lo for lo, _ in lims], [hi for _, hi in lims])
        model = self._chains[key]
        out: list[Config | None] = [None] * len(poses)
        within = [k for k, (p, o) in enumerate(poses) if not self.beyond_reach(hand, p, o, use_waist, turn_tol, pos_tol)]
        seeds = _distinct([r.joint_positions(chain), *r.builtin_seeds(chain)[:MANY_SEEDS]])
        saved = r.joint_positions(chain)
        link = r.tool_link(hand)
        ptol = IK_POS_TOL_M if pos_tol is None else pos_tol
        ttol = IK_TURN_TOL_RAD if turn_tol is None else turn_tol
        try:
            for todo in ([k for k in within if poses[k][1] is not None], [k for k in within if poses[k][1] is None]):
                if not todo:
                    continue  # (poses with a turn and poses of a position alone are solved apart)
                ends, dist, turn = model.solve([poses[k] for k in todo], seeds)
                for k, qs, ds, ts in zip(todo, ends, dist, turn):
                    for q, d, t in zip(qs, ds, ts):
                        if d > ptol or t > ttol:
                            continue  # the model is off PyBullet's kinematics by far less than this
                        r.set_joint_positions(chain, q)
                        if r.reached(link, poses[k][0], poses[k][1], ptol, ttol):
                            out[k] = tuple(float(v) for v in q)
                            break
        finally:
            r.set_joint_positions(chain, saved)
        return out

    @contextlib.contextmanager
    def snapshot(self) -> Iterator[None]:
        """Plan freely inside: the world (robot, objects, grasps' bodies) is as before afterwards."""
        c = self.world.client
        sid = c.saveState()
        try:
            yield
        finally:
            c.restoreState(sid)
            c.removeState(sid)
            self.robot.hold_current()

    def states_if(self, poses: Mapping[str, Pose7]) -> frozenset[str] | None:
        """The states the knowledge manager would infer with scene objects at ``poses`` (None: there is no
        knowledge manager to ask, the geometry alone decides)."""
        if self.judge is None:
            return None
        with self.moved(poses):
            percepts = [str(f) for f in self.world.perceive().facts]
        return frozenset(self.judge(percepts))

    # --- what the robot holds -------------------------------------------------------------------
    def held_by(self, hand: str) -> str | None:
        """The scene object a robot hand holds now (None if empty)."""
        return self.world.held_by(hand)

    def holding(self) -> dict[str, str]:
        """Robot hand -> the object it holds."""
        return {h: o for h in TOOL_LINKS if (o := self.world.held_by(h))}

    # --- collision checking ---------------------------------------------------------------------
    def validity(self, names: Sequence[str], held: Sequence[str] = (), ignore: Sequence[str] = (),
                 hands_touching: Sequence[str] = (), max_tilt: float | None = None, margin: float = 0.0,
                 graze: Mapping[str, float] | None = None, clear: Mapping[str, float] | None = None) -> ValidityFn:
        """A validity function over the joints ``names`` (see :func:`stamp.sim.collision.make_validity_fn`);
        objects planned as held (:meth:`assume`) move with their hands."""
        return make_validity_fn(self.world, names, held=list(held), ignore=ignore, hands=self._assumed or None,
                                touching_hands=hands_touching, max_tilt=max_tilt, margin=margin, graze=graze,
                                clear=clear)

    @contextlib.contextmanager
    def assume(self, names: Sequence[str], q: Sequence[float], holding: Mapping[str, str]) -> Iterator[None]:
        """Plan as if the joints were at ``q`` and ``holding`` (object -> hand) were held; restored after."""
        c = self.world.client
        sid = c.saveState()
        saved = dict(self._assumed)
        self.world.set_joint_positions(names, q)  # what the hands hold now comes along
        self._assumed = {**saved, **holding}
        try:
            yield
        finally:
            self._assumed = saved
            c.restoreState(sid)
            c.removeState(sid)

    def door_sweep(self, name: str, angles: Sequence[float], hand: str = "") -> str:
        """The first scene body the door leaf of ``name`` meets at any of ``angles`` (rad), "" if none
        (what stands in the container or beside it in the leaf's way)."""
        w = self.world
        b = w.built(name)
        j = w.door_joint(name)
        if j is None:
            return ""
        from stamp.sim.collision import subtree

        links = subtree(w.client, b.id, j)
        others = [(n, o.id) for n, o in w.bodies.items() if n != name]
        c = w.client
        now = c.getJointState(b.id, j)[0]
        try:
            for a in angles:
                c.resetJointState(b.id, j, a)
                for n, oid in others:
                    if any(c.getClosestPoints(b.id, oid, 0.0, linkIndexA=link) for link in links):
                        return n
            return ""
        finally:
            c.resetJointState(b.id, j, now)

    @contextlib.contextmanager
    def moved(self, poses: Mapping[str, Pose7]) -> Iterator[None]:
        """Plan as if scene objects stood at other poses (object frame, world); restored after."""
        c = self.world.client
        saved = {name: c.getBasePositionAndOrientation(self.world.body_id(name)) for name in poses}
        assumed = dict(self._assumed)
        self._assumed = {o: h for o, h in assumed.items() if o not in poses}  # put down there: no longer in a hand
        try:
            for name, (p, q) in poses.items():
                b = self.world.built(name)
                c.resetBasePositionAndOrientation(b.id, *bullet.multiply(p, q, *b.inertial))
            yield
        finally:
            self._assumed = assumed
            for name, (p, q) in saved.items():
                c.resetBasePositionAndOrientation(self.world.body_id(name), p, q)
