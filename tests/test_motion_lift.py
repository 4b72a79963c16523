"""Lifts off a support (issue 12): what an object rests on is read from perceived boxes and support
surfaces (a shelf inside a cabinet, whose box top is far above it), and a lift of an object standing
against a neighbour also goes a little away from it. Plain data, no simulator."""

from __future__ import annotations

import numpy as np

from stamp.planner.motion.message import AffordanceMsg, BehaviorMessage, ObjectMsg, Pose6D
from stamp.planner.motion.skills import LIFT_AWAY_M, lift_rises, support_surfaces, supports_of, touching


def _obj(name: str, lo, hi, static: bool = False, affordances=()) -> ObjectMsg:
    c = tuple((a + b) / 2 for a, b in zip(lo, hi))
    return ObjectMsg(name, Pose6D((c[0], c[1], lo[2])), (tuple(lo), tuple(hi)), tuple(affordances), static)


SHELF = AffordanceMsg("aff_shelf", "support", Pose6D((2.39, 1.2, 0.86)), (0.40, 0.54, 0.02))
FRIDGE = _obj("obj_fridge", (2.11, 0.9, 0.0), (2.62, 1.5, 1.35), static=True, affordances=(SHELF,))
TABLE = _obj("obj_table", (0.0, 0.0, 0.0), (1.0, 0.8, 0.73), static=True)
JUICE = _obj("obj_juice", (2.236, 1.189, 0.85), (2.301, 1.254, 1.016))
MILK = _obj("obj_milk", (2.301, 1.135, 0.85), (2.371, 1.206, 1.046))  # against the juice's +x side
CUP = _obj("obj_cup", (0.4, 0.3, 0.73), (0.48, 0.38, 0.83))


def _msg(target: ObjectMsg, *others: ObjectMsg, destination: ObjectMsg | None = None) -> BehaviorMessage:
    return BehaviorMessage("approach_arm", "ApproachToObject", "right_arm", "right_hand", None, None, target_object=target,
                           destination=destination, static_objects=tuple(o for o in others if o.static),
                           dynamic_objects=tuple(o for o in others if not o.static))


def test_a_shelf_inside_a_cabinet_is_the_support_at_its_own_height() -> None:
    assert support_surfaces(_msg(JUICE, FRIDGE, MILK), JUICE) == [("obj_fridge", 0.85)]
    assert supports_of(_msg(CUP, TABLE), CUP) == ["obj_table"]  # a table: its box top
    lifted = _obj("obj_juice", (2.236, 1.189, 0.95), (2.301, 1.254, 1.116))
    assert supports_of(_msg(lifted, FRIDGE), lifted) == []  # carried in the air: on nothing


def test_a_lift_goes_up_and_away_from_the_neighbour_it_stands_against() -> None:
    msg = _msg(JUICE, FRIDGE, MILK)
    assert [o.name for o in touching(msg, JUICE)] == ["obj_milk"]  # not the fridge round it, not the shelf under it
    straight, away = lift_rises(msg, JUICE, 0.07)
    assert straight == (0.0, 0.0, 0.07)
    d = np.asarray(away[:2])
    assert abs(float(np.linalg.norm(d)) - LIFT_AWAY_M) < 1e-9 and away[2] == 0.07
    from_milk = np.asarray([(JUICE.box[0][i] + JUICE.box[1][i] - MILK.box[0][i] - MILK.box[1][i]) / 2 for i in (0, 1)])
    assert float(d @ from_milk) > 0  # away from the milk
    # the blocked object named as the destination (a relocation's message) counts as a neighbour too
    assert [o.name for o in touching(_msg(JUICE, FRIDGE, destination=MILK), JUICE)] == ["obj_milk"]
    # nothing beside it: the straight lift only
    assert lift_rises(_msg(CUP, TABLE), CUP, 0.07) == [(0.0, 0.0, 0.07)]
