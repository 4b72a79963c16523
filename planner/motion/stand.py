"""Where the base may stand to work at a target: room to work, the person's hand within reach, stances.

A base move and the look-ahead of a grasp (is there a stance from which the handover it is for can
follow?) draw stances the same way: the natural ones facing the target from its approach side
first, then stances drawn round where the next arm action works, on a floor map that leaves room
for the arms (a grown footprint of a fridge or a person, the person's hand out in front of the base).
"""

from __future__ import annotations

import itertools
import math
from typing import Callable, Sequence

import numpy as np

from stamp.planner.motion.floor import (BASE_HEIGHT, HAND_HEIGHT, STANCE_REACH, base_validity, closed_door_handle, front_of, rect_hits_box,
                                  split_door)
from stamp.planner.motion.geometry import wrap_angle, yaw_of
from stamp.planner.motion.message import BehaviorMessage, ObjectMsg
from stamp.planner.motion.samplers import stances
from stamp.planner.motion.skills import centre as _centre

Valid = Callable[[Sequence[float]], bool]
Box2 = tuple[float, float, float, float]

WORK_GAP = 0.3  # room between the base and a floor-standing target, for the arms to work in
HAND_REACH_M = 0.46  # a held-out hand served from where the base centre is at most this far (horizontally)
PERSON_MARGIN = 0.12  # ... but only this much from a person whose held-out hand is served
DOOR_GAP = 0.2  # room between the base and a closed door: the hands at home reach 0.18 m past the base, the handle must stay in reach
HANDOVER_M = 0.32  # the base centre this far from where the person's hand goes: the arm offers it in front
OFFER_SHORT = 0.8  # a tray held by its handle comes this fraction of the way from the person's centre to the held-out hand
ONE_ARM = (0.33, 0.21), (0.12, 0.09)  # the left arm at home (mirror for the right), base frame (m)
OPEN_GAP = 0.12  # ... and an open cabinet: the hands at home stay out of it, the arm reaches in
MAX_LOOK = 16  # stances whose next arm action is checked before the base move gives up
AVOID_M = 0.12  # a stance this near one the rules rule out counts as that one


def base_goal(msg: BehaviorMessage, valid: Callable[[Sequence[float]], bool], baseline: bool, standoff: float = 0.32,
              offer: Sequence[float] | None = None, offer_valid: Callable[[Sequence[float]], bool] | None = None
              ) -> list[tuple[float, float, float]]:
    """Base poses facing the target from its approach side, as close as the map allows.

    :param offer: base-frame (x, y) of what the hands carry, held off-centre (a tray by its handle):
        driving to a person, the base first tries to stand where that comes before the person's hand
        (checked with ``offer_valid``, default ``valid``).
    """
    if msg.goal_position is not None and msg.target_object is None:
        g = msg.goal_position
        return [(g.xyz[0], g.xyz[1], g.rpy[2])]
    tgt = msg.target_object
    if tgt is None:
        return []
    c = _centre(tgt) if msg.goal_name != "person_hand" else np.asarray(msg.goal_position.xyz)  # type: ignore[union-attr]
    if tgt.footprint is not None and msg.goal_name != "person_hand":  # stand off the body, not its held-out arm
        f = tgt.footprint
        c = np.array([(f[0] + f[2]) / 2, (f[1] + f[3]) / 2, c[2]])
    cur = msg.current_position.xyz if msg.current_position else (0.0, 0.0, 0.0)
    home = yaw_of(np.asarray(cur[:2]) - c[:2])  # from the target towards where the robot is now
    if msg.person_reach and offer is not None:  # a tray is served from the person's front, where their hands reach out
        home = yaw_of(np.mean(np.asarray(msg.person_reach, float)[:, :2], axis=0) - c[:2])
    door = closed_door_handle(tgt)
    front = front_of(tgt)
    on_it = standing_on(msg, tgt)
    if on_it is not None and door is None and front is None:  # a table: stand by what stands on it, square to its nearest side
        c = on_it
        x0, y0, x1, y1 = tgt.box[0][0], tgt.box[0][1], tgt.box[1][0], tgt.box[1][1]
        sides = [(c[0] - x0, math.pi), (x1 - c[0], 0.0), (c[1] - y0, -math.pi / 2), (y1 - c[1], math.pi / 2)]
        home = min(sides, key=lambda e: e[0] - 0.05 * math.cos(wrap_angle(e[1] - home)))[1]
    if door is not None:  # a closed door is opened by its handle: face the handle, square to the door
        c, home = door[0], door[1]
    elif front is not None:  # an open one: face the opening, square to it
        inside = tgt.affordance("contain")
        c, home = (np.asarray(inside.pose.xyz) if inside else c), yaw_of(front)
    found = []
    if offer is not None and msg.person_reach:
        found = offering_poses(msg, offer_valid or valid, c, home, offer)
    offsets = [math.radians(d) for d in range(-150, 181, 30)]
    # beside an open door the arms may need the base shifted along the opening, away from the leaf
    shifts = (0.0, 0.04, -0.04, 0.08, -0.08) if front is not None and door is None else (0.0,)
    if on_it is not None and door is None and front is None:
        # by a table, one arm (at home) must stay clear of what stands there; the tie goes to the
        # tray standing before the right arm (the action library prefers the right hand)
        shifts = (0.0, -0.06, 0.06, -0.12, 0.12, -0.18, 0.18)
    for off in offsets:
        a = home + off
        u = np.array([math.cos(a), math.sin(a)])
        for shift in shifts:
            for k in range(45):  # march out until the footprint is free, but stay within reach
                d = standoff + 0.02 * k
                q = (float(c[0] + u[0] * d - u[1] * shift), float(c[1] + u[1] * d + u[0] * shift), wrap_angle(a + math.pi))
                if valid(q):
                    found.append((d + 0.15 * abs(off) + 0.5 * abs(shift) + (1e-3 if shift > 0 else 0.0), q))
                    break
    if baseline:
        return [q for _, q in found]
    return [q for _, q in sorted(found)]


def offering_poses(msg: BehaviorMessage, valid: Callable[[Sequence[float]], bool], c: np.ndarray, home: float,
                    offer: Sequence[float]) -> list[tuple[float, tuple[float, float, float]]]:
    """Base poses facing the person that bring the carried object (base-frame ``offer``) in front of one of
    the person's hands, a little short of where it is held out (the person reaches the rest), ranked first."""
    out = []
    for p in msg.person_reach:
        p_near = c[:2] + (np.asarray(p[:2]) - c[:2]) * OFFER_SHORT  # the hand lower on its arm's sweep is nearer the body
        for off in (0.0, -0.3, 0.3, -0.6, 0.6):
            yaw = wrap_angle(home + off + math.pi)
            r = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
            for back in (0.0, 0.05, 0.1, 0.15):
                xy = p_near - r @ (np.asarray(offer[:2]) + np.array([back, 0.0]))
                q = (float(xy[0]), float(xy[1]), yaw)
                if valid(q):
                    out.append((-10.0 + 0.1 * abs(off) + back, q))  # before any other stand-off
                    break
    return out


def standing_on(msg: BehaviorMessage, support: ObjectMsg) -> np.ndarray | None:
    """The centre (xy, and the support's top) of the movable things standing on ``support``, if any."""
    aff = support.affordance("support")
    if aff is None:
        return None
    top = aff.pose.xyz[2] + aff.size[2] / 2
    pts = [_centre(o) for o in msg.dynamic_objects
           if abs(o.box[0][2] - top) < 0.03 and all(support.box[0][i] < _centre(o)[i] < support.box[1][i] for i in (0, 1))]
    return np.mean(pts, axis=0) if pts else None


def things_on(msg: BehaviorMessage, support: ObjectMsg) -> list[tuple[float, float, float, float]]:
    """xy boxes of the movable things standing on ``support``."""
    aff = support.affordance("support")
    if aff is None:
        return []
    top = aff.pose.xyz[2] + aff.size[2] / 2
    return [(o.box[0][0], o.box[0][1], o.box[1][0], o.box[1][1]) for o in msg.dynamic_objects
            if abs(o.box[0][2] - top) < 0.03 and all(support.box[0][i] < _centre(o)[i] < support.box[1][i] for i in (0, 1))]


def one_arm_clear(valid: Callable[[Sequence[float]], bool], boxes: Sequence[tuple[float, float, float, float]]) -> Callable[[Sequence[float]], bool]:
    """``valid`` and one arm (at home) above none of ``boxes``: a carried thing lifts clear of the other arm."""
    (ox, oy), (hx, hy) = ONE_ARM

    def clear(q: Sequence[float], side: float) -> bool:
        c, s = math.cos(q[2]), math.sin(q[2])
        cx, cy = q[0] + ox * c - side * oy * s, q[1] + ox * s + side * oy * c
        return not any(rect_hits_box(cx, cy, q[2], hx, hy, b) for b in boxes)

    return lambda q: valid(q) and (clear(q, 1.0) or clear(q, -1.0))


def handover_room(valid: Callable[[Sequence[float]], bool], reach: Sequence[Sequence[float]],
                   need: float) -> Callable[[Sequence[float]], bool]:
    """``valid`` and the person's nearest held-out hand point at least ``need`` m from the base centre:
    room for the arm to offer there (a person's hand over the base cannot be served)."""
    pts = [(float(p[0]), float(p[1])) for p in reach]
    return lambda q: valid(q) and min(math.hypot(x - q[0], y - q[1]) for x, y in pts) >= need


def stand_validity(msg: BehaviorMessage, boxes: Sequence[Box2], tall: Sequence[Box2], valid: Valid,
                   carry: Callable[[Valid], Valid] | None = None, held_off: float = 0.0) -> tuple[Valid, Valid]:
    """Where the base may stand to work at ``msg``'s target (``goal``) and, serving a tray before the
    person's hand, where it may stand to offer it (``offer``): room to work at a floor-standing target,
    the person's held-out hand within easy reach, or out in front with room for the arm.

    :param carry: wraps a validity with what the carried load needs (it reaches out in front too).
    :param held_off: how far from the hand the frame of what it holds lies (a tray by its handle)."""
    goal_valid = valid
    tgt = msg.target_object
    if tgt is not None and tgt.box[0][2] < BASE_HEIGHT and tgt.box[1][2] > HAND_HEIGHT:
        # standing on the floor and taller than the hands reach over (a person, a fridge): leave room to work
        g = WORK_GAP if tgt.hinge is None else DOOR_GAP if closed_door_handle(tgt) is not None else OPEN_GAP
        if msg.goal_name == "person_hand":  # the work is at the held-out hand, not at the body: only a personal margin
            g = PERSON_MARGIN
        b0 = split_door(tgt)[0]
        if msg.goal_name == "person_hand" and tgt.footprint is not None and tgt.hinge is None:
            b0 = tgt.footprint  # the body, not its bounds with the held-out arm (the map has the footprint too)
        grown = [b for b in boxes if b != b0] + [(b0[0] - g, b0[1] - g, b0[2] + g, b0[3] + g)]
        goal_valid = base_validity(grown, tall=tall)
        if carry is not None:
            goal_valid = carry(goal_valid)
    any_stand = goal_valid
    if msg.goal_name == "person_hand" and msg.goal_position is not None:  # the held-out hand within the arm's easy reach
        hx, hy = msg.goal_position.xyz[0], msg.goal_position.xyz[1]
        goal_valid = lambda q: math.hypot(q[0] - hx, q[1] - hy) <= HAND_REACH_M and any_stand(q)  # noqa: E731
    offer_valid = goal_valid
    if msg.person_reach:  # a handover follows: the person's hand out in front, not over the base
        goal_valid = handover_room(goal_valid, msg.person_reach, HANDOVER_M + held_off)
    on = things_on(msg, tgt) if tgt is not None else []
    if on:
        goal_valid = one_arm_clear(goal_valid, on)
    return goal_valid, offer_valid


def stance_pool(msg: BehaviorMessage, goal_valid: Valid, offer_valid: Valid, point: Sequence[float] | None,
                home_yaw: float, shoulder: Sequence[float], seed: int, offer: Sequence[float] | None = None,
                baseline: bool = False, limit: int | None = MAX_LOOK) -> list[tuple[float, float, float]]:
    """The stances a base move tries, in order: the natural ones facing the target, then (when an arm
    action follows at ``point``) stances drawn round it with the acting ``shoulder`` (base frame) in reach;
    at most ``limit``, none where the rules said not to stand again (``msg.avoid_stances``)."""
    goals = base_goal(msg, goal_valid, baseline, offer=offer, offer_valid=offer_valid)
    more = iter(())
    if point is not None:
        more = (st.pose for st in stances(point, STANCE_REACH, goal_valid, home_yaw, seed=seed, offset=shoulder))
    pool = list(itertools.islice(itertools.chain(goals, more), limit))
    return [g for g in pool if not any(math.hypot(g[0] - x, g[1] - y) < AVOID_M for x, y in msg.avoid_stances)]
