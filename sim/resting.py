"""Drinks made static while nothing stirs them: at rest in a still container, or riding in a held one.

A drink's particles cost the solver most of a pour case's physics; most of the time they lie in a
container nothing touches, or are carried in one that stays nearly level. :class:`Resting` (the
world's ``resting``, stepped before and after every physics step) makes them static then, and gives
them back to the physics the moment something could stir them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from stamp.sim import bullet
from stamp.sim.handle import SimWorld
from stamp.sim.liquid import PARTICLE_MASS, PARTICLE_RADIUS, SPACING, body_box, contain_boxes

# A drink at rest in a container nothing holds or comes near is put to rest: its particles are made
# static where they lie, until the container is held, moved or approached (Bullet's own sleeping cannot
# be relied on: an island sleeps only when every body whose bounding box overlaps it may, and the
# robot's links, always awake, overlap the table's things).
REST_SPEED = 0.02  # m/s (and rad/s for the container): slower than this is at rest
REST_S = 0.5  # s at rest, in a container nothing disturbs, before a drink's particles are made static
GAP_M = 0.005  # what moves wakes a resting drink this near it, plus the way it would go in LEAD_S
LEAD_S = 0.1  # s: so a resting drink wakes 24 steps or more before something can reach it
NEAR_M = 0.05  # m: the farthest looked at (a link at 0.45 m/s wakes a drink this far away)
REST_CHECK_S = 0.05  # how often resting drinks are looked for
LOOK_STEPS = 2  # what comes near a resting drink is looked for every this many steps (a hold or a move, every step)
MOVED_M = 0.001  # a resting container moved (pushed, set down elsewhere) this much wakes its drink
ROBOT_SPEED = 0.005  # m/s (rad/s): a robot link within NEAR_M moving faster than this disturbs
# A drink calm in a held container rides with it: its particles move with the container (static, their
# mass added to the container's) while the container, tilted and accelerated, is within RIDE_TILT of the
# drink's level surface, and within the tilt at which that level surface would come to a drop's size below
# the lowest point of the rim. Past either (a pour begins, a jolt), every particle is given back its place
# and the container's velocity there, and flows again. While it rides, a particle's place is its place in
# the container (``Resting.position``); the body itself waits far from everything (PARK) and is put in that
# place only for a picture or a snapshot (``Resting.show``): a collision filter would break saveState, and
# moving 40 static bodies in and out around every step costs a third of the step.
RIDE_TILT = 0.55  # rad: a little over the 30 degrees a carry may tilt a drink (planner/motion/pour.py)
RIDE_LAG_S = 0.1  # s: the container's acceleration is averaged over this (a drink's surface lags behind jolts)
RIDE_S = 0.2  # s calm in a held container before its drink rides
PARK = (0.0, 0.0, -100.0)  # where a riding drink's particle bodies wait, far from everything


@dataclass
class _Rest:
    """A container whose drink is at rest: its particles, where it stood, the masses it had, its surroundings."""

    particles: list[int]
    pose: tuple[tuple[float, ...], tuple[float, ...]]
    masses: dict[int, float]  # the container's links (-1: its base) and their masses
    zone: tuple[list[float], list[float]]  # its bounding box grown by NEAR_M: what moves in there disturbs it


@dataclass
class _Ride:
    """A drink riding in a held container: its particles, each one's place in the container's base frame,
    the contain box's orientation in that frame, how far it may tilt, the container's own base mass, its
    last velocity and its acceleration averaged over :data:`RIDE_LAG_S`."""

    particles: list[int]
    local: list[tuple[float, ...]]
    box_q: tuple[float, ...]
    tilt: float  # the most it may be tilted off the drink's level: RIDE_TILT, or less where the rim is near
    mass: float
    vel: tuple[float, ...]
    acc: list[float]


class Resting:
    """Drinks made static while nothing stirs them: at rest in a still container, or riding in a held one.

    :meth:`step` runs before every physics step. A resting container wakes at once when a hand holds
    it or it has moved, and within :data:`LOOK_STEPS` steps when the robot touches it or something
    moving (a link of the robot, what a hand holds, a drop, a body) comes near enough to reach it
    within :data:`LEAD_S` (:data:`GAP_M` at the least). Every :data:`REST_CHECK_S` the movable containers whose drink, body and surroundings have
    been still for :data:`REST_S` are put to rest, and the drinks that have been calm for :data:`RIDE_S`
    in a held container, tilted less than half the most they may ride at, ride with it.
    Drops in no container stay dynamic. Made static, a drink keeps where every particle lies (or its
    place in the container it rides): waking it gives back the same physics that Bullet's sleeping would.
    """

    def __init__(self) -> None:
        self.resting: dict[str, _Rest] = {}  # container -> its drink at rest
        self.riding: dict[str, _Ride] = {}  # held container -> its drink riding with it
        self.still: dict[str, float] = {}  # container -> seconds its drink and surroundings have been still
        self.calm: dict[str, float] = {}  # held container -> seconds its drink has been calm in it
        self._since = 0.0
        self._steps = 0
        self._drops: set[int] = set()
        self._fixed: set[int] = set()  # furniture without joints: bodies that never move (a door's leaf or a person's arm may)
        self._static: set[int] = set()  # the fixed ones and what rests or rides now
        self._riders: dict[int, tuple[str, tuple[float, ...]]] = {}  # riding particle -> (its container, its place in it)
        self._shown = False  # the riding particles' bodies are in their places (not parked)

    def step(self, world: SimWorld, dt: float) -> None:
        if not world.particles:
            return
        if not self._drops:
            self._drops = {pid for pids in world.particles.values() for pid in pids}
            self._fixed = {b.id for b in world.bodies.values() if b.spec.mass <= 0 and not b.revolute}
            self._static = set(self._fixed)
        if self.resting or self.riding:
            held = {obj for obj, _ in world.grasps.values()}
            for name in [n for n, r in self.riding.items() if n not in held or self._tipped(world, n, r, dt)]:
                self.alight(world, name)
            self._steps += 1
            look = self._steps % LOOK_STEPS == 0
            for name in [n for n, r in self.resting.items() if n in held or self._disturbed(world, n, r, look)]:
                self.wake(world, name)
        self._since += dt
        if self._since >= REST_CHECK_S - 1e-9:
            self._settle(world, self._since)
            self._board(world, self._since)
            self._since = 0.0
        if self._shown:  # out of the way of the step again
            self._park(world)

    def position(self, world: SimWorld, pid: int) -> tuple[float, ...]:
        """Where particle ``pid`` is: a riding one at its place in its container, any other where Bullet has it."""
        ride = self._riders.get(pid)
        if ride is None:
            return tuple(world.client.getBasePositionAndOrientation(pid)[0])
        name, local = ride
        p, q = world.client.getBasePositionAndOrientation(world.body_id(name))
        return bullet.multiply(p, q, local, (0, 0, 0, 1))[0]

    def show(self, world: SimWorld) -> None:
        """Put every riding particle's body in its place, for a picture or a snapshot (until the next step)."""
        for pid in self._riders:
            world.client.resetBasePositionAndOrientation(pid, self.position(world, pid), (0, 0, 0, 1))
        self._shown = bool(self._riders)

    def _park(self, world: SimWorld) -> None:
        for k, pid in enumerate(self._riders):
            world.client.resetBasePositionAndOrientation(pid, (PARK[0] + k * SPACING, PARK[1], PARK[2]), (0, 0, 0, 1))
        self._shown = False

    def wake(self, world: SimWorld, name: str | None = None) -> None:
        """Make the drink resting or riding in ``name`` (in every container if None) dynamic again, and its container."""
        c = world.client
        for n in ([name] if name is not None else list(self.riding)):
            if n in self.riding:
                self.alight(world, n)
        for n in ([name] if name is not None else list(self.resting)):
            if n not in self.resting:
                continue
            rest = self.resting.pop(n)
            bid = world.body_id(n)
            for link, mass in rest.masses.items():
                c.changeDynamics(bid, link, mass=mass)
                c.changeDynamics(bid, link, activationState=bullet.ACTIVATION_STATE_WAKE_UP)
            for pid in rest.particles:
                c.changeDynamics(pid, -1, mass=PARTICLE_MASS)
                c.changeDynamics(pid, -1, activationState=bullet.ACTIVATION_STATE_WAKE_UP)
            self._static -= {bid, *rest.particles}
            self.still.pop(n, None)

    def alight(self, world: SimWorld, name: str) -> None:
        """The drink riding in ``name`` flows again: each particle where it rode, moving with the container there."""
        ride = self.riding.pop(name)
        c = world.client
        bid = world.body_id(name)
        p, q = c.getBasePositionAndOrientation(bid)
        lin, ang = c.getBaseVelocity(bid)
        c.changeDynamics(bid, -1, mass=ride.mass)
        for pid, local in zip(ride.particles, ride.local):
            pos = bullet.multiply(p, q, local, (0, 0, 0, 1))[0]
            c.resetBasePositionAndOrientation(pid, pos, (0, 0, 0, 1))
            c.changeDynamics(pid, -1, mass=PARTICLE_MASS)
            c.resetBaseVelocity(pid, _velocity_at(lin, ang, p, pos), (0, 0, 0))
            c.changeDynamics(pid, -1, activationState=bullet.ACTIVATION_STATE_WAKE_UP)
            self._riders.pop(pid)
        self._static -= set(ride.particles)
        self.calm.pop(name, None)

    def _tipped(self, world: SimWorld, name: str, ride: _Ride, dt: float) -> bool:
        """Whether the surface of the drink riding in ``name``, with the container as it is tilted and
        accelerated now, is more than :data:`RIDE_TILT` off level in it."""
        c = world.client
        bid = world.body_id(name)
        q = c.getBasePositionAndOrientation(bid)[1]
        lin = c.getBaseVelocity(bid)[0]
        k = min(1.0, dt / RIDE_LAG_S)
        ride.acc = [a + k * ((v - u) / dt - a) for a, v, u in zip(ride.acc, lin, ride.vel)]
        ride.vel = lin
        return _off_level(bullet.multiply((0, 0, 0), q, (0, 0, 0), ride.box_q)[1], ride.acc) > ride.tilt

    def _board(self, world: SimWorld, elapsed: float) -> None:
        """The drinks calm for :data:`RIDE_S` in a held container, level enough in it, start riding with it."""
        held = {obj for obj, _ in world.grasps.values()}
        boxes = [box for box in contain_boxes(world) if box[0] in held and box[0] not in self.riding]
        if not boxes:
            self.calm.clear()
            return
        c = world.client
        inside = self._inside(world, boxes)
        for name in [n for n in self.calm if n not in inside]:
            self.calm.pop(name)
        for name, (ip, iq), half in boxes:
            pids = inside.get(name)
            if not pids:
                continue
            box_q = bullet.invert(ip, iq)[1]
            top = max(bullet.multiply(ip, iq, c.getBasePositionAndOrientation(pid)[0], (0, 0, 0, 1))[0][2] for pid in pids)
            tilt = ride_tilt(half, top)
            if _off_level(box_q) > tilt / 2 or not self._calm(world, name, pids):
                self.calm.pop(name, None)
                continue
            self.calm[name] = self.calm.get(name, 0.0) + elapsed
            if self.calm[name] >= RIDE_S - 1e-9:
                self._ride(world, name, pids, box_q, tilt)

    def _calm(self, world: SimWorld, name: str, pids: list[int]) -> bool:
        """Whether the drink (``pids``) moves with the container ``name``: the root-mean-square of its particles'
        speeds relative to the container's motion where they are is under :data:`REST_SPEED`."""
        c = world.client
        bid = world.body_id(name)
        p = c.getBasePositionAndOrientation(bid)[0]
        lin, ang = c.getBaseVelocity(bid)
        squares = 0.0
        for pid in pids:
            with_it = _velocity_at(lin, ang, p, c.getBasePositionAndOrientation(pid)[0])
            squares += math.dist(c.getBaseVelocity(pid)[0], with_it) ** 2
        return math.sqrt(squares / len(pids)) <= REST_SPEED

    def _ride(self, world: SimWorld, name: str, pids: list[int], box_q: tuple[float, ...], tilt: float) -> None:
        c = world.client
        bid = world.body_id(name)
        p, q = c.getBasePositionAndOrientation(bid)
        ip, iq = bullet.invert(p, q)
        local = [bullet.multiply(ip, iq, c.getBasePositionAndOrientation(pid)[0], (0, 0, 0, 1))[0] for pid in pids]
        mass = c.getDynamicsInfo(bid, -1)[0]
        for pid in pids:
            c.resetBaseVelocity(pid, (0, 0, 0), (0, 0, 0))
            c.changeDynamics(pid, -1, mass=0.0)
        c.changeDynamics(bid, -1, mass=mass + PARTICLE_MASS * len(pids))  # the arm still carries the drink's weight
        in_base = bullet.multiply((0, 0, 0), iq, (0, 0, 0), box_q)[1]
        self.riding[name] = _Ride(pids, local, in_base, tilt, mass, c.getBaseVelocity(bid)[0], [0.0, 0.0, 0.0])
        self._riders.update((pid, (name, loc)) for pid, loc in zip(pids, local))
        self._park(world)
        self._static |= set(pids)
        self.calm.pop(name, None)

    def _speed(self, world: SimWorld, body: int, link: int) -> float:
        """How fast a point of ``link`` of ``body`` may move: its centre's speed and its spin times its size
        (a drop's spin where it lies does not count); 0 if slower than :data:`ROBOT_SPEED` (the robot) or
        :data:`REST_SPEED`."""
        if body in self._static:
            return 0.0
        c = world.client
        if link >= 0:
            state = c.getLinkState(body, link, computeLinkVelocity=1)
            lin, ang = state[6], state[7]
        else:
            lin, ang = c.getBaseVelocity(body)
        bound = ROBOT_SPEED if body == world.robot_id else REST_SPEED
        v, w = math.hypot(*lin), (0.0 if body in self._drops else math.hypot(*ang))
        if v <= bound and w <= bound:
            return 0.0
        lo, hi = c.getAABB(body, link)
        return v + w * math.dist(lo, hi) / 2

    def _zone(self, world: SimWorld, bid: int) -> tuple[list[float], list[float]]:
        lo, hi = body_box(world.client, bid)
        return [v - NEAR_M for v in lo], [v + NEAR_M for v in hi]

    def _stirred(self, world: SimWorld, bid: int, zone: tuple[list[float], list[float]], own: frozenset[int] = frozenset()) -> bool:
        """Whether the robot touches body ``bid`` or something moving (not its ``own`` drink) is near enough to
        reach it within :data:`LEAD_S` (``zone`` is its bounding box grown by :data:`NEAR_M`, the farthest looked at)."""
        c = world.client
        if c.getContactPoints(bodyA=bid, bodyB=world.robot_id):
            return True
        for body, link in c.getOverlappingObjects(*zone) or ():  # bounding boxes: a first cut, then the true distance
            if body == bid or body in self._static or body in own:
                continue
            speed = self._speed(world, body, link)
            if speed > 0 and c.getClosestPoints(bid, body, min(NEAR_M, GAP_M + speed * LEAD_S), linkIndexB=link):
                return True
        return False

    def _disturbed(self, world: SimWorld, name: str, rest: _Rest, look: bool) -> bool:
        """Whether the container has moved, or (when ``look``) something stirs it."""
        bid = world.body_id(name)
        p, q = world.client.getBasePositionAndOrientation(bid)
        if math.dist(p, rest.pose[0]) > MOVED_M or abs(sum(a * b for a, b in zip(q, rest.pose[1]))) < math.cos(MOVED_M):
            return True
        return look and self._stirred(world, bid, rest.zone)

    def _inside(self, world: SimWorld, boxes: list[tuple[str, tuple[tuple[float, ...], tuple[float, ...]], tuple[float, ...]]]) -> dict[str, list[int]]:
        """The drops neither resting nor riding, by the contain box (of ``boxes``, smallest first) they are in."""
        c = world.client
        inside: dict[str, list[int]] = {}
        for pid in self._drops:
            if pid in self._static:
                continue
            pos = c.getBasePositionAndOrientation(pid)[0]
            for name, (ip, iq), half in boxes:
                local, _ = bullet.multiply(ip, iq, pos, (0, 0, 0, 1))
                if all(abs(local[i]) <= half[i] for i in range(3)):
                    inside.setdefault(name, []).append(pid)
                    break
        return inside

    def _settle(self, world: SimWorld, elapsed: float) -> None:
        c = world.client
        held = {obj for obj, _ in world.grasps.values()}
        boxes = [box for box in contain_boxes(world) if box[0] not in self.resting and box[0] not in held
                 and world.bodies[box[0]].spec.mass > 0]
        inside = self._inside(world, boxes)
        for name in [n for n in self.still if n not in inside]:
            self.still.pop(name)
        for name, pids in inside.items():
            bid = world.body_id(name)
            zone = self._zone(world, bid)
            # the drink as a whole (its root-mean-square speed: a drop the solver jiggles in the pile is no flow)
            squares = sum(v * v for pid in pids for v in c.getBaseVelocity(pid)[0])
            flowing = math.sqrt(squares / len(pids)) > REST_SPEED
            if flowing or self._speed(world, bid, -1) > 0 or self._stirred(world, bid, zone, frozenset(pids)):
                self.still.pop(name, None)
                continue
            self.still[name] = self.still.get(name, 0.0) + elapsed
            if self.still[name] < REST_S - 1e-9:
                continue
            masses = {link: c.getDynamicsInfo(bid, link)[0] for link in range(-1, c.getNumJoints(bid))}
            for pid in pids:
                c.resetBaseVelocity(pid, (0, 0, 0), (0, 0, 0))
                c.changeDynamics(pid, -1, mass=0.0)
            c.resetBaseVelocity(bid, (0, 0, 0), (0, 0, 0))
            for link in masses:
                c.changeDynamics(bid, link, mass=0.0)
            self.resting[name] = _Rest(pids, c.getBasePositionAndOrientation(bid), masses, zone)
            self._static |= {bid, *pids}
            self.still.pop(name, None)


def _velocity_at(lin: tuple[float, ...], ang: tuple[float, ...], centre: tuple[float, ...], point: tuple[float, ...]) -> tuple[float, ...]:
    """The velocity of ``point`` of a rigid body whose ``centre`` moves at ``lin`` and which spins at ``ang``."""
    r = [a - b for a, b in zip(point, centre)]
    return (lin[0] + ang[1] * r[2] - ang[2] * r[1], lin[1] + ang[2] * r[0] - ang[0] * r[2],
            lin[2] + ang[0] * r[1] - ang[1] * r[0])


def _off_level(q: tuple[float, ...], acc: tuple[float, ...] | list[float] = (0.0, 0.0, 0.0)) -> float:
    """The angle (rad) between the up axis of a box of orientation ``q`` and the up of a liquid's surface
    in it when it accelerates by ``acc`` (the apparent gravity's opposite)."""
    z = bullet.rotate(q, (0.0, 0.0, 1.0))
    up = (acc[0], acc[1], bullet.GRAVITY + acc[2])
    n = math.hypot(*up)
    if n < 1e-9:
        return math.pi  # falling freely: no surface at all
    return math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(z, up)) / n)))


def ride_tilt(half: tuple[float, ...], top: float) -> float:
    """The most a drink whose highest particle centre is at height ``top`` in a contain box of half sizes
    ``half`` (box frame, centred) may ride off its level: :data:`RIDE_TILT`, or less where its level surface,
    tilted that much, would come within a drop's size (below the lowest point of the rim)."""
    board = half[2] - top - 3 * PARTICLE_RADIUS  # from the drink's surface, a drop's size under the rim, to the rim
    return min(RIDE_TILT, math.atan2(max(0.0, board), math.hypot(half[0], half[1])))
