"""The milk in the fridge (paper cases 7-8), behavior by behavior: open the door with the planner's
hand, set the juice aside in the open fridge, take the milk out, put a carried object on the tray."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from stamp.planner.app.bench_motion import scene_spec
from stamp.planner.motion.manager import BehaviorManager
from stamp.planner.motion.floor import split_door
from stamp.planner.motion.message import build_message
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.results import Recorder
from stamp.planner.motion.transfer import offer_in_reach
from stamp.sim.types import BASE_JOINTS
from stamp.sim.perception import world_view
from stamp.sim.world import World

from motion_steps import step as _step

_SPEC: dict[str, object] = {}


def _world() -> World:
    if "spec" not in _SPEC:  # parsing the ontology is the slow part; the World is rebuilt per test
        _SPEC["spec"] = scene_spec("kitchen_fridge")
    return World(_SPEC["spec"], seed=0)  # type: ignore[arg-type]




def _open_fridge(w: World, bm: BehaviorManager, hand: str) -> None:
    """open_container's primitives as the task planner decomposes them (no affordance constraint)."""
    _step(w, bm, "approach_base", ["obj_fridge"])
    _step(w, bm, "approach_arm", [hand, "obj_fridge", "obj_fridge"])
    _step(w, bm, "close_hand", [hand])
    assert w.held_by(hand) == "obj_fridge"
    _step(w, bm, "open_door", [hand, "obj_fridge"])
    _step(w, bm, "open_hand", [hand])
    _step(w, bm, "approach_base", ["obj_fridge"])


@pytest.fixture()
def fridge():
    w = _world()
    yield w, BehaviorManager(w)
    w.close()


def test_the_right_hand_opens_the_door_and_the_base_faces_the_opening(fridge):
    w, bm = fridge
    _open_fridge(w, bm, "right_hand")
    assert math.degrees(w.door_angle("obj_fridge")) > 80.0, "the door swung back while the robot moved"
    x, y, yaw = w.robot.base_pose()
    assert abs(yaw) < math.radians(5) and x < 2.0, "the base does not face the fridge's opening"
    assert 0.95 < y < 1.45


def _move(w: World, name: str, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
    bid = w.body_id(name)
    p, q = w.client.getBasePositionAndOrientation(bid)
    w.client.resetBasePositionAndOrientation(bid, (p[0] + dx, p[1] + dy, p[2] + dz), q)


def _door_gap(w: World, name: str) -> float:
    """How far ``name`` stands from the fridge's door leaf (its box, along x, the door's normal)."""
    b = w.built("obj_fridge")
    leaf = w.client.getAABB(b.id, w.door_joint("obj_fridge"))
    return w.client.getAABB(w.body_id(name))[0][0] - leaf[1][0]


def test_a_bottle_leaning_on_the_closed_door_from_inside_does_not_block_its_opening(fridge):
    w, bm = fridge
    _move(w, "obj_juice", dx=-_door_gap(w, "obj_juice") - 0.0002)  # touching the leaf's inner face
    _open_fridge(w, bm, "right_hand")
    assert math.degrees(w.door_angle("obj_fridge")) > 80.0


def test_a_relocation_place_keeps_the_blocked_grasp_free_only_where_the_arm_reaches_it(fridge):
    # the juice's place must leave the milk's grasp free, as the arm reaches it from where the base stands;
    # from a stance the milk is out of reach from, the grasp says nothing (the base stands elsewhere for it)
    from stamp.planner.motion.place import _frees
    from stamp.planner.motion.samplers import Placement

    w, bm = fridge
    _open_fridge(w, bm, "right_hand")
    msg = build_message("relocate_obstacle", ["right_hand", "obj_juice", "obj_milk", "obj_fridge"], [], world_view(w))
    juice, milk = msg.target_object, msg.destination
    assert juice is not None and milk is not None
    (mx, my, mz), _ = w.body_pose("obj_milk")
    here = Placement((mx - 0.1, my, mz), juice.pose.rpy[2], 0.0)  # right in front of the milk
    aside = Placement((mx - 0.1, my + 0.16, mz), juice.pose.rpy[2], 0.0)
    rec = Recorder("RelocateObstacle", PlanOptions())
    frees = _frees(bm.ctx, msg, juice, milk, "right_hand", rec)
    assert frees(here) == "obj_milk could not be grasped with obj_juice there"
    assert frees(aside) is None
    x, y, yaw = w.robot.base_pose()
    with bm.ctx.assume(BASE_JOINTS, (x - 1.0, y, yaw), {}):  # a metre back: the milk out of reach
        assert _frees(bm.ctx, msg, juice, milk, "right_hand", rec)(here) is None


def test_a_relocation_judges_the_plans_next_pick_of_what_it_frees_with_the_object_moved(fridge):
    # the pick that follows a relocation (up to the next base move) is the plan's, by the hand the plan gives
    # it; the relocated object is judged where the place puts it, in every message that names it
    from stamp.planner.motion.place import next_pick, with_object
    from stamp.planner.motion.skills import moved_object

    w, bm = fridge
    _open_fridge(w, bm, "right_hand")
    view = world_view(w)
    msg = build_message("relocate_obstacle", ["right_hand", "obj_juice", "obj_milk", "obj_fridge"], [], view)
    pick = build_message("approach_arm", ["left_hand", "obj_milk", "obj_fridge"], [], view)
    drive = build_message("approach_base", ["obj_human"], [], view)
    close = build_message("close_hand", ["left_hand"], [], view)
    assert next_pick(replace(msg, then=(drive, pick)), "obj_milk") is None  # picked after a drive: not from here
    got = next_pick(replace(msg, then=(pick, close, drive)), "obj_milk")
    assert got is not None and got.hand == "left_hand" and [m.action for m in got.then] == ["close_hand"]
    # the whole pick is looked at only for a pour of the object that follows from here
    from stamp.planner.motion.place import pour_follows

    pour = build_message("pour_object", ["left_hand", "obj_milk", "obj_juice", "obj_fridge"], [], view)
    assert not pour_follows(got, "obj_milk")
    assert pour_follows(replace(got, then=(close, pour)), "obj_milk")
    assert not pour_follows(replace(got, then=(close, pour)), "obj_juice")
    juice = msg.target_object
    assert juice is not None
    x, y, z = juice.pose.xyz
    turned = moved_object(juice, ((x, y + 0.16, z), (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))))
    assert turned.pose.xyz == pytest.approx((x, y + 0.16, z))
    for a, b in zip(juice.affordances, turned.affordances):  # each part moved with it, turned a quarter about z
        d0 = [u - v for u, v in zip(a.pose.xyz, juice.pose.xyz)]
        d1 = [u - v for u, v in zip(b.pose.xyz, turned.pose.xyz)]
        assert d1 == pytest.approx([-d0[1], d0[0], d0[2]], abs=1e-4)  # (its yaw was not quite 0)
    lo, hi = turned.box
    assert all(l <= c <= h for l, c, h in zip(lo, turned.pose.xyz, hi))
    seen = with_object(replace(got, then=(replace(close, destination=juice),)), turned)
    assert seen.then[0].destination == turned
    assert next(o for o in (*seen.static_objects, *seen.dynamic_objects) if o.name == "obj_juice") == turned


def test_the_door_does_not_swing_into_what_stands_in_its_sweep(fridge):
    w, bm = fridge
    _step(w, bm, "approach_base", ["obj_fridge"])
    _step(w, bm, "approach_arm", ["right_hand", "obj_fridge", "obj_fridge"])
    _step(w, bm, "close_hand", ["right_hand"])
    (hx, hy, _), _ = w.client.getLinkState(w.built("obj_fridge").id, w.door_joint("obj_fridge"))[:2]
    (x, y, _), _ = w.body_pose("obj_milk")
    # the milk held up where the leaf passes at 45 degrees, 0.3 m from the hinge (planned, not run)
    _move(w, "obj_milk", dx=hx - 0.3 * math.sin(math.pi / 4) - x, dy=hy + 0.3 * math.cos(math.pi / 4) - y)
    res = bm.plan(build_message("open_door", ["right_hand", "obj_fridge"], [], world_view(w)))
    assert not res.ok and res.failure is not None
    assert res.failure.blockers == ("obj_milk",)


def test_relocate_the_juice_then_take_the_milk_out(fridge):
    w, bm = fridge
    _open_fridge(w, bm, "right_hand")
    juice0 = w.body_pose("obj_juice")[0]
    milk0 = w.body_pose("obj_milk")[0]
    res = _step(w, bm, "relocate_obstacle", ["right_hand", "obj_juice", "obj_milk", "obj_fridge"])
    assert w.held_by("right_hand") is None
    juice1 = w.body_pose("obj_juice")[0]
    # set aside on the same shelf, out of the milk's lane (states.lp: lane 90 mm)
    assert abs(juice1[2] - juice0[2]) < 0.02 and abs(juice1[1] - milk0[1]) > 0.09
    assert res.details["place"]
    assert math.dist(w.body_pose("obj_milk")[0], milk0) < 0.02, "relocating the juice moved the milk"
    _step(w, bm, "approach_arm", ["right_hand", "obj_milk", "obj_fridge"])
    _step(w, bm, "close_hand", ["right_hand"])
    assert w.held_by("right_hand") == "obj_milk"


def _states(w: World) -> tuple[str, ...]:
    from stamp.planner.app.runtime import knowledge_manager

    return knowledge_manager().infer_states("kitchen_fridge", [f"{f}" for f in w.perceive().facts]).states


def test_milk_on_the_tray_then_the_tray_by_its_handle_to_the_person(fridge):
    w, bm = fridge
    _open_fridge(w, bm, "right_hand")
    _step(w, bm, "relocate_obstacle", ["right_hand", "obj_juice", "obj_milk", "obj_fridge"])
    _step(w, bm, "approach_arm", ["right_hand", "obj_milk", "obj_fridge"])
    _step(w, bm, "close_hand", ["right_hand"])
    # the base stands where what follows at the table can be done (as the system manager lets it look ahead)
    _step(w, bm, "move_base", ["obj_table"], then=[("putup_object", ["right_hand", "obj_milk", "obj_tray", "obj_table"], ()),
                                                  ("open_hand", ["right_hand"], ()),
                                                  ("approach_arm", ["right_hand", "obj_tray", "obj_table"], ())])
    milk = w.body_pose("obj_milk")[0]
    assert milk[2] > 0.87, "the milk was not lifted off the shelf before the base drove"
    _step(w, bm, "putup_object", ["right_hand", "obj_milk", "obj_tray", "obj_table"])
    assert w.held_by("right_hand") is None, "putup_object leaves the hand empty (the action library says so)"
    w.step_seconds(0.5)
    (mx, my, mz), (tx, ty, tz) = w.body_pose("obj_milk")[0], w.body_pose("obj_tray")[0]
    assert abs(mx - tx) < 0.06 and abs(my - ty) < 0.06, "not in the middle of the tray, between its handles"
    assert 0.0 < mz - tz < 0.03, "not standing on the tray's board"
    # the tray by the handle on the hand's side, across its bar from above; the milk rides on it, level
    _step(w, bm, "approach_arm", ["right_hand", "obj_tray", "obj_table"])
    handle, _, size = w.affordance_world("obj_tray", "aff_tray_handle_right")
    tool = w.tool_pose("right_hand")[0]
    assert all(abs(t - h) <= s / 2 + 0.015 for t, h, s in zip(tool, handle, size)), "not at the right handle"
    _step(w, bm, "close_hand", ["right_hand"])
    assert w.held_by("right_hand") == "obj_tray"
    _step(w, bm, "approach_base", ["obj_human"])
    assert "belowOf(obj_tray,obj_milk)" in _states(w), "the milk fell off the carried tray"
    # the stance was judged by a free offer: standing nearer the person, the tray's free handle at their
    # hand would bring the held one (and the milk) into the robot -- an IK solution, but no free goal
    offer = build_message("transfer_object", ["right_hand", "obj_tray", "obj_human"], [("target_object", "obj_tray")],
                          world_view(w))
    assert offer_in_reach(bm.ctx, offer, "right_hand")
    here, goal = w.robot.base_pose(), offer.goal_position.xyz
    for f in (0.6, 0.5):  # the base 40 and 50% nearer the person's held-out hand
        near = (goal[0] + (here[0] - goal[0]) * f, goal[1] + (here[1] - goal[1]) * f, here[2])
        with bm.ctx.assume(BASE_JOINTS, near, {}):
            assert not offer_in_reach(bm.ctx, offer, "right_hand"), f"the offer at {f} meets the robot"
    res = _step(w, bm, "transfer_object", ["right_hand", "obj_tray", "obj_human"], [("target_object", "obj_tray")])
    assert res.details["riders"] == ("obj_milk",)
    w.step_seconds(0.5)
    holder = next(k for k, (o, _) in w.grasps.items() if o == "obj_tray")
    assert holder.startswith("obj_human:"), "the person does not hold the tray"
    left = w.affordance_world("obj_tray", "aff_tray_handle_left")[0]
    hand = world_view(w).person_hands["obj_human"][holder.split(":")[1]]
    assert math.dist(hand, left) < 0.1, "the person should hold the tray's free handle"
    states = _states(w)
    assert {"belowOf(obj_tray,obj_milk)", "graspedBy(obj_human,obj_milk)", "graspedBy(obj_human,obj_tray)"} <= set(states)
    assert not any(a.startswith("graspedBy(right_hand") for a in states), "the robot still holds it"


@pytest.mark.parametrize("degrees", [30, 60, 90, 100, 120])
def test_the_floor_map_covers_the_open_door_leaf_to_its_free_edge(degrees):
    # the leaf runs from the hinge along the door, not towards the handle that stands off its face: the
    # far edge was left out once, and the arms swept it shut while the base drove round the open door
    w = _world()
    try:
        body, joint = w.body_id("obj_fridge"), w.door_joint("obj_fridge")
        w.client.resetJointState(body, joint, math.radians(degrees))
        msg = build_message("approach_base", ("obj_fridge",), (), world_view(w), "MoveBase", ((), ()))
        fridge = msg.target_object
        leaf = split_door(fridge)[1:]
        lo, hi = w.client.getAABB(body, joint)
        hinge = fridge.hinge[0][:2]
        corners = [(x, y) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
        far = max(corners, key=lambda c: math.dist(c, hinge))  # the free edge, on the leaf
        d = math.dist(far, hinge)
        for f in (0.25, 0.5, 0.75, (d - 0.01) / d):
            p = (hinge[0] + (far[0] - hinge[0]) * f, hinge[1] + (far[1] - hinge[1]) * f)
            assert any(b[0] <= p[0] <= b[2] and b[1] <= p[1] <= b[3] for b in leaf), (degrees, f, p)
    finally:
        w.close()


def test_the_milk_reached_deep_in_the_fridge_is_lifted_before_the_drive():
    # case 7 as the bench runs it at seed 9 (randomized poses, the default spread): the base reaches the
    # milk from a stance where the arm alone cannot lift it straight up off the shelf before the drive (no
    # IK beyond 1 cm); the waist helps, and the run needs no retry -- it used to end "cannot lift the held
    # object or bring the free arm home before driving"
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(7, 9, str(Path(__file__).parent / "scenarios" / "case7_milk_fridge.toml"), 1.0, None, None)
    assert out["success"], out["failure"]
    assert out["retries"] == 0


def test_the_juice_is_set_aside_from_where_the_milk_is_out_of_reach_then_the_base_drives_for_the_milk():
    # case 7 as the bench runs it at seed 14: no stance in front of the open fridge serves both the juice's
    # relocation and the milk's grasp behind it; the base stands where the relocation is feasible, sets the
    # juice aside, then drives again for the milk (two retries) -- it used to find no stance and give up
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(7, 14, str(Path(__file__).parent / "scenarios" / "case7_milk_fridge.toml"), 1.0, None, None)
    assert out["success"], out["failure"]
    assert out["retries"] <= 2


@pytest.mark.parametrize("case,seed", [(7, 19), (8, 35), (8, 22), (8, 8)])
def test_handovers_the_bench_found_failing(case, seed):
    # the cases as the bench runs them (randomized poses, the default spread):
    # - case 7 seed 19: the carton was offered with its bottom 7.4 cm over the person's palm, which the
    #   person's raised arm cannot come nearer; IK had put the tool 1-2 cm off the offer (it took answers
    #   within 1 cm and 10 degrees), and the person could not take it, twice;
    # - case 8 seed 35: the loaded tray's goal was free and level from the stance the look-ahead accepted,
    #   but no level way led there ("no path within the time limit"); the look-ahead now asks for one;
    # - case 8 seed 22: the tray taken from above was drawn in before the drive tilted 3.03 degrees (the
    #   draw-in allowed 6), and every offer kept that tilt, past the handover's 3: "no stance from which
    #   transfer_object is feasible", four times;
    # - case 8 seed 8: drawn in level, the tray was offered where the hand's way back along its approach
    #   had no IK; the way home dragged the handle along, both fingers still on it ("effect not observed:
    #   graspedBy(right_hand,obj_tray)", one retry); it now backs off half as far along the approach
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    name = {7: "case7_milk_fridge.toml", 8: "case8_milk_tray.toml"}[case]
    out = _trial(case, seed, str(Path(__file__).parent / "scenarios" / name), 1.0, None, None)
    assert out["success"], out["failure"]
    assert out["retries"] == 0


def test_a_free_arm_going_home_with_the_waist_keeps_a_loaded_tray_level(fridge):
    # case 8 wide seeds 13 and 15: the milk set on the tray with the waist bent, the other hand takes the
    # tray, and the free arm's way home needs the waist; straightened with the tray's arm as it was, the
    # waist tipped the tray by the bend (24-28 degrees, the milk would fall): the tray's arm now follows
    # the waist, carrying the load with the body but level
    import numpy as np

    from stamp.planner.motion.carry import level_with_waist
    from stamp.planner.motion.geometry import matrix_from_quat
    from stamp.planner.motion.skills import arm_joints
    from stamp.sim.types import WAIST_JOINTS

    w, bm = fridge
    ctx = bm.ctx
    bent, names, left = (-0.5, 0.35), arm_joints("right_hand", True), arm_joints("left_hand")
    load = {"obj_tray": "left_hand", "obj_milk": "left_hand"}
    with ctx.assume(WAIST_JOINTS, bent, {}):
        (px, py, pz), r0 = ctx.tool_pose("left_hand")
        r0 = matrix_from_quat(r0)

        def tilt(joints, q) -> float:  # of what the left hand holds, level now
            m = matrix_from_quat(ctx.tool_pose_at("left_hand", joints, q)[1]) @ r0.T
            return math.degrees(math.acos(max(-1.0, min(1.0, float(m[2, 2])))))

        (tx, ty, tz), tq = w.body_pose("obj_tray")
        (_, _, mz), mq = w.body_pose("obj_milk")
        up = pz - 0.04 - tz  # the tray just under the hand and ahead of it, the milk standing on it
        ahead = 0.2  # (the robot faces +x)
        at = {"obj_tray": ((px + ahead, py, tz + up), tq), "obj_milk": ((px + ahead, py, mz + up), mq)}
        with ctx.moved(at), ctx.assume(left, ctx.joint_positions(left), load):
            start = ctx.joint_positions(names)
            home = (*ctx.home(WAIST_JOINTS), *start[2:])
            assert tilt(WAIST_JOINTS, home[:2]) > 15.0  # the arm as it was: the load tips with the waist
            got = level_with_waist(ctx, names, [start, home], [("left_hand", ["obj_tray", "obj_milk"])])
            assert got is not None
            joints, waypoints = got
            assert joints == (*names, *left)
            assert np.allclose(waypoints[-1][:2], ctx.home(WAIST_JOINTS))
            assert max(tilt(joints, q) for q in waypoints) < 3.0


def test_a_loaded_tray_is_taken_by_a_grasp_whose_open_fingers_do_not_press_into_it():
    # case 8 as the wide bench runs it at seed 5: the right hand's first free grasp of the tray, the milk on
    # it, ran a finger 11 mm into the far handle's bar on the way in (the target may be touched there); the
    # push lifted the tray 2.2 cm and tilted it 7 degrees, the milk was left leaning 3.7 degrees on the board,
    # and no offer kept it within the 3 degrees of a level carry (three retries, then gave up). A loaded
    # target may now only be grazed (3 mm) by the open fingers.
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(8, 5, str(Path(__file__).parent / "scenarios" / "case8_milk_tray.toml"), 1.0, None, None, "wide")
    assert out["success"], out["failure"]
    assert out["retries"] <= 1


def test_a_free_arm_goes_home_beside_a_level_tray_with_the_waist_straightened_part_way():
    # case 8 as the wide bench runs it at seed 40: the milk was carried from deep in the fridge and set on
    # the tray with the waist bent 0.6 rad, and the left hand took the tray with it still bent 0.56. The free
    # right arm's home is then in the table; straightened all the way home, the waist brings the tray's arm,
    # following it level, against the robot's own body ("cannot lift the held object or bring the free arm
    # home before driving", three times). The waist now stops part way where the tray's arm can follow it
    # no further, with the free arm at home above the table.
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(8, 40, str(Path(__file__).parent / "scenarios" / "case8_milk_tray.toml"), 1.0, None, None, "wide")
    assert out["success"], out["failure"]
    assert out["retries"] <= 1
