"""Handover offers along the person's sweep (issue 12): the object goes above where the palm will be,
lower along the arm's sweep too, but not at the very bottom of the sweep, where the hand could not come
up under it -- except a loaded tray, offered low first. Plain data and a fake robot, no simulator."""

from __future__ import annotations

import numpy as np

from stamp.planner.motion.message import AffordanceMsg, BehaviorMessage, ObjectMsg, Pose6D
from stamp.planner.motion.transfer import HAND_CLEARANCE, offer_poses

SWEEP = ((-0.47, -0.64, 1.19), (-0.52, -0.64, 1.10), (-0.58, -0.64, 1.01), (-0.62, -0.64, 0.96), (-0.68, -0.64, 0.92))


class _Robot:
    """What offer_poses asks of the robot: the tool pose, a shoulder, the base joints."""

    def tool_pose(self, hand):
        return (0.3, -0.2, 0.95), (0.0, 0.0, 0.0, 1.0)

    def shoulder(self, hand):
        return (0.05, -0.22, 1.05)

    def joint_positions(self, names):
        return tuple(0.0 for _ in names)


def _msg(obj: ObjectMsg, *others: ObjectMsg) -> BehaviorMessage:
    return BehaviorMessage("transfer_object", "TransferObject", "right_arm", "right_hand", None, Pose6D(SWEEP[0]),
                           goal_name="person_reach", goal_object="obj_human", target_object=obj, held_object=obj.name,
                           dynamic_objects=others, person_reach=SWEEP)


def _offered_heights(msg: BehaviorMessage) -> set[float]:
    cands = offer_poses(msg, _Robot(), "right_hand")
    assert not isinstance(cands, str), cands
    obj = msg.target_object
    rel = np.asarray(_Robot().tool_pose("right_hand")[0]) - np.asarray(obj.pose.xyz)
    # the object's frame (its base) is the tool point less the tool's offset (turned about z only: same height)
    return {round(float(p[2] - rel[2]), 3) for _, p in cands}


def test_a_cup_is_offered_along_the_sweep_but_not_at_its_bottom() -> None:
    cup = ObjectMsg("obj_cup", Pose6D((0.3, -0.2, 0.9)), ((0.26, -0.24, 0.9), (0.34, -0.16, 1.0)))
    heights = _offered_heights(_msg(cup))
    assert round(SWEEP[0][2] + HAND_CLEARANCE, 3) in heights  # at the held-out hand
    assert round(SWEEP[3][2] + HAND_CLEARANCE, 3) in heights  # lower along the sweep
    assert round(SWEEP[-1][2] + HAND_CLEARANCE, 3) not in heights  # not where the sweep ends


def test_a_loaded_tray_may_go_to_the_bottom_of_the_sweep() -> None:
    support = AffordanceMsg("aff_tray_support", "support", Pose6D((0.3, -0.2, 0.905)), (0.3, 0.4, 0.01))
    tray = ObjectMsg("obj_tray", Pose6D((0.3, -0.2, 0.88)), ((0.15, -0.4, 0.88), (0.45, 0.0, 0.91)), (support,))
    milk = ObjectMsg("obj_milk", Pose6D((0.3, -0.2, 0.91)), ((0.265, -0.235, 0.91), (0.335, -0.165, 1.1)))
    assert round(SWEEP[-1][2] + HAND_CLEARANCE, 3) in _offered_heights(_msg(tray, milk))
