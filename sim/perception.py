"""The perception manager: reads the simulator into percept facts (rules/README.md, integer mm and centi-degrees).

What the paper's perception hands the reasoner: object 6D poses in the world and in the robot base
frame, bounds, affordance boxes in the world, robot state (base, gripper opening, finger contacts,
tool and shoulder points), door angles, a person's hands, shoulders and held-out hand points, and where the liquid
particles are. Optional seeded Gaussian noise perturbs object poses (not the robot's own state).
"""

from __future__ import annotations

import math
import random
from typing import TYPE_CHECKING, Callable, Sequence

from sim import bullet, liquid
from sim.execute import touched
from sim.types import ARM_JOINTS, FINGER_JOINTS, Fact, Percepts, Term

if TYPE_CHECKING:
    from sim.world import World

HANDS = ("left_hand", "right_hand")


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


def perceive(world: "World", noise: float = 0.0, seed: int | None = None) -> Percepts:
    """Percept facts of the world now; ``noise`` (m) is the std of position noise on object poses."""
    rng = random.Random(seed)
    c = world.client
    facts: list[Fact] = []

    def add(name: str, *args: Term) -> None:
        facts.append(Fact(name, tuple(args)))

    bx, by, byaw = world.robot.base_pose()
    add("base", mm(bx), mm(by), cdeg(byaw))
    cy, sy = math.cos(byaw), math.sin(byaw)
    for name, b in world.bodies.items():
        p, q = world.body_pose(name)
        r, pi, y = bullet.rpy_from_quat(q)
        if noise > 0:
            p = tuple(v + rng.gauss(0.0, noise) for v in p)
            y += rng.gauss(0.0, 2.0 * noise)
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
        for a in b.spec.affordances:
            centre, orn, size = world.affordance_world(name, a.name)
            alo, ahi = _box_bounds(centre, orn, size)
            add("abox", name, a.name, *(mm(v) for v in alo), *(mm(v) for v in ahi))
        angle = world.door_angle(name)
        if angle is not None:
            add("door", name, abs(cdeg(angle)))
        _person(world, name, add)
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


def _person(world: "World", name: str, add: Callable[..., None]) -> None:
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
