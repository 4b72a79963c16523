"""stamp.sim.world: scenes build headless, the robot model, IK, state snapshots, people, doors, pictures."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim.errors import SimError
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, TOOL_LINKS, WAIST_JOINTS, SceneSpec
from stamp.sim.world import World

pytestmark = pytest.mark.sim
SCENES = ("cup_table", "drinks_table", "kitchen_fridge")


@functools.lru_cache(maxsize=None)
def spec(scene: str) -> SceneSpec:
    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


@pytest.mark.parametrize("scene", SCENES)
def test_scene_builds_in_direct_mode_without_warnings(scene: str, capfd: pytest.CaptureFixture[str]) -> None:
    with World(spec(scene), seed=0) as world:
        assert set(world.names()) == {b.name for b in spec(scene).bodies}
        assert len(world.obstacle_ids) == len(spec(scene).bodies)
        for name in world.names():  # nothing fell over or through while settling
            want = spec(scene).body(name).pose.xyz
            assert math.dist(world.body_pose(name)[0], want) < 0.01, name
    out, err = capfd.readouterr()
    assert "warn" not in (out + err).lower() and "error" not in (out + err).lower()


def test_robot_has_the_fixed_joint_and_link_names() -> None:
    with World(spec("cup_table")) as world:
        names = list(BASE_JOINTS) + list(WAIST_JOINTS) + [j for h in ARM_JOINTS.values() for j in h] + [f for h in FINGER_JOINTS.values() for f in h]
        assert set(names) <= set(world.joint_index)
        assert set(TOOL_LINKS.values()) <= set(world.link_index)
        lo, hi = world.robot.limits["left_finger_1"]
        assert (lo, hi) == (0.0, pytest.approx(0.05))
        assert world.robot.max_velocity["base_x"] == pytest.approx(0.8)


def test_home_pose_has_no_self_contact_and_open_hands() -> None:
    with World(spec("cup_table")) as world:
        rid = world.robot_id
        parents = {j: world.client.getJointInfo(rid, j)[16] for j in range(world.client.getNumJoints(rid))}
        touching = {(p[3], p[4]) for p in world.client.getClosestPoints(rid, rid, 0.0) if p[3] != p[4]}
        # links joined by one joint touch by construction; any other pair would be a model bug
        foreign = {(a, b) for a, b in touching if parents.get(a) != b and parents.get(b) != a}
        assert foreign == set()
        assert all(q == pytest.approx(0.05, abs=1e-3) for h in FINGER_JOINTS.values() for q in world.joint_positions(h))


def test_ik_reaches_table_height_in_front_of_a_shoulder() -> None:
    with World(spec("cup_table")) as world:
        shoulder = world.link_pose("right_shoulder")[0]
        target = (shoulder[0] + 0.45, shoulder[1], 0.78)
        before = world.joint_positions(ARM_JOINTS["right_hand"])
        q = world.ik("right_hand", target)
        assert q is not None and len(q) == 6
        assert world.joint_positions(ARM_JOINTS["right_hand"]) == before  # IK leaves the robot as it was
        world.set_joint_positions(ARM_JOINTS["right_hand"], q)
        assert math.dist(world.tool_pose("right_hand")[0], target) < 0.01
        side = world.ik("right_hand", target, (0.0, 0.7071068, 0.0, 0.7071068))  # approach along +x
        assert side is not None
        assert world.ik("right_hand", (shoulder[0] + 1.5, shoulder[1], 0.78)) is None  # out of reach


def test_ik_can_use_the_waist() -> None:
    with World(spec("cup_table")) as world:
        q = world.ik("left_hand", (0.45, 0.3, 0.80), use_waist=True)
        assert q is not None and len(q) == 8


def test_save_and_restore_state() -> None:
    with World(spec("cup_table")) as world:
        sid = world.save_state()
        world.set_joint_positions(("base_x",), (0.5,))
        world.client.resetBasePositionAndOrientation(world.body_id("obj_cup"), (0.6, 0.0, 0.9), (0, 0, 0, 1))
        world.restore_state(sid)
        assert world.joint_positions(("base_x",)) == (pytest.approx(0.0, abs=1e-6),)
        assert world.body_pose("obj_cup")[0][0] == pytest.approx(0.48, abs=0.005)


def test_randomization_is_seeded_and_small() -> None:
    poses = []
    for seed in (3, 3, 4):
        with World(spec("cup_table"), seed=seed, randomize=1.0) as world:
            poses.append(world.body_pose("obj_cup")[0])
            assert world.body_pose("obj_table")[0][:2] == pytest.approx((0.75, 0.0))  # furniture stays
    assert poses[0] == pytest.approx(poses[1]) and poses[0] != pytest.approx(poses[2])
    assert math.dist(poses[0][:2], (0.48, -0.20)) < 0.045


def test_person_hand_extends_and_returns() -> None:
    with World(spec("cup_table")) as world:
        def hand_z() -> float:
            b = world.built("obj_human")
            link = b.link_of_part["part_person_right_hand"]
            return world.client.getLinkState(b.id, link, computeForwardKinematics=True)[4][2]

        down = hand_z()
        world.set_person_hand("obj_human", "right", True)
        assert hand_z() > down + 0.25
        world.set_person_hand("obj_human", "right", False)
        assert hand_z() == pytest.approx(down, abs=0.01)
        with pytest.raises(SimError, match="no middle arm"):
            world.set_person_hand("obj_human", "middle", True)


def test_fridge_door_turns_and_its_handle_moves_with_it() -> None:
    with World(spec("kitchen_fridge")) as world:
        assert world.door_angle("obj_fridge") == pytest.approx(0.0, abs=1e-3)
        closed = world.affordance_world("obj_fridge", "door_handle")[0]
        b = world.built("obj_fridge")
        world.client.resetJointState(b.id, next(iter(b.revolute.values())), math.radians(90))
        opened = world.affordance_world("obj_fridge", "door_handle")[0]
        assert world.door_angle("obj_fridge") == pytest.approx(math.radians(90), abs=1e-3)
        assert opened[0] < closed[0] - 0.3  # swung out toward the robot (-x)
        with pytest.raises(SimError, match="has no affordance"):
            world.affordance_world("obj_fridge", "pour")


def test_render_is_a_picture_of_the_scene(tmp_path: Path) -> None:
    with World(spec("cup_table")) as world:
        path = tmp_path / "scene.png"
        img = world.render(str(path), size=(160, 120))
        assert path.stat().st_size > 1000
        assert img.shape == (120, 160, 3)
        assert np.std(img.reshape(-1, 3), axis=0).max() > 20  # not one flat colour
        world.start_recording(every_s=0.05, size=(80, 60))
        world.step_seconds(0.2)
        assert len(world.frames) >= 3
        world.save_gif(str(tmp_path / "clip.gif"))
        assert (tmp_path / "clip.gif").stat().st_size > 500


def test_two_worlds_do_not_share_bodies() -> None:
    with World(spec("cup_table")) as a, World(spec("kitchen_fridge")) as b:
        assert "obj_cup" in a.names() and "obj_cup" not in b.names()
        a.set_joint_positions(("base_x",), (1.0,))
        assert b.joint_positions(("base_x",)) == (pytest.approx(0.0, abs=1e-6),)
