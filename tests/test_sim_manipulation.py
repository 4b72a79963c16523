"""stamp.sim.execute and stamp.sim.liquid: scripted grasps and pours with honest physics (IK + follow, no planner)."""

from __future__ import annotations

import functools
import math
from typing import Sequence

import pytest

from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim import bullet
from stamp.sim.robot import FINGER_CLOSED, FINGER_OPEN
from stamp.sim.types import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, ExecResult, JointTrajectory, SceneSpec
from stamp.sim.world import World

pytestmark = pytest.mark.sim
HAND = "right_hand"
APPROACH_X = bullet.quat_from_rpy((0.0, math.pi / 2, 0.0))  # tool +z along world +x, fingers close along y


@functools.lru_cache(maxsize=None)
def spec(scene: str) -> SceneSpec:
    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


def move_through(world: World, points: Sequence[Sequence[float]], seconds: float = 1.0) -> ExecResult:
    """Follow a Cartesian line of tool points (each solved by IK seeded by the previous one)."""
    names = ARM_JOINTS[HAND]
    seed = world.joint_positions(names)
    path = [seed]
    for p in points:
        q = world.ik(HAND, p, APPROACH_X, seeds=[seed])
        assert q is not None, f"no IK for {p}"
        path.append(q)
        seed = q
    times = tuple(seconds * k / len(points) for k in range(len(path)))
    return world.follow(JointTrajectory(names, times, tuple(path)))


def grasp_mug(world: World) -> tuple[float, float, float]:
    x, y, z = world.affordance_world("obj_cup", "wrap")[0]
    assert move_through(world, [(x - 0.16, y, z + 0.05), (x - 0.12, y, z)]).ok
    assert move_through(world, [(x - 0.12 + 0.03 * k, y, z) for k in range(1, 5)]).ok
    return x, y, z


def test_grasp_by_the_wrap_part_lifts_the_mug() -> None:
    with World(spec("cup_table"), seed=0) as world:
        x, y, z = grasp_mug(world)
        res = world.close_hand(HAND)
        assert res.ok and world.held_by(HAND) == "obj_cup", res.message
        touching = {(f.args[1], f.args[2]) for f in world.perceive().where("contact") if f.args[0] == HAND}
        assert touching == {("f1", "obj_cup"), ("f2", "obj_cup")}
        z0 = world.body_pose("obj_cup")[0][2]
        assert move_through(world, [(x, y, z + 0.04 * k) for k in range(1, 5)]).ok
        assert world.body_pose("obj_cup")[0][2] - z0 > 0.12
        assert world.sim_time > 3.0  # simulated seconds were spent, not teleports
        world.open_hand(HAND)
        assert world.held_by(HAND) is None
        world.step_seconds(1.0)
        assert world.body_pose("obj_cup")[0][2] < z0 + 0.02  # released: it fell back to the table


def test_fingers_that_do_not_come_off_what_they_let_go_say_so_and_still_hold_it() -> None:
    # the closed fingers 3 cm deep in the mug, its opening toward the palm: opening, they press on its
    # inner wall and stop short (as under the edge of a carton that tipped onto a fingertip)
    with World(spec("cup_table"), seed=0) as world:
        fingers = FINGER_JOINTS[HAND]
        world.robot.set_joint_positions(fingers, (FINGER_CLOSED, FINGER_CLOSED))
        world.robot.hold_current()
        tp, tq = world.tool_pose(HAND)
        flip = bullet.multiply(tp, tq, (0, 0, 0), bullet.quat_from_rpy((math.pi, 0.0, 0.0)))[1]
        cup = world.body_id("obj_cup")
        world.client.resetBasePositionAndOrientation(cup, bullet.multiply(tp, flip, (0, 0, -0.07), (0, 0, 0, 1))[0], flip)
        res = world.open_hand(HAND)
        assert not res.ok and "did not come off obj_cup" in res.message, res.message
        assert world.held_by(HAND) == "obj_cup"  # held, as perception says (both fingers on it)
        assert all(q < FINGER_OPEN - 0.005 for q in world.joint_positions(fingers))
        assert {(f.args[1], f.args[2]) for f in world.perceive().where("contact") if f.args[0] == HAND} == {
            ("f1", "obj_cup"), ("f2", "obj_cup")}


def test_held_object_follows_teleports_and_state_restores() -> None:
    with World(spec("cup_table"), seed=0) as world:
        x, y, z = grasp_mug(world)
        world.close_hand(HAND)
        sid = world.save_state()
        cup_before = world.body_pose("obj_cup")[0]
        q = world.ik(HAND, (x - 0.05, y + 0.05, z + 0.15), APPROACH_X)
        assert q is not None
        world.set_joint_positions(ARM_JOINTS[HAND], q)  # a planning probe: no physics
        moved = world.body_pose("obj_cup")[0]
        assert moved[2] - cup_before[2] == pytest.approx(0.15, abs=0.01)
        world.restore_state(sid)
        assert world.body_pose("obj_cup")[0] == pytest.approx(cup_before, abs=1e-4)
        assert world.held_by(HAND) == "obj_cup"


def test_closing_on_nothing_holds_nothing() -> None:
    with World(spec("cup_table"), seed=0) as world:
        res = world.close_hand(HAND)
        assert res.ok and res.message == "closed on nothing" and world.held_by(HAND) is None
        assert world.perceive().where("gripper")[1].args[1] <= 2  # fully closed (mm)


def test_grasp_constraint_needs_both_fingers() -> None:
    with World(spec("cup_table"), seed=0) as world:
        x, y, z = world.affordance_world("obj_cup", "wrap")[0]
        # tool 4 cm beside the mug's centre: one finger closes on the wall, the other on air
        assert move_through(world, [(x - 0.16, y + 0.075, z + 0.05), (x - 0.12, y + 0.075, z)]).ok
        assert move_through(world, [(x - 0.12 + 0.03 * k, y + 0.075, z) for k in range(1, 5)]).ok
        res = world.close_hand(HAND)
        assert world.held_by(HAND) is None, res.message


def test_blocked_motion_reports_failure() -> None:
    with World(spec("cup_table"), seed=0) as world:
        names = ARM_JOINTS[HAND]
        shoulder = world.link_pose("right_shoulder")[0]
        q = world.ik(HAND, (shoulder[0] + 0.40, shoulder[1], 0.70))  # inside the table top
        assert q is not None
        res = world.follow(JointTrajectory(names, (0.0, 1.0), (world.joint_positions(names), q)))
        assert not res.ok and "did not reach" in res.message


def test_base_moves_at_most_at_its_speed_limit() -> None:
    with World(spec("kitchen_fridge")) as world:
        res = world.follow(JointTrajectory(BASE_JOINTS, (0.0, 0.5), ((0.0, 0.0, 0.0), (0.8, 0.0, 0.0))))
        assert res.sim_time >= 0.8 / 0.8 * 0.95  # a 0.5 s request for 0.8 m takes about a second at 0.8 m/s
        assert world.joint_positions(("base_x",))[0] == pytest.approx(0.8, abs=0.01)


@pytest.mark.parametrize("drink,cup", [("obj_coffee", "obj_mug"), ("obj_juice", "obj_glass")])
def test_tilting_a_package_over_a_cup_pours_into_it(drink: str, cup: str) -> None:
    """Carry the package upright over the cup, then tilt it about its spout's rim for three seconds."""
    with World(spec("drinks_table"), seed=0) as world:
        c = world.client
        body = world.body_id(drink)
        inertial = world.built(drink).inertial  # constraint frames are centre-of-mass frames
        centre, _, size = world.affordance_world(cup, "contain")
        spout = next(a for a in world.built(drink).spec.affordances if a.kind == "pour")
        lip_local = (spout.pose.xyz[0] + spout.size[0] / 2, 0.0, spout.pose.xyz[2])  # the rim edge of the spout
        p0, q0 = world.body_pose(drink)
        d = bullet.rotate(q0, (1.0, 0.0, 0.0))  # the spout's direction on the table
        n = math.hypot(d[0], d[1])
        d = (d[0] / n, d[1] / n)
        axis = (-d[1], d[0], 0.0)  # tilting about it lowers the spout
        target = (centre[0] - 0.01 * d[0], centre[1] - 0.01 * d[1], centre[2] + size[2] / 2 + 0.05)
        cid = c.createConstraint(body, -1, -1, -1, bullet.JOINT_FIXED, (0, 0, 0), (0, 0, 0), p0)

        def hold(theta: float, lip: Sequence[float]) -> None:
            s = math.sin(theta / 2)
            q = bullet.multiply((0, 0, 0), (axis[0] * s, axis[1] * s, 0.0, math.cos(theta / 2)), (0, 0, 0), q0)[1]
            off = bullet.rotate(q, lip_local)
            p = (lip[0] - off[0], lip[1] - off[1], lip[2] - off[2])
            c.changeConstraint(cid, *bullet.multiply(p, q, *inertial), maxForce=200)
            world.step()

        start = bullet.multiply(p0, q0, lip_local, (0, 0, 0, 1))[0]
        for k in range(241):  # up and over, upright
            hold(0.0, [s + k / 240 * (t - s) for s, t in zip(start, target)])
        for k in range(721):  # tilt about the spout
            hold(math.radians(125) * k / 720, target)
        world.step_seconds(1.5)
        assert world.liquid_fraction(drink, cup) >= 0.9
        assert world.spill_fraction(drink) <= 0.1
        counts = {f.args[1]: f.args[2] for f in world.perceive().where("particles") if f.args[0] == drink}
        assert counts[cup] >= 0.9 * sum(counts.values())


def test_person_takes_the_cup_and_the_robot_lets_go() -> None:
    with World(spec("cup_table"), seed=0) as world:
        x, y, z = grasp_mug(world)
        world.close_hand(HAND)
        assert world.person_take("obj_human", "obj_cup") is None  # too far from either hand
        world.set_person_hand("obj_human", "right", True)
        b = world.built("obj_human")
        hand = world.client.getLinkState(b.id, b.link_of_part["part_person_right_hand"], computeForwardKinematics=True)[4]
        goal = (hand[0] - 0.08, hand[1] + 0.08, hand[2] - 0.06)  # the cup just before the held-out hand
        lift = [(x + (goal[0] - x) * k / 4, y + (goal[1] - y) * k / 4, z + 0.12 + (goal[2] - z - 0.12) * k / 4) for k in range(5)]
        assert move_through(world, lift, 2.0).ok
        assert world.person_take("obj_human", "obj_cup") == "right"
        taken = world.body_pose("obj_cup")[0]
        world.open_hand(HAND)
        assert world.held_by(HAND) is None and world.held_by("obj_human:right") == "obj_cup"
        world.step_seconds(0.5)
        assert math.dist(world.body_pose("obj_cup")[0], taken) < 0.01  # still in the person's hand, not fallen
