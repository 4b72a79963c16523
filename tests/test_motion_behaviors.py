"""Behaviors plan and execute in the knowledge base's scenes (headless, seeded)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from stamp.planner.motion.manager import BehaviorManager
from stamp.sim.perception import world_view
from stamp.planner.motion.message import build_message
from stamp.planner.app.bench_motion import scene_spec
from stamp.sim.types import BASE_JOINTS, SceneSpec
from stamp.sim.world import World

_SPECS: dict[str, SceneSpec] = {}


def make_world(scene: str) -> World:
    if scene not in _SPECS:  # parsing the ontology is the slow part; the World is rebuilt per test
        _SPECS[scene] = scene_spec(scene)
    return World(_SPECS[scene], seed=0)


def step(world: World, bm: BehaviorManager, name: str, args: list[str], cons: list[tuple[str, str]] = ()):
    msg = build_message(name, args, list(cons), world_view(world))
    res = bm.plan(msg)
    assert res.ok, f"{name}: {res.reason}"
    ex = bm.execute(res)
    assert ex.ok, f"{name}: {ex.message}"
    return res


@pytest.fixture()
def cup_world():
    w = make_world("cup_table")
    yield w
    w.close()


def _grasp_mug(w: World, bm: BehaviorManager, cons=(("affordance", "wrap"),)) -> None:
    res = step(w, bm, "approach_arm", ["right_hand", "obj_cup"], list(cons))
    centre, _, size = w.affordance_world("obj_cup", "wrap")
    tool = np.asarray(w.tool_pose("right_hand")[0])
    assert np.all(np.abs(tool - np.asarray(centre)) <= np.asarray(size) / 2 + 0.01), "tool not inside the wrap box"
    assert res.details["grasp"]
    step(w, bm, "close_hand", ["right_hand", "obj_cup"])
    assert w.held_by("right_hand") == "obj_cup"


def test_wrap_grasp_then_handle_first_transfer(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    z0 = w.body_pose("obj_cup")[0][2]
    _grasp_mug(w, bm)
    step(w, bm, "approach_base", ["obj_human"])  # the plan drives to the person before the handover
    res = step(w, bm, "transfer_object", ["right_hand", "obj_cup", "obj_human"], [("affordance", "grasp")])
    assert w.held_by("right_hand") is None  # handed over: the person holds it, the gripper let go
    assert "obj_cup" in (w.held_by("obj_human:left"), w.held_by("obj_human:right"))
    mug = np.asarray(w.body_pose("obj_cup")[0])
    assert mug[2] > z0 + 0.05  # lifted and carried
    handle = np.asarray(w.affordance_world("obj_cup", "grasp")[0])
    person = np.asarray(w.body_pose("obj_human")[0])
    a = math.atan2(*(handle - mug)[1::-1]) - math.atan2(*(person - mug)[1::-1])
    assert abs(math.degrees(math.remainder(a, 2 * math.pi))) <= 20.0
    assert res.planning_time > 0 and res.checks > 0


def test_dual_arm_transfer_ends_with_both_grippers_at_the_goal(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    _grasp_mug(w, bm, ())
    step(w, bm, "approach_base", ["obj_human"])
    res = step(w, bm, "transfer_object", ["right_hand", "obj_cup", "obj_human"], [("robot_group", "dual_arm")])
    assert len(res.details["joints"]) == 12  # one joint space for both arms
    mug = np.asarray(w.body_pose("obj_cup")[0])
    for hand in ("left_hand", "right_hand"):
        assert np.linalg.norm(np.asarray(w.tool_pose(hand)[0]) - mug) < 0.16, hand
    assert w.held_by("right_hand") is None
    assert "obj_cup" in (w.held_by("obj_human:left"), w.held_by("obj_human:right"))


def test_delivery_to_the_extended_hand(cup_world):
    w = cup_world
    w.set_person_hand("obj_human", "right", True)
    bm = BehaviorManager(w)
    _grasp_mug(w, bm, ())
    step(w, bm, "transfer_object", ["right_hand", "obj_cup", "obj_human"], [("goal_position", "person_hand")])
    hand = world_view(w).person_hands["obj_human"]["right"]
    gap = min(p[8] for p in w.client.getClosestPoints(w.body_id("obj_cup"), w.body_id("obj_human"), 0.2))
    assert gap <= 0.05
    assert np.linalg.norm(np.asarray(w.body_pose("obj_cup")[0]) - np.asarray(hand)) < 0.09


def test_move_base_arrives_within_2cm_and_2deg(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    res = step(w, bm, "approach_base", ["obj_human"])
    gx, gy, gyaw = res.details["goal"]
    x, y, yaw = w.joint_positions(BASE_JOINTS)
    assert math.hypot(x - gx, y - gy) <= 0.02
    assert abs(math.degrees(math.remainder(yaw - gyaw, 2 * math.pi))) <= 2.0
    assert (x, y) != (0.0, 0.0)


def test_infeasible_requests_fail_with_their_reason(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    wv = world_view(w)
    not_held = bm.plan(build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"], [], wv))
    assert not not_held.ok and not_held.reason == "object not held"
    # perception says the mug is 1.5 m further away: out of the arm's reach for every candidate
    mug = wv.objects["obj_cup"]
    shift = np.array([1.5, 0.0, 0.0])
    moved = replace(mug, pose=replace(mug.pose, xyz=tuple(np.asarray(mug.pose.xyz) + shift)),
                    box=(tuple(np.asarray(mug.box[0]) + shift), tuple(np.asarray(mug.box[1]) + shift)),
                    affordances=tuple(replace(a, pose=replace(a.pose, xyz=tuple(np.asarray(a.pose.xyz) + shift))) for a in mug.affordances))
    far_view = replace(wv, objects={**wv.objects, "obj_cup": moved})
    far = bm.plan(build_message("approach_arm", ["left_hand", "obj_cup"], [], far_view))
    assert not far.ok and far.reason in ("no IK solution", "goal in collision")
    missing = bm.plan(build_message("approach_arm", ["left_hand", "obj_cup"], [("affordance", "spout")], wv))
    assert not missing.ok and "no spout affordance" in missing.reason


def test_put_down_release_and_arm_home(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    _grasp_mug(w, bm, ())
    res = step(w, bm, "putup_object", ["right_hand", "obj_cup", "obj_table"])
    step(w, bm, "open_hand", ["right_hand"])
    step(w, bm, "move_arm", ["right_hand"])
    assert w.held_by("right_hand") is None
    cup = np.asarray(w.body_pose("obj_cup")[0])
    assert abs(cup[2] - w.affordance_world("obj_table", "support")[0][2]) < 0.03  # standing on the table
    assert np.linalg.norm(cup[:2] - np.asarray(res.details["place"][:2])) < 0.03
    home = bm.ctx.home(("right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"))
    assert np.allclose(w.joint_positions(("right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6")), home, atol=0.05)


def test_open_the_fridge_door_past_80_degrees():
    w = make_world("kitchen_fridge")
    try:
        bm = BehaviorManager(w)
        step(w, bm, "approach_base", ["obj_fridge"])
        step(w, bm, "approach_arm", ["left_hand", "obj_fridge"], [("affordance", "door_handle")])
        step(w, bm, "close_hand", ["left_hand"])
        assert w.held_by("left_hand") == "obj_fridge"
        step(w, bm, "open_door", ["left_hand", "obj_fridge"])
        assert math.degrees(w.door_angle("obj_fridge")) > 80.0
    finally:
        w.close()


def test_ik_keeps_the_turn_within_a_bound_when_asked(cup_world):
    # a level carry asks IK for the tool's turn within a few degrees, not the default 10: across a sweep of
    # tool poses, every answer under the bound is within it, and the bound never adds answers
    ctx = BehaviorManager(cup_world).ctx
    sh = np.asarray(ctx.shoulder("right_hand"))
    level = (0.0, 0.7071068, 0.0, 0.7071068)  # pointing along +x
    bound = math.radians(3.0)
    loose = tight = 0
    for dx in (0.3, 0.4, 0.5):
        for dy in (-0.2, 0.0, 0.2):
            for dz in (-0.3, -0.1, 0.1):
                p = (sh[0] + dx, sh[1] + dy, sh[2] + dz)
                a, b = ctx.ik("right_hand", p, level, quick=True), ctx.ik("right_hand", p, level, quick=True, turn_tol=bound)
                loose += a is not None
                if b is None:
                    continue
                tight += 1
                q = ctx.tool_pose_at("right_hand", ("right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"), b)[1]
                dot = abs(sum(x * y for x, y in zip(q, level)))
                assert 2.0 * math.acos(min(1.0, dot)) <= bound + 1e-6
    assert 0 < tight <= loose


def test_ik_keeps_the_position_within_a_bound_when_asked(cup_world):
    # a handover asks IK for the tool within a few mm of the offer, not the default 1 cm (the person's palm
    # takes what comes within a few cm of it): every answer under the bound is within it, and the bound
    # never adds answers
    ctx = BehaviorManager(cup_world).ctx
    sh = np.asarray(ctx.shoulder("right_hand"))
    level = (0.0, 0.7071068, 0.0, 0.7071068)
    names = ("right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6")
    loose = tight = 0
    for dx in (0.3, 0.4, 0.5, 0.6):
        for dy in (-0.2, 0.0, 0.2):
            for dz in (-0.3, -0.1, 0.1):
                p = (sh[0] + dx, sh[1] + dy, sh[2] + dz)
                a, b = ctx.ik("right_hand", p, level, quick=True), ctx.ik("right_hand", p, level, quick=True, pos_tol=0.002)
                loose += a is not None
                if b is None:
                    continue
                tight += 1
                assert math.dist(ctx.tool_pose_at("right_hand", names, b)[0], p) <= 0.002 + 1e-6
    assert 0 < tight <= loose


def test_a_load_carried_in_the_air_is_drawn_in_where_the_lift_has_no_room(cup_world):
    # the stow before a drive lifts what the hand holds off its support; an object already in the air
    # (carried there by the drive before) stands on nothing, so a lift with no room above it (something
    # just over the cup: here the person's body, moved there) is no reason to refuse the drive -- but
    # the same thing over a cup still on the table is: it cannot be lifted off
    from stamp.planner.motion.carry import carry_in
    from stamp.planner.motion.results import Recorder

    w = cup_world
    bm = BehaviorManager(w)
    ctx = bm.ctx
    _grasp_mug(w, bm)
    person = w.body_pose("obj_human")

    def board_over_cup(msg):  # the person's body lifted over the cup, its bottom 2 cm above the cup's top
        cup = next(o for o in msg.dynamic_objects if o.name == "obj_cup")
        body = msg.target_object  # the person the drive is for
        c = [(a + b) / 2 for a, b in zip(cup.box[0], cup.box[1])]
        mid = [(a + b) / 2 for a, b in zip(body.box[0], body.box[1])]
        return {"obj_human": ((person[0][0] + c[0] - mid[0], person[0][1] + c[1] - mid[1],
                               person[0][2] + cup.box[1][2] + 0.02 - body.box[0][2]), person[1])}

    msg = build_message("approach_base", ["obj_human"], [], world_view(w))
    with ctx.moved(board_over_cup(msg)):
        assert carry_in(ctx, Recorder("MoveBase", bm.options), msg, "right_hand", "obj_cup") is None
    # lifted well clear of the table, in the air: the message sees it on nothing
    names = ("right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6")
    p, q = ctx.tool_pose("right_hand")
    up = ctx.ik("right_hand", (p[0], p[1], p[2] + 0.12), q, seeds=[ctx.joint_positions(names)])
    assert up is not None
    w.set_joint_positions(names, up)
    msg = build_message("approach_base", ["obj_human"], [], world_view(w))
    with ctx.moved(board_over_cup(msg)):
        steps = carry_in(ctx, Recorder("MoveBase", bm.options), msg, "right_hand", "obj_cup")
        assert steps is not None, "a load in the air was refused for want of room to lift it"
        for st in steps:  # nothing raises it into the board
            z = [ctx.tool_pose_at("right_hand", st.trajectory.joint_names, qq)[0][2] for qq in st.trajectory.positions]
            assert max(z) <= p[2] + 0.12 + 0.01
