"""Bodies from the ontology's shape parts: compound collision and visual shapes, multibody links for jointed parts.

Every scene object is built the same way from its :class:`stamp.sim.types.BodySpec`, with no Python per
object class: parts without a joint form the base (one compound shape), each jointed part becomes a
link (revolute about ``joint.axis`` through ``joint.origin``, or rigidly attached to its parent part
when the axis is zero). Hollow parts are composed of boxes so that cups and cabinets really hold
particles and things.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from stamp.sim import bullet
from stamp.sim.errors import SimError
from stamp.sim.types import BodySpec, Part

HOLLOW_SEGMENTS = 12  # wall boxes of a hollow cylinder (enough that 6 mm particles cannot slip between)

Prim = tuple[int, tuple[float, ...], tuple[float, float, float], tuple[float, float, float, float]]  # geom, dims, pos, quat


def primitives(part: Part) -> list[Prim]:
    """The primitive shapes (geometry type, dimensions, position, quaternion) of a part in the object frame."""
    base_p, base_q = part.pose.xyz, bullet.quat_from_rpy(part.pose.rpy)

    def placed(local: tuple[float, float, float], q: tuple[float, float, float, float] = (0, 0, 0, 1)) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return bullet.multiply(base_p, base_q, local, q)

    out: list[Prim] = []
    if part.kind == "box":
        p, q = placed((0, 0, 0))
        out.append((bullet.GEOM_BOX, tuple(s / 2 for s in part.size), p, q))  # type: ignore[arg-type]
    elif part.kind == "cylinder":
        p, q = placed((0, 0, 0))
        out.append((bullet.GEOM_CYLINDER, (part.radius, part.height), p, q))  # type: ignore[arg-type]
    elif part.kind == "sphere":
        p, q = placed((0, 0, 0))
        out.append((bullet.GEOM_SPHERE, (part.radius,), p, q))  # type: ignore[arg-type]
    elif part.kind == "hollow_cylinder":
        r, h, w = part.radius, part.height, part.wall or 0.005
        p, q = placed((0, 0, -h / 2 + w / 2))
        out.append((bullet.GEOM_CYLINDER, (r, w), p, q))  # type: ignore[arg-type]
        n = HOLLOW_SEGMENTS
        width = 2 * r * math.tan(math.pi / n) + 0.002  # slight overlap closes the seams
        for k in range(n):
            a = 2 * math.pi * k / n
            p, q = placed(((r - w / 2) * math.cos(a), (r - w / 2) * math.sin(a), w / 2), bullet.quat_from_rpy((0, 0, a)))
            out.append((bullet.GEOM_BOX, (w / 2, width / 2, (h - w) / 2), p, q))  # type: ignore[arg-type]
    elif part.kind == "hollow_box":
        sx, sy, sz = part.size
        w = part.wall or 0.005
        for local, half in (((0, 0, -sz / 2 + w / 2), (sx / 2, sy / 2, w / 2)),
                            ((sx / 2 - w / 2, 0, w / 2), (w / 2, sy / 2, (sz - w) / 2)),
                            ((-sx / 2 + w / 2, 0, w / 2), (w / 2, sy / 2, (sz - w) / 2)),
                            ((0, sy / 2 - w / 2, w / 2), (sx / 2 - w, w / 2, (sz - w) / 2)),
                            ((0, -sy / 2 + w / 2, w / 2), (sx / 2 - w, w / 2, (sz - w) / 2))):
            p, q = placed(local)  # type: ignore[arg-type]
            out.append((bullet.GEOM_BOX, half, p, q))  # type: ignore[arg-type]
    else:
        raise SimError(f"part {part.name!r}: unknown shape kind {part.kind!r} (box, cylinder, sphere, hollow_cylinder, hollow_box)")
    return out


MAX_SHAPES = 16  # PyBullet's limit of shapes in one compound (more crashes it): extra ones go to fixed links

Colored = tuple[Prim, tuple[float, float, float, float]]


def _colored(parts: Sequence[Part], frame: tuple[tuple[float, ...], tuple[float, ...]]) -> list[Colored]:
    """The primitives of parts with their colours, expressed in ``frame`` (object frame -> link frame)."""
    inv_p, inv_q = bullet.invert(*frame)
    out: list[Colored] = []
    for part in parts:
        for geom, d, p, q in primitives(part):
            lp, lq = bullet.multiply(inv_p, inv_q, p, q)
            out.append(((geom, d, lp, lq), part.rgba))  # type: ignore[arg-type]
    return out


def _shape_arrays(c: Any, prims: Sequence[Colored]) -> tuple[int, int]:
    """One compound collision shape and one visual shape of at most MAX_SHAPES primitives."""
    kinds = [g for (g, _, _, _), _ in prims]
    dims = [d for (_, d, _, _), _ in prims]
    poss = [p for (_, _, p, _), _ in prims]
    orns = [q for (_, _, _, q), _ in prims]
    half = [d if g == bullet.GEOM_BOX else (0, 0, 0) for g, d in zip(kinds, dims)]
    radii = [d[0] if g != bullet.GEOM_BOX else 0.0 for g, d in zip(kinds, dims)]
    lengths = [d[1] if g == bullet.GEOM_CYLINDER else 0.0 for g, d in zip(kinds, dims)]
    col = c.createCollisionShapeArray(shapeTypes=kinds, collisionFramePositions=poss, collisionFrameOrientations=orns,
                                      halfExtents=half, radii=radii, lengths=lengths)
    vis = c.createVisualShapeArray(shapeTypes=kinds, visualFramePositions=poss, visualFrameOrientations=orns,
                                   halfExtents=half, radii=radii, lengths=lengths, rgbaColors=[rgba for _, rgba in prims])
    return col, vis


def _chunks(prims: list[Colored]) -> list[list[Colored]]:
    return [prims[i : i + MAX_SHAPES] for i in range(0, len(prims), MAX_SHAPES)] or [[]]


def _volume(geom: int, d: Sequence[float]) -> float:
    if geom == bullet.GEOM_BOX:
        return 8 * d[0] * d[1] * d[2]
    if geom == bullet.GEOM_CYLINDER:
        return math.pi * d[0] ** 2 * d[1]
    return 4 / 3 * math.pi * d[0] ** 3


@dataclass
class Built:
    """A body in the world and how its parts map to links."""

    id: int
    spec: BodySpec
    link_of_part: dict[str, int] = field(default_factory=dict)  # part name -> link index (-1 = base)
    joint_frame: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = field(default_factory=dict)  # link -> its frame in the object frame at q=0
    revolute: dict[str, int] = field(default_factory=dict)  # jointed part name -> joint index
    # the centre of mass frame in the object frame: PyBullet reports and resets base poses in it
    inertial: tuple[tuple[float, ...], tuple[float, ...]] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def _ordered(spec: BodySpec, fixed: Sequence[Part], jointed: Sequence[Part]) -> list[Part]:
    """Jointed parts in an order where each parent comes first."""
    known = {p.name for p in fixed}
    ordered: list[Part] = []
    pending = list(jointed)
    while pending:
        ready = [p for p in pending if p.joint is not None and (not p.joint.parent or p.joint.parent in known)]
        if not ready:
            raise SimError(f"{spec.name}: joint parents {sorted({p.joint.parent for p in pending if p.joint})} name no part of it")
        for p in ready:
            ordered.append(p)
            known.add(p.name)
            pending.remove(p)
    return ordered


def build(c: Any, spec: BodySpec, pose: tuple[tuple[float, ...], tuple[float, ...]], link_mass: float = 2.0) -> Built:
    """Create the multibody of a scene object at ``pose`` (position, quaternion) in the world."""
    if not spec.parts:
        raise SimError(f"{spec.name}: no shape parts (give its class stamp:hasShapePart in kb/geometry.ttl)")
    fixed = [p for p in spec.parts if p.joint is None]
    if not fixed:
        raise SimError(f"{spec.name}: every part has a joint; one part must be the body's base")
    ident = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    built = Built(-1, spec, {p.name: -1 for p in fixed})
    base_chunks = _chunks(_colored(fixed, ident))
    col, vis = _shape_arrays(c, base_chunks[0])
    links: list[dict[str, Any]] = []  # pybullet link k+1 = links[k]

    def add_link(shapes: list[Colored], parent: int, rel: Any, jtype: int, axis: Any, mass: float) -> int:
        lc, lv = _shape_arrays(c, shapes)
        links.append(dict(col=lc, vis=lv, parent=parent, pos=rel[0], orn=rel[1], type=jtype, axis=axis, mass=mass))
        return len(links) - 1

    total_volume = sum(_volume(g, d) for chunk in base_chunks for (g, d, _, _), _ in chunk) or 1.0
    share = [sum(_volume(g, d) for (g, d, _, _), _ in chunk) / total_volume for chunk in base_chunks]
    for k, chunk in enumerate(base_chunks[1:], start=1):  # overflow of the base: rigidly attached links
        add_link(chunk, 0, ident, bullet.JOINT_FIXED, (0, 0, 1), spec.mass * share[k])
    frames: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {p.name: ident for p in fixed}
    jointed = [p for p in spec.parts if p.joint is not None]
    _ordered(spec, fixed, jointed)  # validates the parents

    def visit(parent_names: set[str], parent_link: int) -> None:
        # depth first, as PyBullet orders a multibody's links: the indices given here stay valid
        for p in jointed:
            j = p.joint
            assert j is not None
            if (j.parent or fixed[0].name) not in parent_names:
                continue
            origin = j.origin if any(j.origin) else p.pose.xyz
            frame = (tuple(origin), (0.0, 0.0, 0.0, 1.0))
            frames[p.name] = frame
            rel = bullet.multiply(*bullet.invert(*frames[j.parent or fixed[0].name]), frame[0], frame[1])
            revolute = any(abs(a) > 1e-9 for a in j.axis)
            chunks = _chunks(_colored([p], frame))
            k = add_link(chunks[0], parent_link + 1, rel, bullet.JOINT_REVOLUTE if revolute else bullet.JOINT_FIXED,
                         tuple(j.axis) if revolute else (0, 0, 1), link_mass)
            built.link_of_part[p.name] = k
            built.joint_frame[k] = frame
            if revolute:
                built.revolute[p.name] = k
            for extra in chunks[1:]:
                add_link(extra, k + 1, ident, bullet.JOINT_FIXED, (0, 0, 1), 0.01)
            visit({p.name}, k)

    visit({p.name for p in fixed}, -1)
    com = _centre(fixed)
    n = len(links)
    body = c.createMultiBody(
        baseMass=spec.mass * share[0], baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=pose[0], baseOrientation=pose[1], baseInertialFramePosition=com if spec.mass > 0 else (0, 0, 0),
        linkMasses=[lk["mass"] for lk in links], linkCollisionShapeIndices=[lk["col"] for lk in links],
        linkVisualShapeIndices=[lk["vis"] for lk in links], linkPositions=[lk["pos"] for lk in links],
        linkOrientations=[lk["orn"] for lk in links], linkInertialFramePositions=[(0, 0, 0)] * n,
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=[lk["parent"] for lk in links],
        linkJointTypes=[lk["type"] for lk in links], linkJointAxis=[lk["axis"] for lk in links])
    # (maximal coordinates would make particle contacts about twice as cheap, but PyBullet then
    # refuses the fixed constraints of a grasp: every body stays a multibody)
    built.id = body
    built.inertial = ((com if spec.mass > 0 else (0.0, 0.0, 0.0)), (0.0, 0.0, 0.0, 1.0))
    for link in range(-1, n):
        c.changeDynamics(body, link, lateralFriction=spec.friction, spinningFriction=0.001, rollingFriction=0.0001)
    for name, k in built.revolute.items():
        part = next(p for p in spec.parts if p.name == name)
        c.resetJointState(body, k, part.joint.initial if part.joint else 0.0)
    return built


def _centre(parts: Sequence[Part]) -> tuple[float, float, float]:
    """Volume-weighted centre of the parts' primitives: the centre of mass of a uniform body."""
    total, acc = 0.0, [0.0, 0.0, 0.0]
    for part in parts:
        for geom, d, p, _ in primitives(part):
            v = _volume(geom, d)
            total += v
            for i in range(3):
                acc[i] += v * p[i]
    if total <= 0:
        return (0.0, 0.0, 0.0)
    return (acc[0] / total, acc[1] / total, acc[2] / total)
