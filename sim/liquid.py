"""Liquids as particles: a drink is a set of small spheres, so pouring is physical and measurable.

A container whose spec has ``liquid_particles > 0`` is filled at build time: the spheres are laid
out layer by layer from the bottom of its contain box. Fractions are counted against contain
boxes (a particle is in a container when its centre lies inside that container's contain box).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from sim import bullet
from sim.errors import SimError
from sim.types import BodySpec

if TYPE_CHECKING:
    from sim.world import World

PARTICLE_RADIUS = 0.0065  # m
PARTICLE_MASS = 0.002  # kg (a 13 mm drop of water weighs about 1 g; a little heavier settles faster)
SPACING = 2.05 * PARTICLE_RADIUS


def fill(c: Any, world: "World", spec: BodySpec, n: int) -> list[int]:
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


def _colour(spec: BodySpec) -> tuple[float, float, float, float]:
    """The drink's colour: ``extra['liquid_rgba']`` from the ontology, else a neutral brown."""
    rgba = spec.extra.get("liquid_rgba")
    return tuple(rgba) if rgba else (0.45, 0.28, 0.12, 1.0)  # type: ignore[return-value]


def _boxes(world: "World") -> list[tuple[str, tuple[tuple[float, ...], tuple[float, ...]], tuple[float, ...]]]:
    """Every contain box now: (container, world -> box transform, half sizes), smallest first."""
    out = []
    for name, b in world.bodies.items():
        for a in b.spec.affordances:
            if a.kind == "contain":
                fp, fq = world.part_frame(name, a.part)
                bp, bq = bullet.multiply(fp, fq, a.pose.xyz, bullet.quat_from_rpy(a.pose.rpy))
                out.append((name, bullet.invert(bp, bq), tuple(s / 2 for s in a.size)))
    return sorted(out, key=lambda e: e[2][0] * e[2][1] * e[2][2])  # smallest first: a carton in the fridge wins


def counts(world: "World", drink: str) -> dict[str, int]:
    """How many particles of ``drink`` are in each container (key ``spilled`` for the rest)."""
    boxes = _boxes(world)
    out: dict[str, int] = {}
    for pid in world.particles.get(drink, []):
        pos = world.client.getBasePositionAndOrientation(pid)[0]
        where = "spilled"
        for name, (ip, iq), half in boxes:
            local, _ = bullet.multiply(ip, iq, pos, (0, 0, 0, 1))
            if all(abs(local[i]) <= half[i] for i in range(3)):
                where = name
                break
        out[where] = out.get(where, 0) + 1
    return out


def _total(world: "World", drink: str) -> int:
    n = len(world.particles.get(drink, []))
    if n == 0:
        raise SimError(f"{drink} has no liquid particles in this scene (drinks with particles: {', '.join(world.particles) or 'none'})")
    return n


def fraction_in(world: "World", drink: str, container: str) -> float:
    """Fraction of ``drink``'s particles inside ``container``'s contain box."""
    return counts(world, drink).get(container, 0) / _total(world, drink)


def spilled(world: "World", drink: str) -> float:
    """Fraction of ``drink``'s particles in no container."""
    return counts(world, drink).get("spilled", 0) / _total(world, drink)


def mean_height(world: "World", drink: str) -> float:
    """Mean particle height (m): a cheap way to see a liquid settle or pour."""
    ids = world.particles.get(drink, [])
    return sum(world.client.getBasePositionAndOrientation(i)[0][2] for i in ids) / max(1, len(ids)) if ids else math.nan
