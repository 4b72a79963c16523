"""A drink's particles out of every container: drops resting on the table are told apart from
what spilled off it (the pour metrics give both, beside spill_fraction)."""

from __future__ import annotations

from test_sim_world import spec

from stamp.planner.app.metrics import pour_metrics
from stamp.sim import liquid
from stamp.sim.world import World


def test_drops_on_the_table_are_counted_apart_from_spill_off_it() -> None:
    with World(spec("drinks_table")) as world:
        c = world.client
        ids = world.particles["obj_coffee"]
        assert liquid.outside(world, "obj_coffee") == {"on_furniture": 0, "spilled_off": 0}
        table = world.bodies["obj_table"].id
        links = [c.getAABB(table, k) for k in range(-1, c.getNumJoints(table))]
        top = max(a[1][2] for a in links)
        lo = [min(a[0][i] for a in links) for i in range(2)]
        c.resetBasePositionAndOrientation(ids[0], (lo[0] + 0.03, lo[1] + 0.03, top + liquid.PARTICLE_RADIUS), (0, 0, 0, 1))
        c.resetBasePositionAndOrientation(ids[1], (lo[0] - 0.5, lo[1] - 0.5, liquid.PARTICLE_RADIUS), (0, 0, 0, 1))
        c.resetBasePositionAndOrientation(ids[2], (lo[0] - 0.5, lo[1] - 0.4, liquid.PARTICLE_RADIUS), (0, 0, 0, 1))
        assert liquid.outside(world, "obj_coffee") == {"on_furniture": 1, "spilled_off": 2}
        m = pour_metrics(world, "obj_coffee")  # the pot itself holds the rest
        n = len(ids)
        assert m["table_drop_fraction"] == 1 / n and m["off_table_spill_fraction"] == 2 / n
        assert m["spill_fraction"] == 3 / n and m["poured_fraction"] == (n - 3) / n
