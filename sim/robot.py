"""The robot model in a World: joint maps, home pose, forward kinematics and inverse kinematics.

The URDF is ``sim/assets/robot/stamp_robot.urdf`` (written by ``sim/assets/make_robot.py``); the
joint names are the ones fixed in :mod:`stamp.sim.types`. The base moves through the virtual joints
``base_x``, ``base_y``, ``base_yaw``, so the robot is loaded with a fixed root and every motion
(base, waist, arms, fingers) is a joint motion under position control.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

from stamp.sim import bullet
from stamp.sim.errors import SimAssetError
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, TOOL_LINKS, WAIST_JOINTS, HandGeometry

URDF = Path(__file__).resolve().parent / "assets" / "robot" / "stamp_robot.urdf"

# Home pose: arms forward-down with bent elbows, hands above table height in front of the chest,
# grippers open. Values per arm j1..j6 (j2 positive = outward for both arms).
HOME_ARM = (0.35, 0.12, 0.0, 1.75, 0.0, -0.45)
HOME_WAIST = (0.0, 0.0)
NEAR_JUMP = 1.2  # rad: an IK answer this close to the reference posture is taken at once
FINGER_OPEN = 0.05
FINGER_CLOSED = 0.0

Vec = tuple[float, ...]



def pose_within(p: Sequence[float], q: Sequence[float], pos: Sequence[float], orn: Sequence[float] | None,
                pos_tol: float, orn_tol: float) -> bool:
    """Whether pose (p, q) is within ``pos_tol`` (m) of ``pos`` and, unless ``orn`` is None, ``orn_tol``
    (rad, the whole turn between the quaternions) of ``orn``."""
    if math.dist(p, pos) > pos_tol:
        return False
    if orn is None:
        return True
    dot = abs(sum(a * b for a, b in zip(q, orn)))
    return 2.0 * math.acos(min(1.0, dot)) <= orn_tol

class Robot:
    """The loaded robot: body id, joint and link indices by name, limits, FK and IK.

    :param client: the World's BulletClient
    :param base: start pose of the base (x, y in m, yaw in rad)
    :param urdf: path of the URDF (default: sim's own model)
    """

    def __init__(self, client: Any, base: tuple[float, float, float] = (0.0, 0.0, 0.0), urdf: str | Path | None = None) -> None:
        path = Path(urdf) if urdf else URDF
        if not path.is_file():
            raise SimAssetError(str(path))  # pybullet's own message does not name the file
        self.c = client
        self.urdf = path
        try:
            self.id: int = client.loadURDF(str(path), basePosition=(0, 0, 0), useFixedBase=True)
        except Exception as exc:  # pybullet.error: "Cannot load URDF file."
            raise SimAssetError(str(path), f"cannot be loaded ({exc})") from exc
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {client.getBodyInfo(self.id)[0].decode(): -1}
        self.limits: dict[str, tuple[float, float]] = {}
        self.max_velocity: dict[str, float] = {}
        self.max_effort: dict[str, float] = {}
        self.movable: list[str] = []  # joints in pybullet's DoF order (what IK returns)
        for j in range(client.getNumJoints(self.id)):
            info = client.getJointInfo(self.id, j)
            name = info[1].decode()
            self.joint_index[name] = j
            self.link_index[info[12].decode()] = j
            if info[2] != bullet.JOINT_FIXED:
                self.movable.append(name)
                self.limits[name] = (float(info[8]), float(info[9]))
                self.max_velocity[name] = float(info[11])
                self.max_effort[name] = float(info[10])
        for name in self.movable:  # no default velocity motors: they would hold joints at 0
            client.setJointMotorControl2(self.id, self.joint_index[name], bullet.VELOCITY_CONTROL, force=0)
        for hand in FINGER_JOINTS:
            for f in FINGER_JOINTS[hand]:
                client.changeDynamics(self.id, self.joint_index[f], lateralFriction=1.5, spinningFriction=0.01, frictionAnchor=1)
        self.set_joint_positions(BASE_JOINTS, base)
        self.set_joint_positions(self.home_names(), self.home_values())
        self.hold_current()

    # --- names ----------------------------------------------------------------------------------
    @staticmethod
    def home_names() -> tuple[str, ...]:
        """The joints the home pose sets (waist, arms, fingers)."""
        names = list(WAIST_JOINTS)
        for hand in ("left_hand", "right_hand"):
            names += list(ARM_JOINTS[hand]) + list(FINGER_JOINTS[hand])
        return tuple(names)

    @staticmethod
    def home_values() -> tuple[float, ...]:
        """The home pose, in the order of :meth:`home_names`."""
        vals = list(HOME_WAIST)
        for _ in ("left_hand", "right_hand"):
            vals += list(HOME_ARM) + [FINGER_OPEN, FINGER_OPEN]
        return tuple(vals)

    def tool_link(self, hand: str) -> int:
        """Link index of a hand's tool point (``left_hand`` / ``right_hand``)."""
        return self.link_index[TOOL_LINKS[hand]]

    def finger_links(self, hand: str) -> tuple[int, int]:
        """Link indices of a hand's two fingers (f1, f2)."""
        return tuple(self.joint_index[f] for f in FINGER_JOINTS[hand])  # type: ignore[return-value]

    def hand_links(self, hand: str) -> frozenset[int]:
        """The wrist (palm), fingers and tool links of a hand: what may touch a held object."""
        side = hand.split("_")[0]
        return frozenset(i for n, i in self.link_index.items() if n.startswith(f"{side}_wrist") or n.startswith(f"{side}_finger") or n == f"{side}_tool")

    def hand_geometry(self, hand: str) -> HandGeometry:
        """The gripper's palm and open finger pads in the tool frame, from the model's collision boxes."""
        names = FINGER_JOINTS[hand]
        saved = self.joint_positions(names)
        self.set_joint_positions(names, [self.limits[n][1] for n in names])  # open
        try:
            tp, tq = self.link_pose(self.tool_link(hand))
            inv = self.c.invertTransform(tp, tq)

            def box(link: int) -> tuple[Vec, Vec]:
                shape = self.c.getCollisionShapeData(self.id, link)[0]
                lp, lq = self.link_pose(link)
                # the shape's frame in the link's (centre of mass) frame, then in the tool frame
                wp, wq = self.c.multiplyTransforms(lp, lq, shape[5], shape[6])
                cp, cq = self.c.multiplyTransforms(inv[0], inv[1], wp, wq)
                m = self.c.getMatrixFromQuaternion(cq)
                size = tuple(abs(m[3 * r]) * shape[3][0] + abs(m[3 * r + 1]) * shape[3][1] + abs(m[3 * r + 2]) * shape[3][2]
                             for r in range(3))
                return tuple(cp), size

            pads = tuple(box(self.joint_index[n]) for n in names)
            palm = box(self.link_index[f"{hand.split('_')[0]}_wrist"])
        finally:
            self.set_joint_positions(names, saved)
        inner = [abs(c[1]) - s[1] / 2 for c, s in pads]
        return HandGeometry(sum(inner), pads, palm)  # type: ignore[arg-type]

    # --- state ----------------------------------------------------------------------------------
    def joint_positions(self, names: Sequence[str]) -> tuple[float, ...]:
        """Current positions of the named joints."""
        if not names:
            return ()
        return tuple(float(s[0]) for s in self.c.getJointStates(self.id, [self.joint_index[n] for n in names]))

    def set_joint_positions(self, names: Sequence[str], values: Sequence[float]) -> None:
        """Teleport the named joints (no physics; for planning probes and set-up)."""
        if len(names) != len(values):
            raise ValueError(f"{len(names)} joints, {len(values)} values")
        if not names:
            return
        # one call for all: resetting joints one by one costs ~20 us each
        self.c.resetJointStatesMultiDof(self.id, [self.joint_index[n] for n in names], [[float(v)] for v in values],
                                        targetVelocities=[[0.0]] * len(names))

    def hold_current(self, names: Sequence[str] | None = None) -> None:
        """Position motors that hold the named (default: all movable) joints where they are."""
        for n in names or self.movable:
            j = self.joint_index[n]
            self.c.setJointMotorControl2(self.id, j, bullet.POSITION_CONTROL, targetPosition=self.c.getJointState(self.id, j)[0],
                                         force=self.max_effort[n], maxVelocity=self.max_velocity[n], positionGain=0.3, velocityGain=1.0)

    def command(self, names: Sequence[str], targets: Sequence[float], velocities: Sequence[float] | None = None) -> None:
        """Position-control targets for the named joints (within their effort and velocity limits)."""
        for k, n in enumerate(names):
            j = self.joint_index[n]
            kw: dict[str, float] = {}
            if velocities is not None:
                kw["targetVelocity"] = float(velocities[k])
            self.c.setJointMotorControl2(self.id, j, bullet.POSITION_CONTROL, targetPosition=float(targets[k]), force=self.max_effort[n],
                                         maxVelocity=self.max_velocity[n], positionGain=0.3, velocityGain=1.0, **kw)

    def link_pose(self, link: int) -> tuple[Vec, Vec]:
        """World pose (position, quaternion xyzw) of a link index (-1 = root)."""
        if link == -1:
            p, q = self.c.getBasePositionAndOrientation(self.id)
            return tuple(p), tuple(q)
        s = self.c.getLinkState(self.id, link, computeForwardKinematics=True)
        return tuple(s[4]), tuple(s[5])

    def base_pose(self) -> tuple[float, float, float]:
        """The base (x, y, yaw)."""
        return self.joint_positions(BASE_JOINTS)  # type: ignore[return-value]

    # --- inverse kinematics ---------------------------------------------------------------------
    def ik(self, hand: str, target_pos: Sequence[float], target_orn: Sequence[float] | None = None,
           seeds: Sequence[Sequence[float]] = (), use_waist: bool = False, pos_tol: float = 0.01,
           orn_tol: float = math.radians(10.0)) -> tuple[float, ...] | None:
        """Joint values reaching a tool pose, or None; the robot is left as it was.

        PyBullet's damped-least-squares IK runs from the current pose, the given seeds and a few
        built-in ones; joints outside the chain (base, other arm, fingers, waist unless
        ``use_waist``) are frozen by resetting them after every call. Each answer is checked by
        forward kinematics (position within ``pos_tol`` m, orientation within ``orn_tol`` rad).
        Without seeds the first answer is taken; with seeds, the first within NEAR_JUMP rad (every
        joint) of ``seeds[0]``, else the nearest of all answers, so that a path of IK points seeded
        by its predecessors does not flip the wrist half a turn between neighbours.

        :returns: values for ``ARM_JOINTS[hand]`` (prefixed by ``WAIST_JOINTS`` if ``use_waist``)
        """
        chain = (list(WAIST_JOINTS) if use_waist else []) + list(ARM_JOINTS[hand])
        saved = self.joint_positions(self.movable)
        damping = [0.05 if n in chain else 100.0 for n in self.movable]  # high damping keeps non-chain joints still
        start = self.joint_positions(chain)
        tries = [start, *[tuple(s) for s in seeds], *self.builtin_seeds(chain)]
        link = self.tool_link(hand)
        reference = tuple(seeds[0]) if seeds else start  # with seeds, answers nearest seeds[0] are preferred
        best: tuple[float, ...] | None = None
        best_jump = math.inf
        try:
            for seed in tries:
                self.set_joint_positions(self.movable, saved)
                self.set_joint_positions(chain, seed)
                for _ in range(8):
                    # no null-space limits: with them PyBullet pulls toward restPoses and stalls short of the target
                    kw: dict[str, Any] = dict(jointDamping=damping, maxNumIterations=80, residualThreshold=1e-5)
                    if target_orn is not None:
                        sol = self.c.calculateInverseKinematics(self.id, link, list(target_pos), list(target_orn), **kw)
                    else:
                        sol = self.c.calculateInverseKinematics(self.id, link, list(target_pos), **kw)
                    vals = {n: sol[k] for k, n in enumerate(self.movable)}
                    q = tuple(min(max(vals[n], self.limits[n][0]), self.limits[n][1]) for n in chain)
                    self.set_joint_positions(chain, q)
                    if self.reached(link, target_pos, target_orn, pos_tol * 0.3, orn_tol * 0.3):
                        break
                if self.reached(link, target_pos, target_orn, pos_tol, orn_tol):
                    q = self.joint_positions(chain)
                    jump = max(abs(a - b) for a, b in zip(q, reference))
                    if best is None or jump < best_jump:
                        best, best_jump = q, jump
                    if not seeds or jump <= NEAR_JUMP:  # no posture to stay near, or near it: take it
                        break
        finally:
            self.set_joint_positions(self.movable, saved)
        return best

    def reached(self, link: int, pos: Sequence[float], orn: Sequence[float] | None, pos_tol: float, orn_tol: float) -> bool:
        p, q = self.link_pose(link)
        return pose_within(p, q, pos, orn, pos_tol, orn_tol)

    def builtin_seeds(self, chain: Sequence[str]) -> list[tuple[float, ...]]:
        """Seeds spread over the arm's typical working postures (deterministic)."""
        arm_seeds = [HOME_ARM, (0.9, 0.1, 0.0, 1.0, 0.0, 0.0), (1.2, 0.3, -0.8, 1.2, 0.8, 0.3), (0.6, 0.4, 0.8, 1.6, -0.8, -0.4),
                     (1.5, 0.0, 0.0, 0.5, 0.0, 0.5), (0.3, 0.6, -1.2, 2.0, 1.2, 0.0),
                     # hand rolled half a turn: the other way round the approach axis
                     (0.6, 0.1, 0.0, 1.4, 2.9, 0.4), (0.6, 0.1, 0.0, 1.4, -2.9, 0.4), (0.8, 0.2, 1.5, 1.2, 1.5, 0.2),
                     (0.8, 0.2, -1.5, 1.2, -1.5, 0.2)]
        extra = len(chain) - 6
        return [tuple([0.0] * extra + list(s)) for s in arm_seeds]
