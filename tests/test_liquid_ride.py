"""A drink calm in a held container rides with it (static, carried along, its weight on the container)
until the container tilts or jolts it off level; then every particle flows again from where it rode."""

from __future__ import annotations

import math
from typing import Any

from test_sim_world import spec

from stamp.sim import bullet, liquid, resting
from stamp.sim.world import World


def _mass(world: World, body: int) -> float:
    return float(world.client.getDynamicsInfo(body, -1)[0])


def _riding(world: World, name: str = "obj_juice") -> None:
    """Hold ``name`` (as a grasp records it; no constraint: it stands where it is) until its drink rides."""
    world.grasps["left_hand"] = (name, -1)
    for _ in range(480):  # the drink settles from where it was laid out, is calm for RIDE_S, then rides
        world.step()
        if name in world.resting.riding:
            return
    raise AssertionError(f"the drink in {name} never rode")


def _riding_juice(world: World) -> tuple[Any, int, float]:
    """The juice held until its drink rides: the client, the carton's body and its own mass."""
    juice = world.body_id("obj_juice")
    own = _mass(world, juice)
    _riding(world)
    return world.client, juice, own


def _in_place(world: World, name: str) -> list[tuple[float, ...]]:
    """The drink's particles in the container's frame."""
    c = world.client
    ip, iq = bullet.invert(*c.getBasePositionAndOrientation(world.body_id(name)))
    return [bullet.multiply(ip, iq, world.resting.position(world, p), (0, 0, 0, 1))[0] for p in world.resting.riding[name].particles]


def test_a_calm_drink_in_a_held_container_rides_with_it_and_its_weight_stays_on_the_container() -> None:
    with World(spec("drinks_table")) as world:
        c, juice, own = _riding_juice(world)
        drops = world.particles["obj_juice"]
        assert set(world.resting.riding["obj_juice"].particles) == set(drops)
        assert all(_mass(world, p) == 0.0 for p in drops)
        assert math.isclose(_mass(world, juice), own + len(drops) * liquid.PARTICLE_MASS)
        before = _in_place(world, "obj_juice")
        (x, y, z), q = c.getBasePositionAndOrientation(juice)
        c.resetBasePositionAndOrientation(juice, (x + 0.05, y, z + 0.1), q)  # lifted and carried by the hand
        c.resetBaseVelocity(juice, (0, 0, 0), (0, 0, 0))
        world.step()
        assert "obj_juice" in world.resting.riding
        moved = _in_place(world, "obj_juice")
        assert max(math.dist(a, b) for a, b in zip(before, moved)) < 0.01  # it went along, where it was in the carton
        assert liquid.fraction_in(world, "obj_juice", "obj_juice") == 1.0
        # the bodies wait out of the way of the physics, and are drawn where they ride
        assert all(c.getBasePositionAndOrientation(p)[0][2] < -50 for p in drops)
        world.render(size=(64, 48))
        assert [c.getBasePositionAndOrientation(p)[0] for p in drops] == [world.resting.position(world, p) for p in drops]
        world.step()
        assert all(c.getBasePositionAndOrientation(p)[0][2] < -50 for p in drops)


def test_tipped_past_the_ride_tilt_the_drink_flows_again_and_pours() -> None:
    with World(spec("drinks_table")) as world:
        c, juice, own = _riding_juice(world)
        (x, y, z), _ = c.getBasePositionAndOrientation(juice)
        c.resetBasePositionAndOrientation(juice, (x, y, z + 0.05), bullet.quat_from_rpy((resting.RIDE_TILT + 0.1, 0, 0)))
        world.step()
        assert "obj_juice" not in world.resting.riding
        assert _mass(world, juice) == own and all(_mass(world, p) == liquid.PARTICLE_MASS for p in world.particles["obj_juice"])
        assert liquid.fraction_in(world, "obj_juice", "obj_juice") == 1.0  # given back inside, where each rode
        del world.grasps["left_hand"]
        c.resetBasePositionAndOrientation(juice, (x, y, z + 0.2), bullet.quat_from_rpy((math.radians(120), 0, 0)))
        c.changeDynamics(juice, -1, mass=0.0)  # held there, upside down: the drink must run out
        world.step_seconds(1.0)
        assert liquid.fraction_in(world, "obj_juice", "obj_juice") < 0.5


def test_a_jolt_takes_the_drink_off_its_ride_but_a_smooth_tilt_within_bounds_does_not() -> None:
    with World(spec("drinks_table")) as world:
        c = world.client
        juice = world.body_id("obj_juice")
        _riding(world)
        ride = world.resting.riding["obj_juice"]
        assert 0.0 < ride.tilt <= resting.RIDE_TILT
        (x, y, z), _ = c.getBasePositionAndOrientation(juice)
        c.resetBasePositionAndOrientation(juice, (x, y, z + 0.05), bullet.quat_from_rpy((ride.tilt * 0.8, 0, 0)))
        c.changeDynamics(juice, -1, mass=0.0)  # the hand holds it still there
        world.step_seconds(0.2)
        assert "obj_juice" in world.resting.riding
        c.changeDynamics(juice, -1, mass=0.5)
        c.resetBaseVelocity(juice, (1.5, 0, 0), (0, 0, 0))  # a shove: 1.5 m/s within one step
        world.step()
        world.step()
        assert "obj_juice" not in world.resting.riding


def test_letting_go_or_restoring_a_state_ends_every_ride() -> None:
    with World(spec("drinks_table")) as world:
        juice = world.body_id("obj_juice")
        own = _mass(world, juice)
        sid = world.save_state()
        _riding(world)
        del world.grasps["left_hand"]  # (a snapshot re-makes the grasps it holds, and this one has no constraint)
        sid_riding = world.save_state()
        assert "obj_juice" in world.resting.riding
        world.step()
        assert not world.resting.riding and _mass(world, juice) == own
        _riding(world)
        del world.grasps["left_hand"]
        world.restore_state(sid_riding)  # a snapshot taken while it rode
        assert not world.resting.riding
        assert all(_mass(world, p) == liquid.PARTICLE_MASS for p in world.particles["obj_juice"])
        assert liquid.fraction_in(world, "obj_juice", "obj_juice") == 1.0
        world.restore_state(sid)
        assert _mass(world, juice) == own


def test_the_ride_tilt_is_smaller_where_the_drink_fills_its_container_near_the_rim_and_counts_accelerations() -> None:
    q = bullet.quat_from_rpy((0.3, 0.0, 0.0))
    assert math.isclose(resting._off_level(q), 0.3, abs_tol=1e-6)
    # a container accelerating towards +x: the drink's surface leans back, level in a container leaning forward
    lean = math.atan2(2.0, bullet.GRAVITY)
    forward = bullet.quat_from_rpy((0.0, lean, 0.0))
    assert resting._off_level(forward, (2.0, 0.0, 0.0)) < 1e-6
    assert math.isclose(resting._off_level((0, 0, 0, 1), (2.0, 0.0, 0.0)), lean, abs_tol=1e-6)
    assert resting.ride_tilt((0.03, 0.03, 0.08), -0.05) == resting.RIDE_TILT  # a third full: the ride's own bound
    near = resting.ride_tilt((0.03, 0.03, 0.08), 0.05)  # 1 cm of the rim left above the drink's surface
    assert math.isclose(near, math.atan2(0.08 - 0.05 - 3 * liquid.PARTICLE_RADIUS, math.hypot(0.03, 0.03)))
    assert resting.ride_tilt((0.03, 0.03, 0.08), 0.07) == 0.0  # brim full: it never rides tilted
    with World(spec("drinks_table")) as world:
        _riding(world)
        ride = world.resting.riding["obj_juice"]
        box = next(b for b in liquid.contain_boxes(world) if b[0] == "obj_juice")
        top = max(bullet.multiply(*box[1], world.resting.position(world, p), (0, 0, 0, 1))[0][2] for p in ride.particles)
        assert math.isclose(ride.tilt, resting.ride_tilt(box[2], top))
