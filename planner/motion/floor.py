"""The floor as the base sees it: the 2D map of footprints, the base's validity on it, doors' fronts.

What the base can hit is read from the perceived boxes (everything standing on the floor), a
door's leaf and its cabinet apart; the base is a rectangle and its arms at home another in front
of it. Base moves and the look-aheads that draw stances for a later arm action share these.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from stamp.planner.motion.context import Ctx
from stamp.planner.motion.geometry import wrap_angle, yaw_of
from stamp.planner.motion.message import BehaviorMessage, ObjectMsg
from stamp.sim.types import BASE_JOINTS

BASE_HALF = (0.25, 0.23)  # the base's footprint (half sizes, m) as the 2D map sees it
BASE_CLEARANCE = 0.03
BASE_HEIGHT = 0.35  # objects whose box starts above this pass over the base (things on tables)
HAND_HEIGHT = 0.8  # the arms at home pass over furniture lower than this (a table)
DOOR_CLOSED = math.radians(10.0)
ARMS_CENTRE, ARMS_HALF = (0.33, -0.015), (0.12, 0.265)  # the arms at home, in the base frame (m)
LEAF_PAST_HANDLE = 0.08  # a door leaf reaches this far past its handle (the handle sits near its free edge)
STANCE_REACH = (0.22, 0.45)  # drawn stances: the acting shoulder this far (horizontally) from where the next arm action works


def closed_door_handle(tgt: ObjectMsg | None) -> tuple[np.ndarray, float] | None:
    """The handle centre of ``tgt``'s closed door and the yaw of the door's outward normal, if it has one."""
    if tgt is None or tgt.hinge is None or tgt.door_angle is None or tgt.door_angle > DOOR_CLOSED:
        return None
    h = tgt.affordance("door_handle")
    if h is None:
        return None
    p = np.asarray(h.pose.xyz)
    yaw = tgt.pose.rpy[2]
    ax = np.array([math.cos(yaw), math.sin(yaw)])  # the object's x axis; the door is on one side of it
    side = 1.0 if float(np.dot(p[:2] - np.asarray(tgt.pose.xyz[:2]), ax)) > 0 else -1.0
    return p, yaw_of(side * ax)


def front_of(o: ObjectMsg) -> np.ndarray | None:
    """The outward normal (xy unit vector) of the side of ``o`` its door's hinge is on, if it has a door."""
    if o.hinge is None:
        return None
    yaw = o.pose.rpy[2]
    ax = np.array([math.cos(yaw), math.sin(yaw)])
    return ax if float(np.dot(np.asarray(o.hinge[0][:2]) - np.asarray(o.pose.xyz[:2]), ax)) > 0 else -ax


def split_door(o: ObjectMsg) -> list[tuple[float, float, float, float]]:
    """An open door's cabinet and its door leaf as separate boxes (their union box would hide the opening).

    The cabinet is the union box cut at the hinge's plane (exact for a cabinet square to the world
    axes); the leaf is a row of small boxes from the hinge along the leaf (the closed leaf lies across
    the front, the open one turned out by the door's angle) to past the handle, and one box round the
    handle, which stands off the leaf's face.
    """
    x0, y0, x1, y1 = o.box[0][0], o.box[0][1], o.box[1][0], o.box[1][1]
    front, handle = front_of(o), o.affordance("door_handle")
    if front is None or handle is None or o.door_angle is None or o.door_angle <= DOOR_CLOSED:
        return [(x0, y0, x1, y1)]
    h = np.asarray(o.hinge[0][:2])  # type: ignore[index]
    cut = [x0, y0, x1, y1]
    k = int(np.argmax(np.abs(front)))
    if front[k] > 0:
        cut[2 + k] = min(cut[2 + k], h[k] + 0.03)
    else:
        cut[k] = max(cut[k], h[k] - 0.03)
    out = [tuple(cut)]
    hp = np.asarray(handle.pose.xyz[:2])
    # the closed leaf's direction: from the hinge across the front, towards the cabinet's middle (not
    # towards the handle: a door opened past 90 degrees has brought the handle round behind the hinge)
    across = np.array([-front[1], front[0]])
    if float(np.dot(np.array([(x0 + x1) / 2, (y0 + y1) / 2]) - h, across)) < 0:
        across = -across
    a = float(o.door_angle)
    u = max((math.cos(a) * across + s * math.sin(a) * front for s in (1.0, -1.0)),
            key=lambda d: float(np.dot(d, front)))  # turned out in front of the cabinet
    length = max(float(np.dot(hp - h, u)), 0.0) + LEAF_PAST_HANDLE
    n = max(1, int(math.ceil(length / 0.05)))
    for p in [h + u * (length * i / n) for i in range(n + 1)] + [hp]:
        out.append((p[0] - 0.03, p[1] - 0.03, p[0] + 0.03, p[1] + 0.03))
    return out  # type: ignore[return-value]


def footprints(msg: BehaviorMessage) -> tuple[list[tuple[float, float, float, float]], list[tuple[float, float, float, float]]]:
    """The 2D map: xy boxes of everything the base could hit; and what the arms at home could hit, out in
    front of the base: door leaves, and the bodies of the other things standing on the floor that rise
    above the hands and have no inside to reach into (a person beside the table; a cabinet's opening is
    where the arms work, its walls are the arm motions' own checks; the target's own room to work is the
    stance's concern)."""
    out, tall = [], []
    target = msg.target_object.name if msg.target_object else None
    for o in (*msg.static_objects, *msg.dynamic_objects, *([msg.target_object] if msg.target_object else [])):
        if o.box[0][2] < BASE_HEIGHT:
            own = split_door(o)
            tall.extend(own[1:])
            # a person's held-out arm passes over the base: the base map keeps the low parts (the
            # arm motions' own collision checks see the arm)
            body = o.footprint if o.footprint is not None and o.hinge is None else own[0]
            out.append(body)
            if o.box[1][2] > HAND_HEIGHT and o.name != target and o.affordance("contain") is None and body not in tall:
                tall.append(body)
    return out, tall


def rect_hits_box(cx: float, cy: float, yaw: float, hx: float, hy: float, box: tuple[float, float, float, float]) -> bool:
    """The rectangle (centre, yaw, half sizes) overlaps the axis-aligned box (separating axes)."""
    x0, y0, x1, y1 = box
    bhx, bhy = (x1 - x0) / 2, (y1 - y0) / 2
    dx, dy = cx - (x0 + x1) / 2, cy - (y0 + y1) / 2
    ca, sa = math.cos(yaw), math.sin(yaw)
    if abs(dx) > hx * abs(ca) + hy * abs(sa) + bhx or abs(dy) > hx * abs(sa) + hy * abs(ca) + bhy:
        return False  # separated along a world axis
    if abs(dx * ca + dy * sa) > hx + bhx * abs(ca) + bhy * abs(sa):
        return False  # ... or along the rectangle's own
    return abs(-dx * sa + dy * ca) <= hy + bhx * abs(sa) + bhy * abs(ca)


def _centred(boxes: Sequence[tuple[float, float, float, float]]) -> list[tuple[float, float, float, float]]:
    """Boxes as (centre x, centre y, half x, half y)."""
    return [((x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2) for x0, y0, x1, y1 in boxes]


def _hits_any(cx: float, cy: float, ca: float, sa: float, hx: float, hy: float,
              centred: Sequence[tuple[float, float, float, float]]) -> bool:
    """:func:`rect_hits_box` over many boxes (given by :func:`_centred`), the rectangle's turn (cos, sin) taken once."""
    aca, asa = abs(ca), abs(sa)
    wx, wy = hx * aca + hy * asa, hx * asa + hy * aca
    for bx, by, bhx, bhy in centred:
        dx, dy = cx - bx, cy - by
        if abs(dx) > wx + bhx or abs(dy) > wy + bhy:
            continue
        if abs(dx * ca + dy * sa) > hx + bhx * aca + bhy * asa:
            continue
        if abs(-dx * sa + dy * ca) <= hy + bhx * asa + bhy * aca:
            return True
    return False


def base_validity(boxes: Sequence[tuple[float, float, float, float]], clearance: float = BASE_CLEARANCE,
                  tall: Sequence[tuple[float, float, float, float]] = ()) -> Callable[[Sequence[float]], bool]:
    """(x, y, yaw) -> the base rectangle, grown by ``clearance``, overlaps no box; nor do the robot's upper
    body (over the base) and its arms (at home, reaching out in front of it) overlap a ``tall`` box (a door
    leaf at their height)."""
    hx, hy = BASE_HALF[0] + clearance, BASE_HALF[1] + clearance
    (ox, oy), (ax, ay) = ARMS_CENTRE, ARMS_HALF
    low, high = _centred(boxes), _centred(tall)

    def valid(q: Sequence[float]) -> bool:
        x, y, yaw = q[0], q[1], q[2]
        c, s = math.cos(yaw), math.sin(yaw)
        if _hits_any(x, y, c, s, hx, hy, low):
            return False
        if _hits_any(x, y, c, s, hx, hy, high):  # the torso and shoulders stand over the base
            return False
        cx, cy = x + ox * c - oy * s, y + ox * s + oy * c
        return not _hits_any(cx, cy, c, s, ax + clearance, ay + clearance, high)

    return valid


def in_base_frame(ctx: Ctx, p: Sequence[float]) -> tuple[float, float]:
    """A world point's (x, y) in the base frame as the base stands now."""
    bx, by, yaw = ctx.joint_positions(BASE_JOINTS)
    dx, dy = p[0] - bx, p[1] - by
    return (dx * math.cos(yaw) + dy * math.sin(yaw), -dx * math.sin(yaw) + dy * math.cos(yaw))


def path_free(valid: Callable[[Sequence[float]], bool], path: Sequence[Sequence[float]], step: float = 0.02) -> bool:
    """Every segment of a base path free on the 2D map (the base validity is a plain function)."""
    for a, b in zip(path, path[1:]):
        n = max(1, int(math.ceil(max(abs(x - y) for x, y in zip(a, b)) / step)))
        if not all(valid([x + (y - x) * k / n for x, y in zip(a, b)]) for k in range(1, n + 1)):
            return False
    return True


def yaw_in_limits(path: list[tuple[float, ...]]) -> list[tuple[float, ...]]:
    """The path with its yaw inside the base joint's limits (-pi..pi): shifted by a full turn if
    that fits, else each yaw wrapped (the base turns the other way round where it would cross pi)."""
    yaws = [q[2] for q in path]
    for k in (0, -1, 1):
        if all(-math.pi <= y + 2 * math.pi * k <= math.pi for y in yaws):
            return [(q[0], q[1], q[2] + 2 * math.pi * k) for q in path]
    return [(q[0], q[1], wrap_angle(q[2])) for q in path]
