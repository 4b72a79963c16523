"""The PyBullet world of one scene: the robot, every scene object from its ontology geometry, liquids.

Usage: ``world = World(SceneSpec.from_dict(scene_description(graph, "cup_table")), seed=0)``, then ``follow(trajectory)``
(position control + physics, simulated time), ``close_hand("right_hand")``, ``held_by("right_hand")`` (``"obj_cup"``
when both fingers hold it), ``perceive()`` (Percepts with the vocabulary of rules/README.md).

API (poses are ``(position, quaternion xyzw)`` tuples in the world frame, metres):

- names and poses: ``names()``, ``body_id(name)``, ``name_of(id)``, ``built(name)``, ``body_pose(name)``
  (the ontology's object frame), ``part_frame(name, part)``, ``affordance_world(name, aff)`` ->
  (centre, orientation, size), ``door_joint(name)``, ``door_angle(name)``
- robot: ``joint_positions(names)``, ``set_joint_positions(names, values)`` (instant; a held object
  moves with its hand), ``link_pose(link)``, ``tool_pose(hand)``, ``ik(hand, pos, orn, seeds, use_waist)``
- motion: ``follow(traj) -> ExecResult``, ``open_hand(hand)``, ``close_hand(hand)``, ``held_by(hand)``,
  ``step()``, ``step_seconds(s)``, ``sim_time``, ``save_state()`` / ``restore_state(id)``
- people: ``set_person_hand(person, side, extended)``, ``person_reach(person)`` (side -> held-out hand point),
  ``person_take(person, obj)`` (the person's nearer hand takes ``obj``)
- liquids: ``liquid_fraction(drink, container)``, ``spill_fraction(drink)``, ``particles[drink]``, ``resting`` (drinks made static)
- pictures: ``render(png, camera)``, ``start_recording()``, ``frames``, ``save_gif(path)``; ``close()``

For collision checking (``stamp.sim.collision``): ``client``, ``robot`` (:class:`stamp.sim.robot.Robot`), ``robot_id``,
``joint_index``, ``link_index``, ``obstacle_ids`` (every scene body, not the particles), ``grasps`` (hand -> (object, constraint)).
"""

from __future__ import annotations

import contextlib
import math
import random
from typing import Any, Sequence

from stamp.sim import bullet, execute, liquid, perception, render, resting
from stamp.sim.bodies import Built, build
from stamp.sim.errors import SimError
from stamp.sim.robot import Robot
from stamp.sim.types import BodySpec, ExecResult, JointTrajectory, Percepts, Pose7, SceneSpec, Spread

TIME_STEP = 1.0 / 240.0
SETTLE_S = 0.4  # physics run once after building so objects and particles come to rest
HELD_OFF_CENTRE_M = 0.12  # a hand this far (horizontally) from an object's frame holds it by a part at its edge


def _is_person(spec: BodySpec) -> bool:
    """A body with sided parts (arms and hands) is a person."""
    return any(p.side for p in spec.parts)


def _to_box(p: Sequence[float], lo: Sequence[float], hi: Sequence[float]) -> float:
    """Distance from point ``p`` to the axis-aligned box ``lo``-``hi`` (0 inside)."""
    return math.sqrt(sum(max(a - x, 0.0, x - b) ** 2 for x, a, b in zip(p, lo, hi)))


class World:
    """A simulated scene with the robot in it, headless unless ``gui``.

    :param scene: the scene (bodies from the knowledge base, robot start)
    :param seed: seed of the randomization (None = no randomization whatever ``randomize`` says)
    :param randomize: 0..1, scale of the random offsets (1 = the ``spread``'s)
    :param gui: open PyBullet's window where a display exists
    :param spread: how far randomization moves objects and people (default: 3 cm and 8 degrees, people stay)
    """

    def __init__(self, scene: SceneSpec, *, seed: int | None = None, randomize: float = 0.0, gui: bool = False,
                 spread: Spread = Spread()) -> None:
        self.scene = scene
        self.spread = spread
        self.client = bullet.connect(gui)
        self.client.setTimeStep(TIME_STEP)
        self.client.setPhysicsEngineParameter(numSolverIterations=30)
        plane = self.client.createCollisionShape(bullet.GEOM_BOX, halfExtents=(15, 15, 0.05))
        plane_vis = self.client.createVisualShape(bullet.GEOM_BOX, halfExtents=(15, 15, 0.05), rgbaColor=(0.86, 0.84, 0.80, 1))
        self.floor_id = self.client.createMultiBody(0, plane, plane_vis, basePosition=(0, 0, -0.05))
        self.robot = Robot(self.client, scene.robot.base, scene.robot.urdf)
        self.robot_id = self.robot.id
        self.joint_index = self.robot.joint_index
        self.link_index = self.robot.link_index
        self.bodies: dict[str, Built] = {}
        rng = random.Random(seed)
        scale = randomize if seed is not None else 0.0
        for spec in scene.bodies:
            self.bodies[spec.name] = build(self.client, spec, self._start_pose(spec, rng, 0.0))
        if scale > 0:
            self._randomize(rng, scale)
        self._hold_articulations()
        self.obstacle_ids = [b.id for b in self.bodies.values()]
        self.particles: dict[str, list[int]] = {}  # drink -> particle body ids
        for spec in scene.bodies:
            if spec.liquid_particles > 0:
                self.particles.setdefault(spec.liquid or spec.name, []).extend(
                    liquid.fill(self.client, self, spec, spec.liquid_particles))
        self.resting = resting.Resting()  # drinks at rest in their containers or riding in held ones (made static)
        if self.particles:
            liquid.allow_sleep(self)
        self.grasps: dict[str, tuple[str, int]] = {}  # hand -> (object name, constraint id); "person:side" for people
        self.grasp_rel: dict[str, Pose7] = {}  # hand -> held object pose in the tool frame
        self.grasp_parent: dict[str, tuple[int, int]] = {}  # hand -> (body, link) holding it
        self.grasp_link: dict[str, int] = {}  # hand -> the link of the held body it holds (-1: its base)
        self.sim_time = 0.0
        self.recorder: render.Recorder | None = None
        self.step_seconds(SETTLE_S, count_time=False)

    # --- set-up ---------------------------------------------------------------------------------
    def _start_pose(self, spec: BodySpec, rng: random.Random, scale: float) -> Pose7:
        x, y, z = spec.pose.xyz
        roll, pitch, yaw = spec.pose.rpy
        if scale > 0 and spec.mass > 0:  # movable objects; furniture stays where the scene puts it
            x += rng.uniform(-1, 1) * self.spread.pos_m * scale
            y += rng.uniform(-1, 1) * self.spread.pos_m * scale
            yaw += rng.uniform(-1, 1) * self.spread.yaw_rad * scale
        elif scale > 0 and self.spread.person_m > 0 and _is_person(spec):  # and people stand a little elsewhere
            x += rng.uniform(-1, 1) * self.spread.person_m * scale
            y += rng.uniform(-1, 1) * self.spread.person_m * scale
        lift = 0.001 if spec.mass > 0 else 0.0  # 1 mm up: no initial penetration of what it stands on
        return (x, y, z + lift), bullet.quat_from_rpy((roll, pitch, yaw))

    def _randomize(self, rng: random.Random, scale: float, tries: int = 20) -> None:
        """Move each movable object by a random offset that makes it penetrate nothing (else it stays put)."""
        for name, b in self.bodies.items():
            if b.spec.mass <= 0 and not (self.spread.person_m > 0 and _is_person(b.spec)):
                continue
            nominal = self.client.getBasePositionAndOrientation(b.id)
            inertial = b.inertial
            for _ in range(tries):
                p, q = bullet.multiply(*self._start_pose(b.spec, rng, scale), *inertial)
                self.client.resetBasePositionAndOrientation(b.id, p, q)
                if not self._penetrates(b.id):
                    break
            else:
                self.client.resetBasePositionAndOrientation(b.id, *nominal)

    def _penetrates(self, body: int) -> bool:
        others = [o.id for o in self.bodies.values() if o.id != body] + [self.robot_id]
        return any(pt[8] < -0.001 for o in others for pt in self.client.getClosestPoints(body, o, 0.0))

    def _hold_articulations(self) -> None:
        """Doors turn against a little friction; a person's arms hold their pose; hands follow ``extends_hand``."""
        for b in self.bodies.values():
            for name, j in b.revolute.items():
                part = next(p for p in b.spec.parts if p.name == name)
                if part.side:  # a person's arm
                    extended = b.spec.extends_hand == part.side
                    self._set_arm(b, j, part, extended)
                else:
                    angle = b.spec.door_angle if b.spec.door_angle is not None else (part.joint.initial if part.joint else 0.0)
                    self.client.resetJointState(b.id, j, angle)
                    self.client.setJointMotorControl2(b.id, j, bullet.VELOCITY_CONTROL, targetVelocity=0, force=1.5)

    def _set_arm(self, b: Built, j: int, part: Any, extended: bool) -> None:
        angle = part.joint.upper if extended else part.joint.initial
        self.client.resetJointState(b.id, j, angle)
        self.client.setJointMotorControl2(b.id, j, bullet.POSITION_CONTROL, targetPosition=angle, force=200)

    def set_person_hand(self, person: str, side: str, extended: bool) -> None:
        """Put a person's ``side`` arm forward (``extended``) or down, at once."""
        b = self.built(person)
        for name, j in b.revolute.items():
            part = next(p for p in b.spec.parts if p.name == name)
            if part.side == side:
                self._set_arm(b, j, part, extended)
                return
        raise SimError(f"{person} has no {side} arm (a part with stamp:side {side!r} and a joint)")

    def person_reach(self, person: str) -> dict[str, tuple[float, float, float]]:
        """Where each of a person's hands is when held out (its arm's joint at the upper limit): side -> point.

        Read by turning each arm there and back at once (no physics step): the body is unchanged.
        """
        b = self.built(person)
        out: dict[str, tuple[float, float, float]] = {}
        for arm, j in b.revolute.items():
            spec = next(p for p in b.spec.parts if p.name == arm)
            if not spec.side or spec.joint is None:
                continue
            hand = next((p for p in b.spec.parts if p.side == spec.side and p.joint is not None
                         and p.name not in b.revolute), None)
            if hand is None:
                continue
            angle, vel = self.client.getJointState(b.id, j)[:2]
            self.client.resetJointState(b.id, j, spec.joint.upper)
            fp, fq = self.part_frame(person, hand.name)
            hp, _ = bullet.multiply(fp, fq, hand.pose.xyz, (0, 0, 0, 1))
            self.client.resetJointState(b.id, j, angle, vel)
            out[spec.side] = (float(hp[0]), float(hp[1]), float(hp[2]))
        return out

    def person_arm_arc(self, person: str, fractions: Sequence[float] = (1.0, 0.85, 0.7, 0.6, 0.5)) -> dict[str, list[tuple[float, float, float]]]:
        """Where each of a person's hands is with its arm at these fractions of its range (1 = held out,
        the arm's upper limit): side -> points. Read by turning each arm there and back at once."""
        b = self.built(person)
        out: dict[str, list[tuple[float, float, float]]] = {}
        for arm, j, spec, hand in self._arms(person):
            angle, vel = self.client.getJointState(b.id, j)[:2]
            pts = []
            for f in fractions:
                self.client.resetJointState(b.id, j, spec.joint.lower + f * (spec.joint.upper - spec.joint.lower))
                fp, fq = self.part_frame(person, hand.name)
                hp, _ = bullet.multiply(fp, fq, hand.pose.xyz, (0, 0, 0, 1))
                pts.append((float(hp[0]), float(hp[1]), float(hp[2])))
            self.client.resetJointState(b.id, j, angle, vel)
            out[spec.side] = pts
        return out

    def person_reach_to(self, person: str, side: str, point: Sequence[float], avoid: str | None = None, samples: int = 36) -> float:
        """Turn a person's ``side`` arm (at once) to where its hand comes nearest ``point``; returns that distance (m).

        The person reaches for what is offered, down to the arm's middle position at least (a hand
        held out lower than it hangs is not reaching), and stops at ``avoid`` (the object taken:
        the hand comes up under a tray, not into it)."""
        b = self.built(person)
        for arm, j, spec, hand in self._arms(person):
            if spec.side != side:
                continue
            lo = spec.joint.lower + 0.5 * (spec.joint.upper - spec.joint.lower)
            best = (math.inf, spec.joint.upper)
            other = self.body_id(avoid) if avoid else None
            for k in range(samples + 1):
                a = lo + (spec.joint.upper - lo) * k / samples
                self.client.resetJointState(b.id, j, a)
                if other is not None and any(pt[8] < -0.001 for pt in self.client.getClosestPoints(b.id, other, 0.0)):
                    continue
                fp, fq = self.part_frame(person, hand.name)
                hp, _ = bullet.multiply(fp, fq, hand.pose.xyz, (0, 0, 0, 1))
                best = min(best, (math.dist(hp, point), a))
            self.client.resetJointState(b.id, j, best[1])
            self.client.setJointMotorControl2(b.id, j, bullet.POSITION_CONTROL, targetPosition=best[1], force=200)
            return best[0]
        raise SimError(f"{person} has no {side} arm (a part with stamp:side {side!r} and a joint)")

    def _arms(self, person: str) -> list[tuple[str, int, Any, Any]]:
        """A person's arms: (arm part, joint index, arm part spec, hand part spec) per side."""
        b = self.built(person)
        out = []
        for arm, j in b.revolute.items():
            spec = next(p for p in b.spec.parts if p.name == arm)
            if not spec.side or spec.joint is None:
                continue
            hand = next((p for p in b.spec.parts if p.side == spec.side and p.joint is not None and p.name not in b.revolute), None)
            if hand is not None:
                out.append((arm, j, spec, hand))
        return out

    def person_take(self, person: str, obj: str, reach: float = 0.15, touch: float = 0.07) -> str | None:
        """The person takes ``obj`` with the nearer hand if its middle is within ``reach`` m of it, or its
        bounds within ``touch`` m (a tall carton, a tray held out over the palm); returns the side or None.

        The object is fixed to that hand (a handover: the robot may then open its gripper).
        """
        b = self.built(person)
        body = self.body_id(obj)
        lo, hi = self.client.getAABB(body, -1)
        op = tuple((u + v) / 2 for u, v in zip(lo, hi))  # the object's middle, not its footprint
        boxes = [self.client.getAABB(body, link) for link in range(-1, self.client.getNumJoints(body))]
        best: tuple[float, str, int] | None = None
        for part in b.spec.parts:
            if part.side and part.joint is not None and part.name not in b.revolute:  # a hand
                fp, fq = self.part_frame(person, part.name)
                hp, _ = bullet.multiply(fp, fq, part.pose.xyz, (0, 0, 0, 1))
                d = math.dist(hp, op)
                near = min(_to_box(hp, bl, bh) for bl, bh in boxes)
                if (d <= reach or near <= touch) and (best is None or d < best[0]):
                    best = (d, part.side, b.link_of_part[part.name])
        if best is None:
            return None
        execute.attach_to(self, f"{person}:{best[1]}", b.id, best[2], obj)
        return best[1]

    def hand_over(self, person: str, hands: Sequence[str]) -> ExecResult:
        """The person takes what the robot's ``hands`` hold: holds out the hand nearer the part offered,
        takes it (fixed to that hand); then the grippers open."""
        held = next((self.held_by(h) for h in hands if self.held_by(h)), None)
        if held is None:
            return ExecResult(False, 0.0, "nothing to hand over: the hand holds nothing")
        if person not in self.bodies:
            return ExecResult(False, 0.0, f"no person to hand {held} to")
        reach = self.person_reach(person)
        if not reach:
            return ExecResult(False, 0.0, f"{person} has no hand to take {held} with")
        centre = self._offered_part(held, hands)
        side = min(sorted(reach), key=lambda s: math.dist(reach[s], centre))  # the hand nearer the object
        self.person_reach_to(person, side, centre, avoid=held)  # the person reaches out for it
        t0 = self.sim_time
        if self.person_take(person, held) is None:
            return ExecResult(False, self.sim_time - t0, f"the person could not take {held}")
        total = 0.0
        for h in hands:
            r = self.open_hand(h)
            total += r.sim_time
            if not r.ok:
                return ExecResult(False, total, r.message)
        return ExecResult(True, total, "")

    def _offered_part(self, held: str, hands: Sequence[str]) -> tuple[float, ...]:
        """Where a person takes ``held``: the grasp part farthest from the robot's hands when they hold it
        by another part far from its middle (a tray's other handle), else the object's frame."""
        tools = [self.tool_pose(h)[0] for h in hands]
        frame = self.body_pose(held)[0]
        if min(math.dist(t[:2], frame[:2]) for t in tools) <= HELD_OFF_CENTRE_M:
            return tuple(frame)
        parts = [self.affordance_world(held, a.name)[0] for a in self.built(held).spec.affordances if a.kind == "grasp"]
        far = max(parts, key=lambda p: min(math.dist(p, t) for t in tools), default=None)
        return tuple(far) if far is not None and min(math.dist(far, t) for t in tools) > 2 * HELD_OFF_CENTRE_M else tuple(frame)

    # --- names and poses ------------------------------------------------------------------------
    def names(self) -> list[str]:
        """Names of the scene bodies (individuals of the scene file)."""
        return list(self.bodies)

    def built(self, name: str) -> Built:
        """The built body of a scene individual."""
        try:
            return self.bodies[name]
        except KeyError:
            raise SimError(f"no body {name!r} in scene {self.scene.name} (bodies: {', '.join(self.bodies)})") from None

    def body_id(self, name: str) -> int:
        """PyBullet id of a scene body."""
        return self.built(name).id

    def name_of(self, body_id: int) -> str | None:
        """Scene name of a PyBullet body id (None for the robot, floor and particles)."""
        for n, b in self.bodies.items():
            if b.id == body_id:
                return n
        return None

    def body_pose(self, name: str) -> Pose7:
        """World pose of a scene body's frame (the object frame of the ontology, not its centre of mass)."""
        b = self.built(name)
        p, q = self.client.getBasePositionAndOrientation(b.id)  # PyBullet reports the inertial frame
        return bullet.multiply(p, q, *bullet.invert(*b.inertial))

    def link_pose(self, name: str) -> Pose7:
        """World pose of a robot link by name (e.g. ``right_tool``, ``chest``)."""
        if name not in self.link_index:
            raise SimError(f"robot has no link {name!r}")
        return self.robot.link_pose(self.link_index[name])

    def tool_pose(self, hand: str) -> Pose7:
        """World pose of a hand's tool point (between the fingertips; +z = approach direction)."""
        return self.robot.link_pose(self.robot.tool_link(hand))

    def part_frame(self, name: str, part: str) -> Pose7:
        """World pose of the object-frame origin as carried by ``part`` (differs from the body pose for doors and arms)."""
        b = self.built(name)
        link = b.link_of_part.get(part, -1) if part else -1
        if link == -1:
            return self.body_pose(name)
        s = self.client.getLinkState(b.id, link, computeForwardKinematics=True)
        fp, fq = b.joint_frame[link]
        ip, iq = bullet.invert(fp, fq)
        return bullet.multiply(s[4], s[5], ip, iq)

    def affordance_world(self, name: str, affordance: str) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """World centre, orientation and full size of an affordance box of a body.

        :param affordance: the affordance individual (``aff_mug_handle``) or its kind (``grasp``; the first of that kind)
        """
        b = self.built(name)
        for a in b.spec.affordances:
            if affordance in (a.name, a.kind):
                fp, fq = self.part_frame(name, a.part)
                p, q = bullet.multiply(fp, fq, a.pose.xyz, bullet.quat_from_rpy(a.pose.rpy))
                return p, q, tuple(a.size)
        kinds = ", ".join(f"{a.name} ({a.kind})" for a in b.spec.affordances) or "none"
        raise SimError(f"{name} has no affordance {affordance!r} (it has: {kinds})")

    def door_joint(self, name: str) -> int | None:
        """Joint index of a body's door: the part the ontology names (stamp:doorPart), else its one revolute part without a side."""
        b = self.built(name)
        named = b.spec.extra.get("door_part")
        if named in b.revolute:
            return b.revolute[named]
        doors = [j for part, j in b.revolute.items() if not next(p for p in b.spec.parts if p.name == part).side]
        return doors[0] if doors else None

    def door_angle(self, name: str) -> float | None:
        """Opening angle of a body's door (rad, 0 = closed), or None if it has no door."""
        j = self.door_joint(name)
        return None if j is None else float(self.client.getJointState(self.body_id(name), j)[0])

    # --- the robot ------------------------------------------------------------------------------
    def joint_positions(self, names: Sequence[str]) -> tuple[float, ...]:
        """Current positions of robot joints by name."""
        return self.robot.joint_positions(names)

    def set_joint_positions(self, names: Sequence[str], values: Sequence[float]) -> None:
        """Teleport robot joints (no physics) and hold them there; a held object moves with its hand."""
        self.robot.set_joint_positions(names, values)
        self.robot.hold_current(names)
        execute.carry_held(self)

    def ik(self, hand: str, target_pos: Sequence[float], target_orn: Sequence[float] | None = None,
           seeds: Sequence[Sequence[float]] = (), use_waist: bool = False) -> tuple[float, ...] | None:
        """Arm (and waist) joint values putting ``hand``'s tool point at a world pose; None if unreachable.

        Verified by forward kinematics (1 cm, 10 degrees); see :meth:`stamp.sim.robot.Robot.ik`.
        """
        return self.robot.ik(hand, target_pos, target_orn, seeds, use_waist)

    def follow(self, traj: JointTrajectory) -> ExecResult:
        """Execute a joint trajectory (arms, waist, base) with position control and physics stepping."""
        return execute.follow(self, traj)

    def open_hand(self, hand: str) -> ExecResult:
        """Open a gripper; releases what it held (fails, still holding it, when both fingers stay jammed on it)."""
        return execute.open_hand(self, hand)

    def close_hand(self, hand: str) -> ExecResult:
        """Close a gripper until its fingers stop; it holds an object only if both fingers touch it."""
        return execute.close_hand(self, hand)

    def held_by(self, hand: str) -> str | None:
        """The object a hand holds (after a successful close_hand; ``"person:side"`` after person_take), or None."""
        g = self.grasps.get(hand)
        return g[0] if g else None

    # --- physics, state -------------------------------------------------------------------------
    def step_seconds(self, seconds: float, count_time: bool = True) -> None:
        """Run the physics for ``seconds`` of simulated time."""
        for _ in range(max(1, int(round(seconds / TIME_STEP)))):
            self.step()
        if not count_time:
            self.sim_time = 0.0

    def step(self) -> None:
        """One physics step (records a frame when a recording is running)."""
        self.resting.step(self, TIME_STEP)  # before the step: a drink disturbed now moves with what disturbs it
        self.client.stepSimulation()
        self.sim_time += TIME_STEP
        if self.recorder is not None:
            self.recorder.tick(self)

    def save_state(self) -> int:
        """Snapshot of the physics and of the grasps; give it to :meth:`restore_state`."""
        self.resting.show(self)  # a riding drink's particles where they ride
        sid = int(self.client.saveState())
        self._saved = getattr(self, "_saved", {})
        self._saved[sid] = (dict(self.grasps), dict(self.grasp_parent), dict(self.grasp_link), self.sim_time)
        return sid

    def restore_state(self, sid: int) -> None:
        """Go back to a snapshot of :meth:`save_state` (grasp constraints are re-made as they were)."""
        grasps, parents, links, t = self._saved[sid]
        for hand in list(self.grasps):
            execute.release(self, hand)
        self.resting.wake(self)  # the drinks may have stood elsewhere then
        self.client.restoreState(stateId=sid)
        self.sim_time = t
        self.robot.hold_current()
        for hand, (obj, _) in grasps.items():
            execute.attach_to(self, hand, *parents[hand], obj, links.get(hand, -1))

    # --- perception and pictures ----------------------------------------------------------------
    def perceive(self, noise: float = 0.0, seed: int | None = None) -> Percepts:
        """Percept facts of the current instant (integer mm / centi-degrees; see rules/README.md).

        :param noise: standard deviation of position noise (m; orientation noise is noise*2 rad)
        """
        return perception.perceive(self, noise, seed)

    def liquid_fraction(self, drink: str, container: str) -> float:
        """Fraction of a drink's particles inside a container's contain box."""
        return liquid.fraction_in(self, drink, container)

    def spill_fraction(self, drink: str) -> float:
        """Fraction of a drink's particles in no container (spilled)."""
        return liquid.spilled(self, drink)

    def outside_fractions(self, drink: str) -> dict[str, float]:
        """Of a drink's particles in no container, the fractions (of all its particles) resting on
        furniture (``on_furniture``: drops on the table) and elsewhere (``spilled_off``: floor, robot)."""
        return liquid.outside_fractions(self, drink)

    def render(self, path_png: str | None = None, camera: render.Camera | None = None, size: tuple[int, int] = (640, 480)) -> Any:
        """Draw the scene with the software renderer; writes a PNG if ``path_png``; returns the RGB array."""
        return render.snapshot(self, path_png, camera, size)

    def start_recording(self, every_s: float = 0.2, camera: render.Camera | None = None, size: tuple[int, int] = (640, 480)) -> None:
        """Record a frame every ``every_s`` simulated seconds from now on."""
        self.recorder = render.Recorder(every_s, camera, size)

    @property
    def frames(self) -> list[Any]:
        """Frames recorded so far (RGB arrays)."""
        return self.recorder.frames if self.recorder else []

    def save_gif(self, path: str) -> None:
        """Write the recorded frames as an animated GIF."""
        render.save_gif(self.frames, path, self.recorder.every_s if self.recorder else 0.2)

    def close(self) -> None:
        """Disconnect the physics client."""
        with contextlib.suppress(Exception):  # already disconnected
            self.client.disconnect()

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
