"""Figures of the simulator (``stamp bench sim``): scene build time, perception time, physics rate, IK.

Everything here measures; nothing asserts a time. The caller passes already built scene specs so
this module stays inside ``sim`` (the knowledge base is read by the planner's CLI).
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any, Mapping

from stamp.sim.types import SceneSpec
from stamp.sim.world import World

STEPS = 480  # two simulated seconds at 240 Hz


def _median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else math.nan


def bench_scene(spec: SceneSpec, trials: int = 5, perceive_calls: int = 20) -> dict[str, Any]:
    """Build time, perception time per call and physics steps/s of one scene (medians)."""
    builds, perceives, rates = [], [], []
    particles = 0
    for k in range(trials):
        t0 = time.perf_counter()
        world = World(spec, seed=k)
        builds.append(time.perf_counter() - t0)
        try:
            particles = sum(len(v) for v in world.particles.values())
            for _ in range(perceive_calls):
                t0 = time.perf_counter()
                world.perceive()
                perceives.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            for _ in range(STEPS):
                world.step()
            rates.append(STEPS / (time.perf_counter() - t0))
        finally:
            world.close()
    return {"scene": spec.name, "trials": trials, "bodies": len(spec.bodies), "particles": particles,
            "build_s": _median(builds), "perceive_s": _median(perceives), "steps_per_s": _median(rates)}


def bench_ik(spec: SceneSpec, hand: str = "right_hand") -> dict[str, Any]:
    """IK over a grid in front of a shoulder (position only and with a horizontal approach): success and time."""
    world = World(spec)
    try:
        shoulder = world.link_pose("right_shoulder" if hand == "right_hand" else "left_shoulder")[0]
        from stamp.sim.bullet import quat_from_rpy

        out: dict[str, Any] = {"hand": hand}
        for label, orn in (("position", None), ("approach_x", quat_from_rpy((0.0, math.pi / 2, 0.0)))):
            times, ok = [], 0
            grid = [(dx, dy, z) for dx in (0.30, 0.35, 0.40, 0.45) for dy in (-0.10, 0.0, 0.10) for z in (0.78, 0.85, 0.95)]
            for dx, dy, z in grid:
                t0 = time.perf_counter()
                q = world.ik(hand, (shoulder[0] + dx, shoulder[1] + dy, z), orn)
                times.append(time.perf_counter() - t0)
                ok += q is not None
            out[label] = {"targets": len(grid), "success_rate": ok / len(grid), "median_s": _median(times)}
        return out
    finally:
        world.close()


def bench_sim(specs: Mapping[str, SceneSpec], trials: int = 5) -> dict[str, Any]:
    """All figures of ``stamp bench sim`` (without the machine description the CLI adds)."""
    per_scene = [bench_scene(spec, trials) for spec in specs.values()]
    with_p = [r["steps_per_s"] for r in per_scene if r["particles"] > 0]
    without = [r["steps_per_s"] for r in per_scene if r["particles"] == 0]
    first = next(iter(specs.values()))
    return {"per_scene": per_scene,
            "steps_per_s_without_particles": _median(without), "steps_per_s_with_particles": _median(with_p),
            "ik": bench_ik(first)}
