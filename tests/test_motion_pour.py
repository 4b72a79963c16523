"""The PourObject behavior: its tilt geometry, and pours executed in the drinks_table scene (headless, seeded)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from stamp.planner.app.bench_motion import scene_spec
from stamp.planner.motion.geometry import matrix_from_quat, matrix_from_rpy
from stamp.planner.motion.manager import BehaviorManager
from stamp.sim.perception import world_view
from stamp.planner.motion.message import build_message
from stamp.planner.motion.pour import (FLOW_SLOW, FLOW_TILT, POUR_BACK, POUR_TILT, PRE_TILT, TiltGeometry, clearance, flow_weights,
                                 pour_frames, steady, tilts)
from stamp.sim.world import World


def test_clearance_shrinks_as_the_container_tips():
    h, reach = 0.15, 0.04
    assert clearance(0.0, h, reach) == h  # upright over the cup: the whole body must be above the rim
    values = [clearance(math.radians(a), h, reach) for a in range(5, 90, 5)]
    assert all(b <= a + 1e-12 for a, b in zip(values, values[1:]))
    assert clearance(math.radians(90), h, reach) < 1e-9  # lying on its side the body is beside the cup
    assert clearance(math.radians(10), h, reach) == min(h * math.cos(math.radians(10)), reach / math.tan(math.radians(10)))


def _juice_message(w: World):
    msg = build_message("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")], world_view(w))
    src, box = msg.target_object, msg.destination.affordance("contain")
    spout = src.affordance("pour")
    lip_w = np.asarray(spout.pose.xyz) + matrix_from_rpy(src.pose.rpy)[:, 0] * (spout.size[0] / 2)
    top = np.asarray(box.pose.xyz) + np.array([0.0, 0.0, box.size[2] / 2])
    return src, lip_w, top


def _carried(tool, frame, point):
    """Where ``point`` (rigid with the tool at pose ``tool``) is when the tool is at ``frame``."""
    rel = matrix_from_quat(tool[1]).T @ (np.asarray(point) - np.asarray(tool[0]))
    return np.asarray(frame[0]) + matrix_from_quat(frame[1]) @ rel


def test_pour_frames_keep_the_lip_over_the_target():
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        src, lip_w, top = _juice_message(w)
        tool = w.tool_pose("right_hand")
        frames = pour_frames(src, lip_w, top, 0.04, 0.3, 0.03, tool)
        assert len(frames) == len(tilts())
        # the lip, carried rigidly with the tool, stays over the same point short of the opening's centre
        lips = [_carried(tool, f, lip_w) for f in frames]
        for lip in lips:
            assert math.dist(lip[:2], top[:2]) == pytest.approx(POUR_BACK, abs=1e-6)
            assert lip[2] > top[2] + 0.03 - 1e-6
        assert lips[-1][2] < lips[0][2]  # it sinks towards the opening as the body clears the rim
        # the container's up axis goes from PRE_TILT to POUR_TILT, measured from upright
        r_obj = matrix_from_rpy(src.pose.rpy)
        for frame, want in ((frames[0], PRE_TILT), (frames[-1], POUR_TILT)):
            up = matrix_from_quat(frame[1]) @ matrix_from_quat(tool[1]).T @ r_obj[:, 2]
            assert math.degrees(math.acos(up[2])) == pytest.approx(math.degrees(want), abs=0.5)
    finally:
        w.close()


def test_a_carton_tipped_in_the_hand_tilts_from_upright_towards_its_spout():
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        src, lip_w, top = _juice_message(w)
        tool = w.tool_pose("right_hand")
        # the same carton hanging 15 degrees tipped about its own y axis (the hand tipped with it)
        tipped = replace(src, pose=replace(src.pose, rpy=(src.pose.rpy[0], src.pose.rpy[1] + math.radians(15), src.pose.rpy[2])))
        r0, r1 = matrix_from_rpy(src.pose.rpy), matrix_from_rpy(tipped.pose.rpy)
        op = np.asarray(src.pose.xyz)
        lip_t = op + r1 @ r0.T @ (lip_w - op)
        m_t = r1 @ r0.T @ matrix_from_quat(tool[1])
        from stamp.planner.motion.geometry import quat_from_matrix

        tool_t = (tuple(op + r1 @ r0.T @ (np.asarray(tool[0]) - op)), quat_from_matrix(m_t))
        geo = TiltGeometry.of(tipped, lip_t, top, 0.04, tool_t)
        spout = r0[:, 0].copy()
        spout[2] = 0.0
        spout /= np.linalg.norm(spout)
        assert float(np.dot(geo.spout, spout)) > 0.999  # not the tipped top's offset from the base
        frame = geo.tool_at(0.0, PRE_TILT, 0.03)
        up = matrix_from_quat(frame[1]) @ m_t.T @ r1[:, 2]
        assert math.degrees(math.acos(up[2])) == pytest.approx(math.degrees(PRE_TILT), abs=0.5)
        assert float(np.dot(up[:2], spout[:2])) > 0  # tipped towards the spout
    finally:
        w.close()


def test_the_tilt_slows_down_while_the_drink_runs():
    angles = tilts()
    weights = flow_weights(angles)
    assert len(weights) == len(angles) - 1
    assert all(wt == (FLOW_SLOW if b > FLOW_TILT else 1.0) for wt, b in zip(weights, angles[1:]))
    path = [(a,) for a in angles]  # one joint turning evenly with the tilt
    traj = steady(("j",), path, 4.0, weights)
    assert traj.times[-1] == pytest.approx(4.0)
    dts = [b - a for a, b in zip(traj.times, traj.times[1:])]
    assert max(dts) == pytest.approx(FLOW_SLOW * min(dts))


def _pour(drink: str, cup: str, hand: str = "right_hand") -> None:
    """Grasp ``drink`` with ``hand``, pour it into ``cup``: 90% in, nothing off the table, the tilt as planned."""
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        bm = BehaviorManager(w)
        plan = [("approach_arm", [hand, drink, "obj_table"], []), ("close_hand", [hand], []),
                ("pour_object", [hand, drink, cup, "obj_table"], [("target_object", cup)])]
        for k, (name, args, cons) in enumerate(plan):
            view = world_view(w)
            # as the system sends them: each with the primitives that follow it (a grasp sees what it is for)
            then = tuple(build_message(n, a, c, view) for n, a, c in plan[k + 1:])
            res = bm.plan(replace(build_message(name, args, cons, view), then=then))
            assert res.ok, f"{name}: {res.reason}"
            assert bm.execute(res).ok
        assert res.behavior == "PourObject" and res.details["into"] == cup
        assert w.liquid_fraction(drink, cup) >= 0.9
        lo, hi = w.client.getAABB(w.body_id("obj_table"))
        for b in w.particles[drink]:  # whatever missed the cup is still on the table
            x, y, _ = w.client.getBasePositionAndOrientation(b)[0]
            assert lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]
    finally:
        w.close()


def test_pour_juice_into_the_glass():
    _pour("obj_juice", "obj_glass", "left_hand")  # the juice stands on the robot's left: the hand the rules choose (case 6)


def test_pour_coffee_into_the_mug():
    _pour("obj_coffee", "obj_mug")


def test_pouring_needs_a_held_drink_and_a_container():
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        bm = BehaviorManager(w)
        res = bm.plan(build_message("pour_object", ["right_hand", "obj_coffee", "obj_mug", "obj_table"], [("target_object", "obj_mug")],
                                    world_view(w)))
        assert not res.ok and res.reason == "object not held"
    finally:
        w.close()


def test_a_grasp_is_taken_only_where_the_pour_it_is_for_can_follow():
    """The whole skill before anything moves: reaching across the body for the juice, the most natural
    grasps leave no free tilt over the glass; the grasp sampler draws on until the pour's tilt is found
    from the grasp (the look-ahead at the pour that follows), and that pour is then planned."""
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        bm = BehaviorManager(w)
        view = world_view(w)
        pour = build_message("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")], view)
        close = build_message("close_hand", ["right_hand"], [], view)
        take = build_message("approach_arm", ["right_hand", "obj_juice", "obj_table"], [], view)
        # a pour of something else by the same hand is no pour this grasp is for (case 6 wide seed 44 checked
        # the grasp of the coffee set aside against the juice's pour that followed)
        other = build_message("pour_object", ["right_hand", "obj_coffee", "obj_mug", "obj_table"], [("target_object", "obj_mug")], view)
        first = bm.plan(replace(take, then=(close, other)))
        assert first.ok, first.reason
        assert first.details["rejected"].get("no pour from this grasp", 0) == 0
        grasp = bm.plan(replace(take, then=(close, pour)))
        assert grasp.ok, grasp.reason
        assert grasp.details["rejected"].get("no pour from this grasp", 0) >= 1
        assert bm.execute(grasp).ok
        assert bm.execute(bm.plan(build_message("close_hand", ["right_hand"], [], world_view(w)))).ok
        res = bm.plan(build_message("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")],
                                    world_view(w)))
        assert res.ok, res.reason
    finally:
        w.close()


def test_a_relocation_the_wide_bench_found_failing():
    # case 6 as the wide bench runs it at seed 25 (objects 8 cm and 30 degrees off, the person 15 cm): the
    # glass was set aside where the left hand's grasp of the juice was free, but the plan took the juice with
    # the right hand, whose pour-ready grasps the glass then blocked (three retries, then gave up); the place
    # is now judged by the plan's own next pick, pour included, with the glass moved there
    seed = 25
    from pathlib import Path

    from stamp.planner.app.bench_cases import _trial

    out = _trial(6, seed, str(Path(__file__).parent / "scenarios" / "case6_juice_glass.toml"), 1.0, None, None, "wide")
    assert out["success"], out["failure"]
    assert out["retries"] <= 2
