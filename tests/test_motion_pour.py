"""The PourObject behavior: its tilt geometry, and a pour executed in the drinks_table scene (headless, seeded)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.motion.bench_motion import scene_spec
from planner.motion.geometry import matrix_from_quat, matrix_from_rpy
from planner.motion.manager import BehaviorManager, world_view
from planner.motion.message import build_message
from planner.motion.pour import POUR_BACK, POUR_TILT, PRE_TILT, clearance, pour_frames
from sim.world import World


def test_clearance_shrinks_as_the_container_tips():
    h, reach = 0.15, 0.04
    assert clearance(0.0, h, reach) == h  # upright over the cup: the whole body must be above the rim
    values = [clearance(math.radians(a), h, reach) for a in range(5, 90, 5)]
    assert all(b <= a + 1e-12 for a, b in zip(values, values[1:]))
    assert clearance(math.radians(90), h, reach) < 1e-9  # lying on its side the body is beside the cup
    assert clearance(math.radians(10), h, reach) == min(h * math.cos(math.radians(10)), reach / math.tan(math.radians(10)))


def test_pour_frames_keep_the_lip_over_the_target():
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        msg = build_message("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")], world_view(w))
        src, box = msg.target_object, msg.destination.affordance("contain")
        spout = src.affordance("pour")
        r_obj = matrix_from_rpy(src.pose.rpy)
        lip_w = np.asarray(spout.pose.xyz) + r_obj[:, 0] * (spout.size[0] / 2)
        top = np.asarray(box.pose.xyz) + np.array([0.0, 0.0, box.size[2] / 2])
        tool = w.tool_pose("right_hand")
        frames = pour_frames(src, lip_w, top, 0.04, 0.3, 0.03, tool)
        # the lip, carried rigidly with the tool, stays over the same point short of the opening's centre
        rel = matrix_from_quat(tool[1]).T @ (lip_w - np.asarray(tool[0]))
        lips = [np.asarray(p) + matrix_from_quat(q) @ rel for p, q in frames]
        for lip in lips:
            assert math.dist(lip[:2], top[:2]) == pytest.approx(POUR_BACK, abs=1e-6)
            assert lip[2] > top[2] + 0.03 - 1e-6
        assert lips[-1][2] < lips[0][2]  # it sinks towards the opening as the body clears the rim
        # the container's up axis ends tipped by POUR_TILT
        up = matrix_from_quat(frames[-1][1]) @ matrix_from_quat(tool[1]).T @ r_obj[:, 2]
        assert math.degrees(math.acos(up[2])) == pytest.approx(math.degrees(POUR_TILT), abs=0.5)
        up0 = matrix_from_quat(frames[0][1]) @ matrix_from_quat(tool[1]).T @ r_obj[:, 2]
        assert math.degrees(math.acos(up0[2])) == pytest.approx(math.degrees(PRE_TILT), abs=0.5)
    finally:
        w.close()


def test_pour_juice_into_the_glass():
    w = World(scene_spec("drinks_table"), seed=0)
    try:
        bm = BehaviorManager(w)
        for name, args, cons in [("approach_arm", ["right_hand", "obj_juice", "obj_table"], []), ("close_hand", ["right_hand"], []),
                                 ("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")])]:
            res = bm.plan(build_message(name, args, cons, world_view(w)))
            assert res.ok, f"{name}: {res.reason}"
            assert bm.execute(res).ok
        assert res.behavior == "PourObject" and res.details["into"] == "obj_glass"
        assert w.liquid_fraction("obj_juice", "obj_glass") >= 0.9
        lo, hi = w.client.getAABB(w.body_id("obj_table"))
        for b in w.particles["obj_juice"]:  # whatever missed the glass is still on the table
            x, y, _ = w.client.getBasePositionAndOrientation(b)[0]
            assert lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]
    finally:
        w.close()
