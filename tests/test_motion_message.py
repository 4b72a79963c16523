"""The behavior message builder: arguments read by what they name, constraints applied and recorded."""

from __future__ import annotations

import pytest

from stamp.planner.motion.registry import BEHAVIORS, behavior_of, get_behavior
from stamp.reasoner.errors import StampError
from stamp.planner.motion.message import AffordanceMsg, ObjectMsg, Pose6D, WorldView, build_message, parse_constraints


def _obj(name: str, xyz, static: bool = False, affs=()) -> ObjectMsg:
    x, y, z = xyz
    return ObjectMsg(name, Pose6D(xyz), ((x - 0.05, y - 0.05, z), (x + 0.05, y + 0.05, z + 0.1)), tuple(affs), static)


VIEW = WorldView(
    objects={
        "obj_cup": _obj("obj_cup", (0.5, -0.2, 0.73), affs=[AffordanceMsg("aff_cup_handle", "grasp", Pose6D((0.56, -0.2, 0.78)), (0.03, 0.01, 0.06))]),
        "obj_coffee": _obj("obj_coffee", (0.45, 0.2, 0.73)),
        "obj_mug": _obj("obj_mug", (0.5, 0.0, 0.73)),
        "obj_table": _obj("obj_table", (0.75, 0.0, 0.0), static=True),
        "obj_human": _obj("obj_human", (0.3, -0.75, 0.0), static=True),
    },
    base=(0.0, 0.0, 0.0),
    tools={"right_hand": Pose6D((0.4, -0.25, 0.9))},
    holding={"right_hand": "obj_cup"},
    person_hands={"obj_human": {"right": (0.5, -0.5, 1.0), "left": (0.1, -0.5, 0.8)}},
    extended={"obj_human": "right"},
)


def test_constraints_come_as_pairs_or_atoms():
    assert parse_constraints(["constraint(hold_object,affordance,wrap)", ("robot_group", "dual_arm")]) == (
        ("affordance", "wrap"), ("robot_group", "dual_arm"))
    with pytest.raises(ValueError, match="not a constraint atom"):
        parse_constraints(["affordance=wrap"])


def test_transfer_constraints_change_group_goal_and_part():
    plain = build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"], [], VIEW)
    assert plain.behavior == "TransferObject" and plain.robot_group == "right_arm"
    assert plain.held_object == "obj_cup" and plain.goal_position == VIEW.objects["obj_human"].pose
    social = build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"],
                           ["constraint(transfer_object,robot_group,dual_arm)", ("goal_position", "person_hand"),
                            ("affordance", "grasp")], VIEW)
    assert social.robot_group == "dual_arm"
    assert social.goal_name == "person_hand" and social.goal_position.xyz == (0.5, -0.5, 1.0)
    assert social.goal_object == "obj_human" and social.target_affordance == "grasp"
    assert set(social.constraints) == {("robot_group", "dual_arm"), ("goal_position", "person_hand"), ("affordance", "grasp")}
    assert "obj_table" in {o.name for o in social.static_objects}
    assert social.as_dict()["constraints"]


def test_pour_target_object_is_the_receiving_container():
    msg = build_message("pour_object", ["right_hand", "obj_coffee", "obj_cup", "obj_table"], [("target_object", "obj_mug")], VIEW,
                        behavior_of("pour_object"))
    assert msg.target_object.name == "obj_coffee" and msg.destination.name == "obj_mug"
    assert msg.behavior == "PourObject"  # the action library's behavior/2


def test_base_may_go_to_a_person_and_every_primitive_has_a_behavior():
    msg = build_message("approach_base", ["obj_human"], [], VIEW)
    assert msg.robot_group == "base" and msg.target_object.name == "obj_human"
    # every primitive of the action library names a behavior module that is registered
    for prim in ("approach_arm", "approach_base", "move_base", "close_hand", "open_hand", "transfer_object", "pour_object",
                 "open_door", "close_door", "putup_object", "putin_object", "relocate_obstacle", "move_arm"):
        assert behavior_of(prim) in BEHAVIORS
    assert get_behavior("PutObject") is BEHAVIORS["PlaceObject"]
    with pytest.raises(StampError, match="no behavior module"):
        get_behavior("Juggle")
