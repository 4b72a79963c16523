"""Liquids as particles: a drink is a set of small spheres, so pouring is physical and measurable.

A container whose spec has ``liquid_particles > 0`` is filled at build time: the spheres are laid
out layer by layer from the bottom of its contain box. Fractions are counted against contain
boxes (a particle is in a container when its centre lies inside that container's contain box).
"""

from __future__ import annotations

import math
from typing import Any

from stamp.sim import bullet
from stamp.sim.errors import SimError
from stamp.sim.handle import SimWorld
from stamp.sim.types import BodySpec


PARTICLE_RADIUS = 0.0065  # m
PARTICLE_MASS = 0.002  # kg (a 13 mm drop of water weighs about 1 g; a little heavier settles faster)
SPACING = 2.05 * PARTICLE_RADIUS


def fill(c: Any, world: SimWorld, spec: BodySpec, n: int) -> list[int]:
    """Create ``n`` particles inside the contain box of ``spec``'s body; returns their body ids."""
    box = next((a for a in spec.affordances if a.kind == "contain"), None)
    if box is None:
        raise SimError(f"{spec.name} has liquid particles but no contain affordance to hold them")
    fp, fq = world.part_frame(spec.name, box.part)
    bp, bq = bullet.multiply(fp, fq, box.pose.xyz, bullet.quat_from_rpy(box.pose.rpy))
    half = [s / 2 for s in box.size]
    radius = min(half[0], half[1]) - PARTICLE_RADIUS - 0.001  # inside the inscribed circle: fits round and square cups
    if radius < 0:
        raise SimError(f"{spec.name}: contain box {box.name} is too small for {2 * PARTICLE_RADIUS:.3f} m particles")
    layer = _layer(radius)
    layers = -(-n // len(layer))
    bottom = -half[2] + PARTICLE_RADIUS + 0.002
    if bottom + (layers - 1) * SPACING > half[2] - PARTICLE_RADIUS:
        raise SimError(f"{spec.name}: {n} particles do not fit in {box.name} ({len(layer)} a layer, {layers} layers)")
    col = c.createCollisionShape(bullet.GEOM_SPHERE, radius=PARTICLE_RADIUS)
    vis = c.createVisualShape(bullet.GEOM_SPHERE, radius=PARTICLE_RADIUS, rgbaColor=_colour(spec))
    ids = []
    for k in range(n):
        x, y = layer[k % len(layer)]
        z = bottom + (k // len(layer)) * SPACING
        p, _ = bullet.multiply(bp, bq, (x, y, z), (0, 0, 0, 1))
        pid = c.createMultiBody(PARTICLE_MASS, col, vis, basePosition=p, useMaximalCoordinates=True)  # rigid bodies: ~10x faster than multibodies
        c.changeDynamics(pid, -1, lateralFriction=0.05, spinningFriction=0.0, rollingFriction=0.0, restitution=0.0,
                         linearDamping=0.1, angularDamping=0.1)
        ids.append(pid)
    return ids


def allow_sleep(world: SimWorld) -> None:
    """Let the particles, and the movable containers they rest in or may be poured into, fall
    asleep when at rest (Bullet deactivates an island whose bodies all stay below its velocity
    thresholds for 2 s, and wakes it at the first contact with a moving body): a drink that
    stands in its package costs no solver work.  The robot never sleeps, so a held container
    and what is in it stay awake."""
    c = world.client
    ids = [pid for drink in world.particles.values() for pid in drink]
    for b in world.bodies.values():
        if b.spec.mass > 0 and any(a.kind == "contain" for a in b.spec.affordances):
            ids.append(b.id)
    for body in ids:
        for link in range(-1, c.getNumJoints(body)):
            c.changeDynamics(body, link, activationState=bullet.ACTIVATION_STATE_ENABLE_SLEEPING)


def _layer(radius: float) -> list[tuple[float, float]]:
    """Grid points of one layer within ``radius``: the centred or the half-step-offset grid, whichever holds more."""
    best: list[tuple[float, float]] = []
    for offset in (0.0, SPACING / 2):
        m = int(radius // SPACING) + 1
        pts = [(offset + i * SPACING, offset + j * SPACING) for i in range(-m, m + 1) for j in range(-m, m + 1)]
        pts = [(x, y) for x, y in pts if x * x + y * y <= radius * radius + 1e-12]
        if len(pts) > len(best):
            best = pts
    return best or [(0.0, 0.0)]


def body_box(c: Any, body: int) -> tuple[list[float], list[float]]:
    """The bounding box of every link of ``body`` together: (lower, upper) corners."""
    links = [c.getAABB(body, link) for link in range(-1, c.getNumJoints(body))]
    return [min(a[0][i] for a in links) for i in range(3)], [max(a[1][i] for a in links) for i in range(3)]


def _colour(spec: BodySpec) -> tuple[float, float, float, float]:
    """The drink's colour: ``extra['liquid_rgba']`` from the ontology, else a neutral brown."""
    rgba = spec.extra.get("liquid_rgba")
    return tuple(rgba) if rgba else (0.45, 0.28, 0.12, 1.0)  # type: ignore[return-value]


def contain_boxes(world: SimWorld) -> list[tuple[str, tuple[tuple[float, ...], tuple[float, ...]], tuple[float, ...]]]:
    """Every contain box now: (container, world -> box transform, half sizes), smallest first."""
    out = []
    for name, b in world.bodies.items():
        for a in b.spec.affordances:
            if a.kind == "contain":
                fp, fq = world.part_frame(name, a.part)
                bp, bq = bullet.multiply(fp, fq, a.pose.xyz, bullet.quat_from_rpy(a.pose.rpy))
                out.append((name, bullet.invert(bp, bq), tuple(s / 2 for s in a.size)))
    return sorted(out, key=lambda e: e[2][0] * e[2][1] * e[2][2])  # smallest first: a carton in the fridge wins


def counts(world: SimWorld, drink: str) -> dict[str, int]:
    """How many particles of ``drink`` are in each container (key ``spilled`` for the rest)."""
    boxes = contain_boxes(world)
    out: dict[str, int] = {}
    for pid in world.particles.get(drink, []):
        pos = world.resting.position(world, pid)
        where = "spilled"
        for name, (ip, iq), half in boxes:
            local, _ = bullet.multiply(ip, iq, pos, (0, 0, 0, 1))
            if all(abs(local[i]) <= half[i] for i in range(3)):
                where = name
                break
        out[where] = out.get(where, 0) + 1
    return out


def outside(world: SimWorld, drink: str) -> dict[str, int]:
    """Where the particles of ``drink`` that are in no container lie: ``on_furniture`` (drops
    resting on a fixed body's top, e.g. the table, within 2 cm below to 5 cm above it) and
    ``spilled_off`` (the rest: on the floor, on the robot, in the air)."""
    c = world.client
    tops = []
    for b in world.bodies.values():
        if b.spec.mass <= 0 and not any(p.side for p in b.spec.parts):  # furniture, not people
            tops.append(body_box(c, b.id))
    boxes = contain_boxes(world)
    out = {"on_furniture": 0, "spilled_off": 0}
    for pid in world.particles.get(drink, []):
        pos = world.resting.position(world, pid)
        if any(all(abs(v) <= half[i] for i, v in enumerate(bullet.multiply(ip, iq, pos, (0, 0, 0, 1))[0]))
               for _, (ip, iq), half in boxes):
            continue
        on = any(lo[0] <= pos[0] <= hi[0] and lo[1] <= pos[1] <= hi[1] and hi[2] - 0.02 <= pos[2] <= hi[2] + 0.05
                 for lo, hi in tops)
        out["on_furniture" if on else "spilled_off"] += 1
    return out


def outside_fractions(world: SimWorld, drink: str) -> dict[str, float]:
    """:func:`outside` as fractions of all the drink's particles."""
    return {k: n / _total(world, drink) for k, n in outside(world, drink).items()}


def _total(world: SimWorld, drink: str) -> int:
    n = len(world.particles.get(drink, []))
    if n == 0:
        raise SimError(f"{drink} has no liquid particles in this scene (drinks with particles: {', '.join(world.particles) or 'none'})")
    return n


def fraction_in(world: SimWorld, drink: str, container: str) -> float:
    """Fraction of ``drink``'s particles inside ``container``'s contain box."""
    return counts(world, drink).get(container, 0) / _total(world, drink)


def spilled(world: SimWorld, drink: str) -> float:
    """Fraction of ``drink``'s particles in no container."""
    return counts(world, drink).get("spilled", 0) / _total(world, drink)


def mean_height(world: SimWorld, drink: str) -> float:
    """Mean particle height (m): a cheap way to see a liquid settle or pour."""
    ids = world.particles.get(drink, [])
    return sum(world.resting.position(world, i)[2] for i in ids) / max(1, len(ids)) if ids else math.nan
