"""A real handover: where the person's hand reaches (percept), the transfer goal there, and the
``handover`` step (the person takes the object, the robot's grippers open) seen by the state rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.motion.bench_motion import scene_spec
from planner.motion.manager import BehaviorManager, world_view
from planner.motion.message import build_message
from planner.runtime import RunOptions, knowledge_manager, run_command
from sim.types import SceneSpec
from sim.world import World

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


def _step(w: World, bm: BehaviorManager, name: str, args: list[str], cons=()):
    res = bm.plan(build_message(name, args, list(cons), world_view(w)))
    assert res.ok, f"{name}: {res.reason}"
    ex = bm.execute(res)
    assert ex.ok, f"{name}: {ex.message}"
    return res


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
    r = bm.handover("obj_human", ["right_hand"])  # the cup still stands on the table, far from the person's hands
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
