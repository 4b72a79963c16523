"""A drink at rest in a container nothing disturbs is made static (particles and container) where it
lies, and wakes at once when its container is held, moved or approached by something moving."""

from __future__ import annotations

import math

from test_sim_world import spec

from stamp.sim import bullet, liquid, resting
from stamp.sim.world import World


def _mass(world: World, body: int) -> float:
    return float(world.client.getDynamicsInfo(body, -1)[0])


def _settled(world: World) -> None:
    world.step_seconds(resting.REST_S + 3 * resting.REST_CHECK_S + 0.5)


def _resting(world: World, name: str) -> int:
    """Step until the drinks rest; ``name`` must be among them. Its body id."""
    _settled(world)
    assert name in world.resting.resting
    return world.body_id(name)


def test_a_still_drink_comes_to_rest_where_it_lies_and_the_rest_is_undone_by_waking_it() -> None:
    with World(spec("drinks_table")) as world:
        c = world.client
        pot = world.body_id("obj_coffee")
        mass = _mass(world, pot)
        _settled(world)
        assert {"obj_coffee", "obj_juice"} <= set(world.resting.resting)
        drops = world.particles["obj_coffee"]
        assert set(world.resting.resting["obj_coffee"].particles) == set(drops)  # all of them lie in the pot
        assert _mass(world, pot) == 0.0 and all(_mass(world, p) == 0.0 for p in drops)
        before = [c.getBasePositionAndOrientation(p)[0] for p in drops]
        world.step_seconds(0.5)
        assert [c.getBasePositionAndOrientation(p)[0] for p in drops] == before  # at rest, nothing moves
        assert liquid.fraction_in(world, "obj_coffee", "obj_coffee") == 1.0
        world.resting.wake(world, "obj_coffee")
        assert _mass(world, pot) == mass and all(_mass(world, p) == liquid.PARTICLE_MASS for p in drops)
        assert "obj_coffee" not in world.resting.resting


def test_a_resting_container_moved_wakes_and_falls_with_its_drink() -> None:
    with World(spec("drinks_table")) as world:
        c, juice = world.client, _resting(world, "obj_juice")
        (x, y, z), q = c.getBasePositionAndOrientation(juice)
        for body in (juice, *world.particles["obj_juice"]):  # lifted with its drink by something the sim does not see
            (bx, by, bz), bq = c.getBasePositionAndOrientation(body)
            c.resetBasePositionAndOrientation(body, (bx, by, bz + 0.03), bq)
        world.step()
        assert "obj_juice" not in world.resting.resting
        world.step_seconds(0.5)
        assert abs(c.getBasePositionAndOrientation(juice)[0][2] - z) < 0.005  # it fell back onto the table
        assert liquid.fraction_in(world, "obj_juice", "obj_juice") == 1.0  # and its drink with it, not left hanging


def test_a_body_moving_towards_a_resting_container_wakes_it_before_it_arrives() -> None:
    with World(spec("drinks_table")) as world:
        c, pot = world.client, _resting(world, "obj_coffee")
        lo, hi = c.getAABB(pot, -1)
        centre = [(a + b) / 2 for a, b in zip(lo, hi)]
        ball = c.createMultiBody(0.05, c.createCollisionShape(bullet.GEOM_SPHERE, radius=0.02),
                                 basePosition=(centre[0], centre[1], hi[2] + 0.25))
        woke_at = None
        for k in range(240):
            world.step()
            if "obj_coffee" not in world.resting.resting:
                woke_at = c.getBasePositionAndOrientation(ball)[0][2]
                break
        assert woke_at is not None and woke_at > hi[2]  # awake before the ball reached the pot's top
        world.step_seconds(0.3)
        assert "obj_coffee" not in world.resting.resting  # hit and rocking: not at rest again yet


def test_a_held_container_is_never_at_rest_and_restoring_a_state_wakes_every_drink() -> None:
    with World(spec("drinks_table")) as world:
        _settled(world)
        assert "obj_juice" in world.resting.resting
        sid = world.save_state()
        world.grasps["left_hand"] = ("obj_juice", -1)  # as a grasp records it (no constraint needed here)
        world.step()
        assert "obj_juice" not in world.resting.resting
        world.step_seconds(1.5)
        assert "obj_juice" not in world.resting.resting
        del world.grasps["left_hand"]
        _settled(world)
        assert world.resting.resting
        world.restore_state(sid)
        assert not world.resting.resting
        assert all(_mass(world, p) == liquid.PARTICLE_MASS for d in world.particles.values() for p in d)
        assert math.isclose(_mass(world, world.body_id("obj_juice")), world.bodies["obj_juice"].spec.mass, rel_tol=1e-6)


def test_only_furniture_without_joints_is_taken_as_never_moving() -> None:
    # a door's leaf or a person's arm may swing into a resting container: those bodies count as what can
    # disturb it (the table, a fixed body with no joint, does not need looking at)
    with World(spec("drinks_table")) as world:
        _settled(world)
        still = world.resting._static
        assert world.body_id("obj_table") in still
        assert world.bodies["obj_human"].revolute and world.body_id("obj_human") not in still
