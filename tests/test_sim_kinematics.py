"""stamp.sim.kinematics and PlanningScene.ik_many: the numpy chain agrees with PyBullet, many poses solved at once."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim.kinematics import Chain
from stamp.sim.planning import PlanningScene
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, WAIST_JOINTS, SceneSpec
from stamp.sim.world import World

pytestmark = pytest.mark.sim


@functools.lru_cache(maxsize=None)
def spec(scene: str) -> SceneSpec:
    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


def _chain(world: World, hand: str, waist: bool) -> tuple[Chain, list[str]]:
    r = world.robot
    names = (list(WAIST_JOINTS) if waist else []) + list(ARM_JOINTS[hand])
    lims = [r.limits[n] for n in names]
    return Chain(world.client, r.id, [r.joint_index[n] for n in names], r.tool_link(hand),
                 [lo for lo, _ in lims], [hi for _, hi in lims]), names


def _tool_pose_at(world: World, hand: str, names: list[str], q) -> tuple[tuple[float, ...], tuple[float, ...]]:
    saved = world.joint_positions(names)
    world.set_joint_positions(names, q)
    try:
        return world.tool_pose(hand)
    finally:
        world.set_joint_positions(names, saved)


@pytest.mark.parametrize("hand,waist", [("right_hand", False), ("left_hand", True)])
def test_the_chain_model_puts_the_tool_where_pybullet_does(hand: str, waist: bool) -> None:
    with World(spec("cup_table"), seed=0) as world:
        world.set_joint_positions(BASE_JOINTS, (0.3, -0.2, 0.7))  # the chain starts wherever the base stands
        chain, names = _chain(world, hand, waist)
        qs = np.random.default_rng(1).uniform(chain.lower, chain.upper, (6, len(names)))
        _, _, pos, rot = chain.forward(chain.link_frame(chain.root), qs)
        for q, p, r in zip(qs, pos, rot):
            want_p, want_q = _tool_pose_at(world, hand, names, q)
            assert np.allclose(p, want_p, atol=1e-6)
            x, y, z, w = want_q  # the tool's z axis (its approach) and x axis agree too
            assert np.allclose(r[:, 2], (2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)), atol=1e-6)
            assert np.allclose(r[:, 0], (1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)), atol=1e-6)


def test_many_poses_are_solved_at_once_and_each_answer_reaches_its_pose() -> None:
    with World(spec("cup_table"), seed=0) as world:
        ctx = PlanningScene(world)
        names = list(ARM_JOINTS["right_hand"])
        lo, hi = ctx.limits(names)
        home = np.asarray(ctx.home(names))
        rng = np.random.default_rng(3)
        reachable = [_tool_pose_at(world, "right_hand", names, np.clip(home + rng.uniform(-0.5, 0.5, 6), lo, hi)) for _ in range(8)]
        shoulder = ctx.shoulder("right_hand")
        far = ((shoulder[0] + 1.5, shoulder[1], shoulder[2]), reachable[0][1])  # beyond the arm's reach
        behind = ((shoulder[0] - 0.25, shoulder[1] - 0.1, shoulder[2] - 0.35), (0.0, 0.0, 0.0, 1.0))  # turned past the wrist's limits
        before = ctx.joint_positions(names)
        answers = ctx.ik_many("right_hand", [*reachable, far, behind])
        assert ctx.joint_positions(names) == before  # the robot is left as it was
        assert answers[-2] is None
        assert sum(a is not None for a in answers[:-2]) >= 7  # (a pose may need a seed none of them starts near)
        for (p, q), a in zip(reachable, answers):
            if a is not None:
                got_p, got_q = _tool_pose_at(world, "right_hand", names, a)
                assert math.dist(got_p, p) <= 0.01
                assert 2 * math.acos(min(1.0, abs(float(np.dot(got_q, q))))) <= math.radians(10.0)
                assert all(l - 1e-9 <= v <= h + 1e-9 for v, l, h in zip(a, lo, hi))
        single = [ctx.ik("right_hand", p, q) for p, q in [*reachable, far, behind]]
        assert [s is None for s in single][-2:] == [a is None for a in answers][-2:]


def test_poses_of_a_position_alone_and_poses_with_a_turn_go_together() -> None:
    with World(spec("cup_table"), seed=0) as world:
        ctx = PlanningScene(world)
        names = list(WAIST_JOINTS) + list(ARM_JOINTS["left_hand"])
        p, q = ctx.tool_pose("left_hand")
        lifted = (p[0] + 0.05, p[1], p[2] + 0.1)
        answers = ctx.ik_many("left_hand", [(lifted, None), (p, q)], use_waist=True, pos_tol=0.005)
        assert all(a is not None and len(a) == 8 for a in answers)
        assert math.dist(_tool_pose_at(world, "left_hand", names, answers[0])[0], lifted) <= 0.005
        assert ctx.ik_many("left_hand", []) == []


def test_the_wrist_test_turns_down_no_pose_the_arm_can_take_and_a_far_wrist_has_no_answer() -> None:
    with World(spec("cup_table"), seed=0) as world:
        ctx = PlanningScene(world)
        for hand in ARM_JOINTS:
            names = list(ARM_JOINTS[hand])
            lo, hi = ctx.limits(names)
            rng = np.random.default_rng(7)
            for q in rng.uniform(lo, hi, (300, len(names))):  # every pose the arm takes passes, at no tolerance
                p, o = _tool_pose_at(world, hand, names, q)
                assert not ctx.beyond_reach(hand, p, o, turn_tol=0.0, pos_tol=0.0)
        # the tool point within reach, but pointing at the shoulder side-on: its wrist would be past the wrist's reach
        shoulder = ctx.shoulder("right_hand")
        p = (shoulder[0] + ctx.reach("right_hand") - 0.04, shoulder[1], shoulder[2])
        side = (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4))  # the approach axis along world x
        sideways = (0.0, 0.0, 0.0, 1.0)  # the approach axis up, across the arm's line
        assert not ctx.beyond_reach("right_hand", p, side)
        assert ctx.beyond_reach("right_hand", p, sideways)
        assert ctx.ik("right_hand", p, sideways) is None
        names = list(ARM_JOINTS["right_hand"])
        assert ctx._solve_ik("right_hand", names, p, sideways, (), False, (), None, None) is None  # the solver finds none either


def test_a_seed_asked_again_from_the_same_posture_is_not_solved_again() -> None:
    with World(spec("cup_table"), seed=0) as world:
        ctx = PlanningScene(world)
        names = list(ARM_JOINTS["right_hand"])
        p, o = _tool_pose_at(world, "right_hand", names, np.asarray(ctx.home(names)) + 0.2)
        first = ctx.ik("right_hand", p, o)
        assert first is not None and ctx.ik_memo_hits == 0
        assert ctx.ik("right_hand", p, o) == first and ctx.ik_memo_hits > 0
        # a pose the wrist cannot turn to: the quick try's seeds come again in the full one, not solved again
        hits = ctx.ik_memo_hits
        shoulder = ctx.shoulder("right_hand")
        behind = ((shoulder[0] - 0.25, shoulder[1] - 0.1, shoulder[2] - 0.35), (0.0, 0.0, 0.0, 1.0))
        assert not ctx.beyond_reach("right_hand", *behind)
        assert ctx.ik("right_hand", *behind, quick=True) is None
        assert ctx.ik_memo_hits == hits
        assert ctx.ik("right_hand", *behind) is None
        assert ctx.ik_memo_hits > hits
        hits = ctx.ik_memo_hits
        world.set_joint_positions(BASE_JOINTS, (0.05, 0.0, 0.1))  # the base moved: solved afresh
        moved = ctx.ik("right_hand", p, o)
        assert ctx.ik_memo_hits == hits
        assert moved == PlanningScene(world).ik("right_hand", p, o)
