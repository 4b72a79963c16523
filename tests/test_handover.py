"""A real handover: where the person's hand reaches (percept), the transfer goal there, and the
``handover`` step (the person takes the object, the robot's grippers open) seen by the state rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stamp.planner.app.bench_motion import scene_spec
from stamp.planner.motion.manager import BehaviorManager
from stamp.sim.perception import world_view
from stamp.planner.motion.stand import HANDOVER_M
from stamp.planner.motion.message import AffordanceMsg, ObjectMsg, Pose6D, WorldView, build_message, free_handle
from stamp.planner.app.runtime import RunOptions, knowledge_manager, run_command
from stamp.sim.types import SceneSpec
from stamp.sim.world import World

from motion_steps import step as _step

_SPECS: dict[str, SceneSpec] = {}


def make_world(scene: str = "cup_table") -> World:
    if scene not in _SPECS:
        _SPECS[scene] = scene_spec(scene)
    return World(_SPECS[scene], seed=0)


@pytest.fixture()
def cup_world():
    w = make_world()
    yield w
    w.close()


def _facts(w: World, name: str) -> dict[str, tuple]:
    return {f.args[1]: tuple(f.args[2:]) for f in w.perceive().where(name) if f.args[0] == "obj_human"}




def _states(w: World) -> tuple[str, ...]:
    atoms = [f"{f}" for f in w.perceive().facts]
    return knowledge_manager().infer_states("cup_table", atoms).states


def test_person_reach_is_where_the_held_out_hand_goes_and_reading_it_moves_nothing(cup_world):
    w = cup_world
    before = _facts(w, "person_hand")
    reach = _facts(w, "person_reach")
    shoulders = _facts(w, "person_shoulder")
    assert set(reach) == {"left", "right"}
    assert _facts(w, "person_hand") == before  # the arms were turned there and back
    for side, (x, y, z) in reach.items():
        sx, sy, sz = shoulders[side]
        assert math.hypot(x - sx, y - sy) >= 300 and z >= sz - 450  # held out (rules/states.lp extend_mm, drop_mm)
        assert (x, y, z) != before[side]  # the hanging hand is elsewhere
        w.set_person_hand("obj_human", side, True)
        hx, hy, hz = _facts(w, "person_hand")[side]
        assert math.dist((x, y, z), (hx, hy, hz)) <= 5, side


def test_transfer_goal_is_the_nearer_reach_unless_the_extended_hand_is_named(cup_world):
    w = cup_world
    wv = world_view(w)
    reach = wv.person_reach["obj_human"]
    msg = build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"], [], wv)
    base = np.asarray(wv.base[:2])
    nearer = min(reach, key=lambda s: float(np.linalg.norm(np.asarray(reach[s][:2]) - base)))
    assert msg.goal_name == "person_reach" and msg.goal_object == "obj_human"
    assert msg.goal_position.xyz == pytest.approx(reach[nearer])
    far = "left" if nearer == "right" else "right"
    w.set_person_hand("obj_human", far, True)
    msg = build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"], [("goal_position", "person_hand")],
                        world_view(w))
    assert msg.goal_name == "person_hand"
    assert msg.goal_position.xyz == pytest.approx(world_view(w).person_hands["obj_human"][far])


def test_handover_step_fails_when_the_person_cannot_reach_the_object(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    _step(w, bm, "approach_arm", ["right_hand", "obj_cup"], [("affordance", "wrap")])
    _step(w, bm, "close_hand", ["right_hand", "obj_cup"])
    r = w.hand_over("obj_human", ["right_hand"])  # the cup still stands on the table, far from the person's hands
    assert not r.ok and r.message == "the person could not take obj_cup"
    assert w.held_by("right_hand") == "obj_cup"  # the robot did not let go


def test_delivery_into_the_extended_hand_ends_with_the_person_holding_it(cup_world):
    w = cup_world
    w.set_person_hand("obj_human", "right", True)
    bm = BehaviorManager(w)
    _step(w, bm, "approach_arm", ["right_hand", "obj_cup"], [])
    _step(w, bm, "close_hand", ["right_hand", "obj_cup"])
    res = _step(w, bm, "transfer_object", ["right_hand", "obj_cup", "obj_human"], [("goal_position", "person_hand")])
    assert res.steps[-1].kind == "handover" and res.details["person"] == "obj_human"
    assert w.held_by("right_hand") is None and w.held_by("obj_human:right") == "obj_cup"
    w.step_seconds(0.5)  # the person keeps it once the gripper is open
    states = _states(w)
    assert "graspedBy(obj_human,obj_cup)" in states and "graspedBy(right_hand,obj_cup)" not in states
    hand = world_view(w).person_hands["obj_human"]["right"]
    assert np.linalg.norm(np.asarray(w.body_pose("obj_cup")[0]) - np.asarray(hand)) < 0.09


def test_give_me_a_cup_needs_no_retry_and_the_handle_faces_the_person():
    out = run_command("Give me a cup", RunOptions())
    assert out["success"] and out["retries"] == 0, out["replans"]
    assert "graspedBy(obj_human,obj_cup)" in out["final_states"]
    assert "graspedBy(right_hand,obj_cup)" not in out["final_states"]
    assert out["metrics"]["handle_angle_deg"] <= 20.0
    assert out["metrics"]["distance_to_hand_m"] <= 0.1


def test_the_person_reaches_along_the_arm_sweep_and_stops_at_what_is_offered(cup_world):
    w = cup_world
    arc = w.person_arm_arc("obj_human")
    reach = w.person_reach("obj_human")
    before = world_view(w).person_hands["obj_human"]
    for side, pts in arc.items():
        assert math.dist(pts[0], reach[side]) < 1e-6, "the first arc point is the held-out hand"
        assert all(a[2] > b[2] for a, b in zip(pts, pts[1:])), "lower along the sweep, held out first"
    assert world_view(w).person_hands["obj_human"] == before, "reading the sweep moved the arms"
    low = arc["right"][-1]
    target = (low[0], low[1], low[2] + 0.03)  # a little above a low point of the sweep
    d = w.person_reach_to("obj_human", "right", target)
    hand = world_view(w).person_hands["obj_human"]["right"]
    assert d < 0.05 and hand[2] < reach["right"][2] - 0.1, "the hand did not come down to what is offered"
    # what the hand reaches for, it stops short of: it never enters the object
    cup = w.body_pose("obj_cup")[0]
    w.person_reach_to("obj_human", "right", cup, avoid="obj_cup")
    assert not any(p[8] < -0.001 for p in w.client.getClosestPoints(w.body_id("obj_human"), w.body_id("obj_cup"), 0.0))


def _tray_view(tool_y: float) -> WorldView:
    """A tray held by its right handle (tool over it) in front of a person whose hands reach out at y=+-0.25."""
    aff = (AffordanceMsg("h_left", "grasp", Pose6D((1.0, 0.27, 1.0)), (0.09, 0.02, 0.012)),
           AffordanceMsg("h_right", "grasp", Pose6D((1.0, -0.27, 1.0)), (0.09, 0.02, 0.012)),
           AffordanceMsg("top", "support", Pose6D((1.0, 0.0, 1.0)), (0.28, 0.38, 0.02)))
    tray = ObjectMsg("obj_tray", Pose6D((1.0, 0.0, 0.98)), ((0.85, -0.28, 0.98), (1.15, 0.28, 1.02)), aff)
    person = ObjectMsg("obj_human", Pose6D((1.6, 0.0, 0.0)), ((1.45, -0.3, 0.0), (1.75, 0.3, 1.8)), static=True)
    reach = {"left": (1.1, 0.25, 1.2), "right": (1.1, -0.25, 1.2)}
    return WorldView({"obj_tray": tray, "obj_human": person}, (0.3, 0.0, 0.0),
                     tools={"right_hand": Pose6D((1.0, tool_y, 1.0))}, holding={"right_hand": "obj_tray"},
                     person_hands={"obj_human": {"left": (1.6, 0.25, 0.8), "right": (1.6, -0.25, 0.8)}},
                     person_reach={"obj_human": reach},
                     person_arc={"obj_human": {s: (p, (p[0] + 0.05, p[1], p[2] - 0.1)) for s, p in reach.items()}})


def test_a_tray_held_by_one_handle_goes_to_the_hand_before_its_other_handle():
    held_right = build_message("transfer_object", ["right_hand", "obj_tray", "obj_human"], [], _tray_view(-0.27))
    assert held_right.goal_name == "person_reach"
    assert held_right.goal_position.xyz[1] > 0, "the person should take the free (left) handle"
    assert len(held_right.person_reach) == 2 and held_right.person_reach[0][1] > 0  # the left arm's sweep
    held_left = build_message("transfer_object", ["right_hand", "obj_tray", "obj_human"], [], _tray_view(0.27))
    assert held_left.goal_position.xyz[1] < 0
    near_middle = build_message("transfer_object", ["right_hand", "obj_tray", "obj_human"], [], _tray_view(0.0))
    assert free_handle(near_middle.target_object, (1.0, 0.0, 1.0)) is None  # held at its middle: no free handle
    assert free_handle(held_right.target_object, (1.0, -0.27, 1.0))[1] > 0.2


def test_driving_to_the_person_leaves_room_before_the_held_out_hands(cup_world):
    w = cup_world
    bm = BehaviorManager(w)
    _step(w, bm, "approach_arm", ["right_hand", "obj_cup"], [("affordance", "wrap")])
    _step(w, bm, "close_hand", ["right_hand", "obj_cup"])
    msg = build_message("approach_base", ["obj_human"], [], world_view(w))
    assert len(msg.person_reach) == 2, "the base move does not know where the person's hands go"
    _step(w, bm, "approach_base", ["obj_human"])
    x, y, _ = w.robot.base_pose()
    for p in w.person_reach("obj_human").values():
        assert math.hypot(p[0] - x, p[1] - y) >= HANDOVER_M - 0.01, "a held-out hand would be over the robot"


def test_a_grasp_is_kept_only_if_the_handover_after_the_drive_can_follow(cup_world):
    """The pick looks past the base move at the handover it is for: from the stances the drive would
    try, the hand holding the cup as the grasp would must reach an offer pose; an offer nobody could
    reach (an extended hand far overhead) rules the grasp out, and a pick with no drive before the
    handover leaves it to the checks made where the base stands."""
    from dataclasses import replace as _replace
    from itertools import islice

    from stamp.planner.motion.approach import floor_under, holdable_parts
    from stamp.planner.motion.followup import after_drive, handover_follows
    from stamp.planner.motion.samplers import grasps
    from stamp.planner.motion.skills import arm_joints

    w = cup_world
    bm = BehaviorManager(w)
    ctx = bm.ctx
    view = world_view(w)
    close = build_message("close_hand", ["right_hand"], [], view)
    drive = build_message("approach_base", ["obj_human"], [], view)
    hand_over = build_message("transfer_object", ["right_hand", "obj_cup", "obj_human"], [("affordance", "grasp")], view)
    pick = build_message("approach_arm", ["right_hand", "obj_cup", "obj_table"], [("affordance", "wrap")], view)
    assert after_drive(_replace(pick, then=(close, hand_over)), "obj_cup") is None
    later = after_drive(_replace(pick, then=(close, drive, hand_over)), "obj_cup")
    assert later is not None and later[0].behavior == "MoveBase" and later[1].behavior == "TransferObject"
    assert later[1].held_object == "obj_cup"
    names = arm_joints("right_hand")
    parts = holdable_parts(pick.target_object, pick.target_affordance)
    draws = grasps(parts, ctx.hand_geometry("right_hand"), ctx.shoulder("right_hand"), floor_under(pick, pick.target_object), 0)
    g, q = next((g, q) for g in islice(draws, 50) if (q := ctx.ik("right_hand", *g.pose())) is not None)
    assert handover_follows(ctx, *later, "right_hand", names, q, g.pose())
    g0 = later[1].goal_position
    overhead = _replace(later[1], goal_name="person_hand", goal_position=Pose6D((g0.xyz[0], g0.xyz[1], g0.xyz[2] + 1.5)), person_reach=(),
                        person_arcs=())
    assert not handover_follows(ctx, later[0], overhead, "right_hand", names, q, g.pose())


def test_a_base_move_stays_where_the_next_arm_action_can_be_done_from_if_no_stance_nearer_serves():
    # case 4, seed 0: the floor map leaves no stance within reach of the person's held-out hand; the
    # handover can be made from the table, so the base move stays (no drive, no stow) instead of failing
    # and spending a retry on the same handover from there
    out = run_command("Give me a cup", RunOptions(context=("extendedHand(obj_human,right)",), seed=0, randomize=1.0))
    assert out["success"] and out["retries"] == 0, out["replans"]
    assert [p for p in out["executed"] if p.startswith("approach_base(obj_human")], out["executed"]
    assert "graspedBy(obj_human,obj_cup)" in out["final_states"]


def test_the_handle_still_faces_the_person_when_the_offer_is_planned_precisely():
    # case 2 as the bench runs it at seed 5: the handover is planned with the tool within 4 mm of the offer
    # where it can be, but the handle's turn to the person comes first -- taking the precise pose over all
    # offer poses first had turned the handle 15 degrees away (the rules allow 20)
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(2, 5, str(Path(__file__).parent / "scenarios" / "case2_cup_handle.toml"), 1.0, None, None)
    assert out["success"], out["failure"]
    assert out["metrics"]["handle_angle_deg"] < 10.0


def test_an_extended_hand_at_the_edge_of_reach_is_served_from_the_robots_side():
    # case 4 as the wide bench runs it at seed 3: the person stands beside the table's corner and holds the
    # hand out over the table, 0.6 m from the robot; the arm reaches the cup's place above the palm, but
    # not 6 cm higher, where it used to come down from ("no IK solution", then no stance nearer and the
    # other hand): the cup now comes in level from the robot's side to above the palm
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(4, 3, str(Path(__file__).parent / "scenarios" / "case4_cup_extended_hand.toml"), 1.0, None, None, "wide")
    assert out["success"], out["failure"]
    assert out["retries"] == 0
    assert out["metrics"]["distance_to_hand_m"] <= 0.05


def test_an_extended_hand_out_of_reach_from_every_stance_gets_the_cup_held_out_where_the_person_reaches():
    # case 4 as the wide bench runs it at seed 5: no stance lets the arm reach the hand held out over the
    # table; social.lp then drops the into-the-hand delivery (hand_out_of_reach/1), the base stands for
    # where the person reaches, and the person takes the cup there (one retry) -- it used to try the
    # other hand on the cup the first one held, and give up
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(4, 5, str(Path(__file__).parent / "scenarios" / "case4_cup_extended_hand.toml"), 1.0, None, None, "wide")
    assert out["success"], out["failure"]
    assert out["retries"] == 1


def _wide_case4(seed: int) -> dict:
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    return _trial(4, seed, str(Path(__file__).parent / "scenarios" / "case4_cup_extended_hand.toml"), 1.0, None, None, "wide")


def test_a_palm_the_arm_reaches_above_only_with_the_waist_is_served_with_the_waist_down_to_it():
    # case 4 as the wide bench runs it at seed 0: above the held-out palm is at the edge of the arm's reach;
    # the waist helps reach it, and the last stretch down onto the palm now moves the waist too (it was
    # solved for the arm alone from a posture with the waist bent: "no IK solution", and after two more
    # stances the rules gave up). The lowering is checked before the arm moves, as the acceptance of the goal.
    out = _wide_case4(0)
    assert out["success"], out["failure"]
    assert out["retries"] == 0
    assert out["metrics"]["distance_to_hand_m"] <= 0.05


def test_the_arms_at_home_keep_off_a_person_standing_beside_the_table_the_base_drives_to():
    # case 4 as the wide bench runs it at seed 15: the person stands beside the table's corner; the stance
    # at the table kept the base's own rectangle off the person, but not the arms at home in front of it
    # (the right arm was pushed 0.23 rad by the person's body, then could not go home: "cannot bring the
    # free arm home"). Now a body standing at the arms' height keeps them clear too.
    out = _wide_case4(15)
    assert out["success"], out["failure"]
    assert out["retries"] == 0


def test_the_way_to_a_pregrasp_keeps_room_for_the_arms_lag_past_the_target():
    # case 4 as the wide bench runs it at seed 48: the path to the pre-grasp swept a finger 1 mm past the
    # cup at arm speed; the arm lags its plan by a few mm there, caught the cup and tipped it, and stopped
    # short (three times, then the rules gave up). The way there now keeps PASS_BY_M clear of the target.
    out = _wide_case4(48)
    assert out["success"], out["failure"]
    assert out["retries"] == 0


def test_the_base_map_keeps_the_arms_at_home_off_other_bodies_at_their_height(cup_world):
    """Driving to the table, the person's body (standing on the floor, taller than the hands) is among
    what the arms at home must keep off; the table (lower than the hands) is not, nor is the person when
    the base drives to the person (the stance leaves its own room there), nor a tall thing with an inside
    (an open fridge's opening is where the arms at home reach into: wide case 8 seed 15 could not leave it)."""
    import random
    from dataclasses import replace as _replace

    from stamp.planner.motion.floor import ARMS_CENTRE, ARMS_HALF, BASE_CLEARANCE, BASE_HALF, base_validity, footprints, rect_hits_box

    view = world_view(cup_world)
    human, table = view.objects["obj_human"], view.objects["obj_table"]
    low, tall = footprints(build_message("approach_base", ["obj_table"], [], view))
    assert human.footprint in tall and human.footprint in low
    assert not any(b == (table.box[0][0], table.box[0][1], table.box[1][0], table.box[1][1]) for b in tall)
    assert human.footprint not in footprints(build_message("approach_base", ["obj_human"], [], view))[1]
    inside = AffordanceMsg("aff_inside", "contain", human.pose, (0.3, 0.3, 0.5))
    cabinet = _replace(human, affordances=(*human.affordances, inside))
    msg = build_message("approach_base", ["obj_table"], [], view)
    msg = _replace(msg, static_objects=tuple(cabinet if o.name == "obj_human" else o for o in msg.static_objects),
                   dynamic_objects=tuple(cabinet if o.name == "obj_human" else o for o in msg.dynamic_objects))
    assert human.footprint not in footprints(msg)[1] and human.footprint in footprints(msg)[0]
    with_arms, without = base_validity(low, tall=tall), base_validity(low)
    x0, y0, x1, y1 = human.footprint
    rng = random.Random(3)
    found = 0
    for _ in range(4000):  # stances round the person where the base is clear and the arms at home are not
        x, y, yaw = rng.uniform(x0 - 1.0, x1 + 1.0), rng.uniform(y0 - 1.0, y1 + 1.0), rng.uniform(-math.pi, math.pi)
        c, s = math.cos(yaw), math.sin(yaw)
        arms = (x + ARMS_CENTRE[0] * c - ARMS_CENTRE[1] * s, y + ARMS_CENTRE[0] * s + ARMS_CENTRE[1] * c)
        base_hits = rect_hits_box(x, y, yaw, BASE_HALF[0] + BASE_CLEARANCE, BASE_HALF[1] + BASE_CLEARANCE, human.footprint)
        arms_hit = rect_hits_box(*arms, yaw, ARMS_HALF[0] + BASE_CLEARANCE, ARMS_HALF[1] + BASE_CLEARANCE, human.footprint)
        if without((x, y, yaw)) and not base_hits and arms_hit:
            found += 1
            assert not with_arms((x, y, yaw))
    assert found > 20


def test_the_open_fingers_may_push_a_movable_target_a_little_on_their_way_in_but_not_press_into_it(cup_world):
    """The pick's last stretch may touch the cup (the fingers close round it), no deeper than PRESS_M: a
    grasp pushed on past its natural depth, into the cup's wall, is refused (a finger pressing into it
    from above pins it to the table, and the arm stops short), the grasps the sampler gives are not."""
    from itertools import islice

    from stamp.planner.motion.approach import PRESS_M, _touching, floor_under, holdable_parts
    from stamp.planner.motion.samplers import grasps
    from stamp.planner.motion.skills import arm_joints

    ctx = BehaviorManager(cup_world).ctx
    pick = build_message("approach_arm", ["right_hand", "obj_cup", "obj_table"], [("affordance", "wrap")], world_view(cup_world))
    cup, names = pick.target_object, arm_joints("right_hand")
    touch, anything = _touching(ctx, pick, cup, names), ctx.validity(names, ignore=["obj_cup"])
    deep = ctx.validity(names, graze={"obj_cup": PRESS_M})
    natural = pressed = 0
    draws = grasps(holdable_parts(cup, "wrap"), ctx.hand_geometry("right_hand"), ctx.shoulder("right_hand"), floor_under(pick, cup), 0)
    with touch.preserved():
        for g in islice(draws, 40):
            q = ctx.ik("right_hand", *g.pose())
            if q is not None and anything(q):
                assert touch(q) == deep(q)
                natural += touch(q)
            q = ctx.ik("right_hand", *g.pose(-0.03))  # 3 cm on along the approach: into the cup
            if q is not None and anything(q) and not touch(q):
                pressed += 1
                assert touch.last_hit == "obj_cup"
    assert natural >= 5 and pressed >= 1
