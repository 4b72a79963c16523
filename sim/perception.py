"""The perception manager: reads the simulator into percept facts (rules/README.md, integer mm and centi-degrees).

What the paper's perception hands the reasoner: object 6D poses in the world and in the robot base
frame, bounds, affordance boxes in the world, robot state (base, gripper opening, finger contacts,
tool and shoulder points), door angles, a person's hands, shoulders and held-out hand points, and where the liquid
particles are. Optional seeded Gaussian noise perturbs object poses (not the robot's own state).
"""

from __future__ import annotations

import math
import random
from typing import Any, Callable, Sequence

from stamp.sim import bullet, liquid
from stamp.sim.execute import touched
from stamp.sim.handle import SimWorld
from stamp.sim.types import ARM_JOINTS, FINGER_JOINTS, TOOL_LINKS, AffordanceMsg, Fact, ObjectMsg, Percepts, Pose6D, Term, WorldView


HANDS = ("left_hand", "right_hand")
FOOTPRINT_HEIGHT = 0.35  # m: a link starting above this passes over the robot's base (a person's held-out arm)


def mm(v: float) -> int:
    """Metres -> integer millimetres."""
    return int(round(v * 1000.0))


def cdeg(rad: float) -> int:
    """Radians -> integer centi-degrees."""
    return int(round(math.degrees(rad) * 100.0))


def _box_bounds(centre: Sequence[float], orn: Sequence[float], size: Sequence[float]) -> tuple[list[float], list[float]]:
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                v = bullet.rotate(orn, (sx * size[0] / 2, sy * size[1] / 2, sz * size[2] / 2))
                for i in range(3):
                    lo[i] = min(lo[i], centre[i] + v[i])
                    hi[i] = max(hi[i], centre[i] + v[i])
    return lo, hi


def perceive(world: SimWorld, noise: float = 0.0, seed: int | None = None) -> Percepts:
    """Percept facts of the world now; ``noise`` (m) is the std of position noise on object poses."""
    rng = random.Random(seed)
    c = world.client
    facts: list[Fact] = []

    def add(name: str, *args: Term) -> None:
        facts.append(Fact(name, tuple(args)))

    bx, by, byaw = world.robot.base_pose()
    add("base", mm(bx), mm(by), cdeg(byaw))
    cy, sy = math.cos(byaw), math.sin(byaw)
    seen: dict[str, tuple[Sequence[float], Sequence[float], list[float], list[float]]] = {}
    for name, b in world.bodies.items():
        p, q = world.body_pose(name)
        r, pi, y = bullet.rpy_from_quat(q)
        if noise > 0:
            p = tuple(v + rng.gauss(0.0, noise) for v in p)
            y += rng.gauss(0.0, 2.0 * noise)
            q = bullet.quat_from_rpy((r, pi, y))
        add("pose", name, *(mm(v) for v in p), cdeg(r), cdeg(pi), cdeg(y))
        dx, dy = p[0] - bx, p[1] - by  # robot base frame: x forward, y left
        add("rpose", name, mm(cy * dx + sy * dy), mm(-sy * dx + cy * dy), mm(p[2]), cdeg(_wrap(y - byaw)))
        lo, hi = c.getAABB(b.id, -1)
        lo, hi = list(lo), list(hi)
        for link in range(c.getNumJoints(b.id)):
            a0, a1 = c.getAABB(b.id, link)
            lo = [min(u, v) for u, v in zip(lo, a0)]
            hi = [max(u, v) for u, v in zip(hi, a1)]
        add("aabb", name, *(mm(v) for v in lo), *(mm(v) for v in hi))
        seen[name] = (p, q, lo, hi)
        for a in b.spec.affordances:
            centre, orn, size = world.affordance_world(name, a.name)
            alo, ahi = _box_bounds(centre, orn, size)
            add("abox", name, a.name, *(mm(v) for v in alo), *(mm(v) for v in ahi))
        angle = world.door_angle(name)
        if angle is not None:
            add("door", name, abs(cdeg(angle)))
        _person(world, name, add)
    _in_frames(world, seen, add)
    for hand in HANDS:
        q1, q2 = world.robot.joint_positions(FINGER_JOINTS[hand])
        add("gripper", hand, mm(q1 + q2))
        f1, f2 = touched(world, hand)
        for finger, objs in (("f1", f1), ("f2", f2)):
            for o in sorted(objs):
                add("contact", hand, finger, o)
        tp, _ = world.tool_pose(hand)
        add("hand", hand, *(mm(v) for v in tp))
        sp, _ = world.robot.link_pose(world.robot.joint_index[ARM_JOINTS[hand][0]])
        add("shoulder", hand, *(mm(v) for v in sp))
    for drink in world.particles:
        where = liquid.counts(world, drink)
        where.setdefault("spilled", 0)
        for place in sorted(where):
            add("particles", drink, place, where[place])
    return Percepts(tuple(facts), world.sim_time)


def _in_frames(world: SimWorld, seen: dict[str, Any], add: Callable[..., None]) -> None:
    """``lpos(O, C, X, Y, Z)``: where a movable object stands in the frame of a fixed container whose
    bounds hold its centre (a carton in the fridge, in the fridge's own axes)."""
    containers = [n for n, b in world.bodies.items() if b.spec.mass <= 0 and any(a.kind == "contain" for a in b.spec.affordances)]
    for c in containers:
        cp, cq, clo, chi = seen[c]
        inv = bullet.invert(cp, cq)
        for o, b in world.bodies.items():
            if b.spec.mass <= 0:
                continue
            p, _, lo, hi = seen[o]
            mid = [(u + v) / 2 for u, v in zip(lo, hi)]
            if all(clo[i] < mid[i] < chi[i] for i in range(3)):
                local = bullet.multiply(inv[0], inv[1], p, (0, 0, 0, 1))[0]
                add("lpos", o, c, *(mm(v) for v in local))


def _person(world: SimWorld, name: str, add: Callable[..., None]) -> None:
    """person_hand / person_shoulder / person_reach facts of a body whose parts carry a side (a person's arms and hands)."""
    b = world.built(name)
    for part in b.spec.parts:
        if not part.side:
            continue
        fp, fq = world.part_frame(name, part.name)
        if part.name in b.revolute and part.joint is not None:
            origin = part.joint.origin if any(part.joint.origin) else part.pose.xyz
            sp, _ = bullet.multiply(fp, fq, origin, (0, 0, 0, 1))
            add("person_shoulder", name, part.side, *(mm(v) for v in sp))
        elif part.joint is not None:  # the hand, attached to the arm
            hp, _ = bullet.multiply(fp, fq, part.pose.xyz, (0, 0, 0, 1))
            add("person_hand", name, part.side, *(mm(v) for v in hp))
    for side, rp in sorted(world.person_reach(name).items()):  # where each hand is when held out
        add("person_reach", name, side, *(mm(v) for v in rp))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def world_view(world: SimWorld) -> WorldView:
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
            affs.append(AffordanceMsg(a.name, a.kind, Pose6D(tuple(p), bullet.rpy_from_quat(q), tuple(q)), tuple(size), a.holdable, a.round, a.spills))  # type: ignore[arg-type]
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
        objects[name] = ObjectMsg(name, Pose6D(tuple(pos), bullet.rpy_from_quat(orn), tuple(orn)), (tuple(lo), tuple(hi)), tuple(affs),  # type: ignore[arg-type]
                                  static=b.spec.mass == 0.0, hinge=hinge, door_angle=angle,  # type: ignore[arg-type]
                                  footprint=footprint)
    tools = {h: Pose6D(tuple(world.tool_pose(h)[0]), bullet.rpy_from_quat(world.tool_pose(h)[1]), tuple(world.tool_pose(h)[1])) for h in TOOL_LINKS}  # type: ignore[arg-type]
    holding = {h: world.held_by(h) for h in TOOL_LINKS if world.held_by(h)}
    base = world.robot.base_pose()
    reach = {name: world.person_reach(name) for name in person_hands}
    arc = {name: {side: tuple(pts) for side, pts in world.person_arm_arc(name).items()} for name in person_hands}
    return WorldView(objects, tuple(base), tools, holding, person_hands, extended, door_angles, reach, arc)  # type: ignore[arg-type]
