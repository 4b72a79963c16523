"""Seeded fault hooks of the simulation (issue 8): the world misbehaves, the planner is not told.

A scenario file names its fault in a ``[faults]`` table, e.g.::

    [faults]
    kind = "target_moved"      # target_moved | grasp_slip | door_shut | hand_withdrawn | pose_noise | obstacle_appears
    before = "approach_arm"    # fire just before the first primitive of this name (default: the first action)
    before_args = ["obj_milk"] # ... whose arguments include these (optional)
    object = "obj_cup"         # what it acts on (kinds that need one)
    distance = 0.06            # m, for target_moved / obstacle_appears
    noise = 0.004              # m, for pose_noise

The system manager calls :meth:`FaultInjector.before` between actions; the injector changes the
world through PyBullet only, so recovery has to come from perception and re-planning.
"""

from __future__ import annotations

import math
import random
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from stamp.sim import bullet
from stamp.sim.errors import SimError

if TYPE_CHECKING:
    from stamp.sim.world import World

KINDS = ("target_moved", "grasp_slip", "door_shut", "hand_withdrawn", "pose_noise", "obstacle_appears")


class FaultInjector:
    """Applies one seeded fault the first time the named primitive is about to run.

    :param world: the simulated world.
    :param spec: the scenario's ``[faults]`` table.
    :param seed: the trial's seed (directions and offsets are drawn from it).
    """

    def __init__(self, world: "World", spec: Mapping[str, Any], seed: int) -> None:
        kind = spec.get("kind")
        if kind not in KINDS:
            raise SimError(f"unknown fault kind {kind!r}; the kinds are: {', '.join(KINDS)}")
        self.world = world
        self.spec = dict(spec)
        self.kind = str(kind)
        self.rng = random.Random(seed)
        self.fired = False
        self.log: list[str] = []

    @property
    def noise(self) -> float:
        """Perception noise (m) while a ``pose_noise`` fault is active."""
        return float(self.spec.get("noise", 0.004)) if self.kind == "pose_noise" else 0.0

    def before(self, index: int, action: str, args: Sequence[str]) -> None:
        """Hook called before each primitive; fires once, at the named primitive."""
        if self.fired or self.kind == "pose_noise":
            return
        want = self.spec.get("before")
        if want is not None and want != action:
            return
        if not set(self.spec.get("before_args", ())) <= set(args):
            return
        self.fired = True
        getattr(self, "_" + self.kind)(args)

    # --- the faults -----------------------------------------------------------------------------
    def _object(self, args: Sequence[str]) -> str:
        name = self.spec.get("object") or next((a for a in args if a in self.world.bodies), None)
        if name is None or name not in self.world.bodies:
            raise SimError(f"fault {self.kind}: no object to act on (give `object` in [faults])")
        return str(name)

    def _move(self, name: str, dx: float, dy: float) -> None:
        c = self.world.client
        bid = self.world.body_id(name)
        (x, y, z), q = c.getBasePositionAndOrientation(bid)
        c.resetBasePositionAndOrientation(bid, (x + dx, y + dy, z + 0.002), q)
        self.world.step_seconds(0.3, count_time=False)

    def _target_moved(self, args: Sequence[str]) -> None:
        name = self._object(args)
        d = float(self.spec.get("distance", 0.05))
        a = self.rng.uniform(-math.pi, math.pi) if "angle" not in self.spec else math.radians(float(self.spec["angle"]))
        self._move(name, d * math.cos(a), d * math.sin(a))
        self.log.append(f"moved {name} by {d:.3f} m")

    def _grasp_slip(self, args: Sequence[str]) -> None:
        from stamp.sim.execute import release

        for hand, (obj, _) in list(self.world.grasps.items()):
            release(self.world, hand)
            self.world.open_hand(hand)
            self.log.append(f"{obj} slipped out of {hand}")
        self.world.step_seconds(0.5, count_time=False)

    def _door_shut(self, args: Sequence[str]) -> None:
        """Every door swings shut, each until it is shut or meets the robot (it never passes through it)."""
        c = self.world.client
        for name, b in self.world.bodies.items():
            for part, j in b.revolute.items():
                spec = next(p for p in b.spec.parts if p.name == part)
                if spec.side:  # a person's arm, not a door
                    continue
                start = float(c.getJointState(b.id, j)[0])
                angle = self._swing(b.id, j, start)
                c.setJointMotorControl2(b.id, j, bullet.VELOCITY_CONTROL, targetVelocity=0, force=1.5)
                self.log.append(f"the door of {name} swung from {math.degrees(start):.0f} to {math.degrees(angle):.0f} degrees")
        self.world.step_seconds(0.1, count_time=False)

    def _swing(self, body: int, joint: int, start: float) -> float:
        """Turn a door from ``start`` toward 0 in 1-degree steps; stop at the last angle clear of the robot."""
        c = self.world.client
        step = math.radians(1.0) * (1 if start < 0 else -1)
        angle = start
        while abs(angle) > 1e-9:
            nxt = 0.0 if abs(angle) <= abs(step) else angle + step
            c.resetJointState(body, joint, nxt)
            c.performCollisionDetection()
            if c.getClosestPoints(body, self.world.robot_id, 0.002, linkIndexA=joint):
                c.resetJointState(body, joint, angle)
                break
            angle = nxt
        return angle

    def _hand_withdrawn(self, args: Sequence[str]) -> None:
        for name, b in self.world.bodies.items():
            if b.spec.extends_hand:
                self.world.set_person_hand(name, b.spec.extends_hand, False)
                self.log.append(f"{name} withdrew the {b.spec.extends_hand} hand")

    def _obstacle_appears(self, args: Sequence[str]) -> None:
        """A box is set down between the robot and the target (it is no scene individual: motion must avoid it)."""
        name = self._object(args)
        c = self.world.client
        (x, y, z), _ = c.getBasePositionAndOrientation(self.world.body_id(name))
        bx, by, _ = self.world.robot.base_pose()
        d = math.hypot(x - bx, y - by) or 1.0
        f = float(self.spec.get("distance", 0.12)) / d
        size = (0.03, 0.03, 0.06)
        col = c.createCollisionShape(bullet.GEOM_BOX, halfExtents=size)
        vis = c.createVisualShape(bullet.GEOM_BOX, halfExtents=size, rgbaColor=(0.9, 0.3, 0.1, 1))
        ox, oy = x - (x - bx) * f, y - (y - by) * f
        bid = c.createMultiBody(0.2, col, vis, basePosition=(ox, oy, z + 0.02))
        self.world.obstacle_ids.append(bid)
        self.world.step_seconds(0.3, count_time=False)
        self.log.append(f"an obstacle appeared at ({ox:.2f}, {oy:.2f})")
