"""stamp.sim.collision: the robot's joint tree read once per client, self-pairs screened by their boxes."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim import collision
from stamp.sim.types import ARM_JOINTS, SceneSpec
from stamp.sim.world import World

pytestmark = pytest.mark.sim


@functools.lru_cache(maxsize=None)
def spec(scene: str) -> SceneSpec:
    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


def test_the_self_pairs_leave_out_the_pairs_touching_now_and_only_those_among_the_rest() -> None:
    with World(spec("cup_table"), seed=0) as world:
        c, r = world.client, world.robot_id
        names = list(ARM_JOINTS["right_hand"])
        lo, hi = np.array([world.robot.limits[n] for n in names]).T
        moving = collision.subtree(c, r, world.robot.joint_index[names[0]])
        world.set_joint_positions(names, [0.0] * len(names))
        home_pairs = set(collision.self_collision_pairs(c, r, moving))  # the arm straight: nothing touches
        rng = np.random.default_rng(5)
        left_out = 0
        for q in rng.uniform(lo, hi, (60, len(names))):
            world.set_joint_positions(names, q)
            pairs = set(collision.self_collision_pairs(c, r, moving))
            assert pairs <= home_pairs
            for a, b in home_pairs:
                touching = bool(c.getClosestPoints(r, r, 0.0, a, b))
                assert ((a, b) in pairs) == (not touching)  # the box screen drops no pair that touches
                left_out += touching
        assert left_out > 0  # some postures do put links against each other


def test_the_joint_tree_is_read_once_per_client_and_afresh_for_a_new_world() -> None:
    with World(spec("cup_table"), seed=0) as world:
        first = collision._model(world.client, world.robot_id)
        assert collision._model(world.client, world.robot_id) is first
        assert collision._joint_index(world.client, world.robot_id)["right_j1"] == world.robot.joint_index["right_j1"]
    with World(spec("cup_table"), seed=1) as other:
        assert collision._model(other.client, other.robot_id) is not first
