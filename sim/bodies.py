"""Bodies from the ontology's shape parts: compound collision and visual shapes, multibody links for jointed parts.

Every scene object is built the same way from its :class:`sim.types.BodySpec`, with no Python per
object class: parts without a joint form the base (one compound shape), each jointed part becomes a
link (revolute about ``joint.axis`` through ``joint.origin``, or rigidly attached to its parent part
when the axis is zero). Hollow parts are composed of boxes so that cups and cabinets really hold
particles and things.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from sim import bullet
from sim.errors import SimError
from sim.types import BodySpec, Part

HOLLOW_SEGMENTS = 14  # wall boxes of a hollow cylinder (enough that 6 mm particles cannot slip between)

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


def _shape_arrays(c: Any, parts: Sequence[Part], frame: tuple[tuple[float, ...], tuple[float, ...]]) -> tuple[int, int, float]:
    """Compound collision and visual shapes of parts, expressed in ``frame`` (object frame -> link frame); and their volume."""
    inv_p, inv_q = bullet.invert(*frame)
    kinds, dims, poss, orns, colors = [], [], [], [], []
    volume = 0.0
    for part in parts:
        for geom, d, p, q in primitives(part):
            lp, lq = bullet.multiply(inv_p, inv_q, p, q)
            kinds.append(geom)
            dims.append(d)
            poss.append(lp)
            orns.append(lq)
            colors.append(part.rgba)
            volume += _volume(geom, d)
    col_kw = dict(shapeTypes=kinds, collisionFramePositions=poss, collisionFrameOrientations=orns,
                  halfExtents=[d if g == bullet.GEOM_BOX else (0, 0, 0) for g, d in zip(kinds, dims)],
                  radii=[d[0] if g != bullet.GEOM_BOX else 0.0 for g, d in zip(kinds, dims)],
                  lengths=[d[1] if g == bullet.GEOM_CYLINDER else 0.0 for g, d in zip(kinds, dims)])
    col = c.createCollisionShapeArray(**col_kw)
    vis = c.createVisualShapeArray(shapeTypes=kinds, visualFramePositions=poss, visualFrameOrientations=orns,
                                   halfExtents=col_kw["halfExtents"], radii=col_kw["radii"], lengths=col_kw["lengths"],
                                   rgbaColors=colors)
    return col, vis, volume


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


def build(c: Any, spec: BodySpec, pose: tuple[tuple[float, ...], tuple[float, ...]], link_mass: float = 2.0) -> Built:
    """Create the multibody of a scene object at ``pose`` (position, quaternion) in the world."""
    if not spec.parts:
        raise SimError(f"{spec.name}: no shape parts (give its class stamp:hasShapePart in kb/geometry.ttl)")
    fixed = [p for p in spec.parts if p.joint is None]
    jointed = [p for p in spec.parts if p.joint is not None]
    ident = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    if not fixed:
        raise SimError(f"{spec.name}: every part has a joint; one part must be the body's base")
    col, vis, _ = _shape_arrays(c, fixed, ident)
    built = Built(-1, spec, {p.name: -1 for p in fixed})
    # links in an order where each parent comes first
    ordered: list[Part] = []
    pending = list(jointed)
    while pending:
        progress = False
        for p in list(pending):
            parent = p.joint.parent if p.joint else ""
            if not parent or parent in built.link_of_part or any(o.name == parent for o in ordered):
                ordered.append(p)
                pending.remove(p)
                progress = True
        if not progress:
            raise SimError(f"{spec.name}: joint parents {[p.joint.parent for p in pending if p.joint]} name no part")
    link_cols, link_vis, parents, jtypes, axes, lpos, lorn = [], [], [], [], [], [], []
    frames: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {p.name: ident for p in fixed}
    for k, p in enumerate(ordered):
        j = p.joint
        assert j is not None
        origin = j.origin if any(j.origin) else p.pose.xyz
        frame = (tuple(origin), (0.0, 0.0, 0.0, 1.0))
        frames[p.name] = frame
        built.link_of_part[p.name] = k
        built.joint_frame[k] = frame
        lc, lv, _ = _shape_arrays(c, [p], frame)
        link_cols.append(lc)
        link_vis.append(lv)
        parent_name = j.parent or fixed[0].name
        parent_frame = frames[parent_name]
        parents.append(built.link_of_part[parent_name] + 1)  # pybullet: 0 = base, k+1 = link k
        rel_p, rel_q = bullet.multiply(*bullet.invert(*parent_frame), frame[0], frame[1])
        lpos.append(rel_p)
        lorn.append(rel_q)
        revolute = any(abs(a) > 1e-9 for a in j.axis)
        jtypes.append(bullet.JOINT_REVOLUTE if revolute else bullet.JOINT_FIXED)
        axes.append(tuple(j.axis) if revolute else (0, 0, 1))
        if revolute:
            built.revolute[p.name] = k
    com = _centre(fixed)
    body = c.createMultiBody(
        baseMass=spec.mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=pose[0], baseOrientation=pose[1], baseInertialFramePosition=com if spec.mass > 0 else (0, 0, 0),
        linkMasses=[link_mass] * len(ordered), linkCollisionShapeIndices=link_cols, linkVisualShapeIndices=link_vis,
        linkPositions=lpos, linkOrientations=lorn, linkInertialFramePositions=[(0, 0, 0)] * len(ordered),
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * len(ordered), linkParentIndices=parents,
        linkJointTypes=jtypes, linkJointAxis=axes)
    built.id = body
    for link in range(-1, len(ordered)):
        c.changeDynamics(body, link, lateralFriction=spec.friction, spinningFriction=0.001, rollingFriction=0.0001)
    for name, k in built.revolute.items():
        part = next(p for p in ordered if p.name == name)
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
