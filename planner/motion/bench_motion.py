"""``stamp bench motion``: motion planning per case, stamp's behaviors against plain OMPL on the same queries.

Each trial builds the case's scene with seeded randomized poses and runs the case's motion
primitives in order; at every primitive the same state is planned twice, by the behavior manager
(straight line first, ordered candidates) and by the baseline (RRTConnect only, candidates as
generated), and the behavior manager's plan is executed to reach the next state. Reported per
case: median/p90 of the summed motion planning time, collision checks per second, the rate of
successful planner queries and of whole cases.
"""

from __future__ import annotations

import json
import platform
import statistics
import time
from typing import Any, Sequence

from planner.motion.manager import BehaviorManager, world_view
from planner.motion.message import build_message
from planner.motion.ompl_backend import PlanOptions

# The primitive sequences of the paper's cases (DESIGN.md Table 1, as `stamp plan` gives them), with
# the constraints the rules infer; case 7 covers its fridge-opening part only, case 8 is not covered.
CASES: dict[int, dict[str, Any]] = {
    1: {"scene": "cup_table", "steps": [("approach_arm", ["right_hand", "obj_cup"], []), ("close_hand", ["right_hand", "obj_cup"], []),
                                         ("transfer_object", ["right_hand", "obj_cup", "obj_human"], [])]},
    2: {"scene": "cup_table", "steps": [("approach_arm", ["right_hand", "obj_cup"], [("affordance", "wrap")]), ("close_hand", ["right_hand", "obj_cup"], []),
                                         ("transfer_object", ["right_hand", "obj_cup", "obj_human"], [("affordance", "grasp")])]},
    3: {"scene": "cup_table", "steps": [("approach_arm", ["right_hand", "obj_cup"], []), ("close_hand", ["right_hand", "obj_cup"], []),
                                         ("transfer_object", ["right_hand", "obj_cup", "obj_human"], [("robot_group", "dual_arm")])]},
    4: {"scene": "cup_table", "extend": ("obj_human", "right"),
        "steps": [("approach_arm", ["right_hand", "obj_cup"], []), ("close_hand", ["right_hand", "obj_cup"], []),
                  ("transfer_object", ["right_hand", "obj_cup", "obj_human"], [("goal_position", "person_hand")])]},
    5: {"scene": "drinks_table", "steps": [("approach_arm", ["right_hand", "obj_coffee", "obj_table"], []), ("close_hand", ["right_hand"], []),
                                            ("pour_object", ["right_hand", "obj_coffee", "obj_mug", "obj_table"], [("target_object", "obj_mug")])]},
    6: {"scene": "drinks_table", "steps": [("approach_arm", ["right_hand", "obj_juice", "obj_table"], []), ("close_hand", ["right_hand"], []),
                                            ("pour_object", ["right_hand", "obj_juice", "obj_glass", "obj_table"], [("target_object", "obj_glass")])]},
    # case 7's fridge part: go to the fridge, open it (the milk/juice relocation needs the task planner's re-plan)
    7: {"scene": "kitchen_fridge", "steps": [("approach_base", ["obj_fridge"], []),
                                              ("approach_arm", ["left_hand", "obj_fridge"], [("affordance", "door_handle")]),
                                              ("close_hand", ["left_hand"], []), ("open_door", ["left_hand", "obj_fridge"], [])]},
}


def scene_spec(scene: str) -> Any:
    """The SceneSpec of a knowledge-base scene (scene_description keeps a repeatable order)."""
    from reasoner.paths import kb_dir
    from reasoner.scene import load_scene_graph, scene_description
    from sim.types import SceneSpec

    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


def _world(scene: str, seed: int, cache: dict[str, Any]) -> Any:
    from sim.world import World

    if scene not in cache:
        cache[scene] = scene_spec(scene)
    return World(cache[scene], seed=seed, randomize=1.0)


def run_trial(case: int, seed: int, cache: dict[str, Any]) -> dict[str, Any]:
    """One seeded trial of a case: per-side planning time, checks, queries, success."""
    spec = CASES[case]
    world = _world(spec["scene"], seed, cache)
    try:
        if "extend" in spec:
            world.set_person_hand(*spec["extend"], True)
        out = {}
        stamp = BehaviorManager(world, PlanOptions(seed=seed))
        plain = BehaviorManager(world, PlanOptions(seed=seed), baseline=True)
        sides = {"stamp": stamp, "baseline": plain}
        acc = {k: {"time": 0.0, "checks": 0, "check_time": 0.0, "queries": 0, "queries_ok": 0, "ok": True} for k in sides}
        for name, args, cons in spec["steps"]:
            msg = build_message(name, args, cons, world_view(world))
            results = {}
            for key, bm in sides.items():
                r = bm.plan(msg)
                a = acc[key]
                a["time"] += r.planning_time
                a["checks"] += r.checks
                a["check_time"] += sum(q.seconds for q in r.queries)
                a["queries"] += len(r.queries)
                a["queries_ok"] += sum(q.ok for q in r.queries)
                a["ok"] = a["ok"] and r.ok
                results[key] = r
            if not results["stamp"].ok or not stamp.execute(results["stamp"]).ok:
                acc["stamp"]["ok"] = False
                break
        out.update(acc)
        return out
    finally:
        world.close()


def _summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    times = sorted(r["time"] for r in rows)
    checks = sum(r["checks"] for r in rows)
    ctime = sum(r["check_time"] for r in rows)
    q = sum(r["queries"] for r in rows)
    return {
        "median_s": statistics.median(times),
        "p90_s": times[min(len(times) - 1, int(0.9 * len(times)))],
        "success_rate": sum(r["ok"] for r in rows) / len(rows),
        "checks_per_s": checks / ctime if ctime > 0 else 0.0,
        "planner_success_rate": (sum(r["queries_ok"] for r in rows) / q) if q else 1.0,
        "queries": q,
    }


def bench(trials: int = 50, cases: Sequence[int] = tuple(CASES)) -> dict[str, Any]:
    """Run the benchmark; returns DESIGN.md's JSON object for ``kind = motion``."""
    cache: dict[str, Any] = {}
    per_case = []
    t0 = time.perf_counter()
    for case in cases:
        rows = [run_trial(case, seed, cache) for seed in range(trials)]
        s = _summary([r["stamp"] for r in rows])
        b = _summary([r["baseline"] for r in rows])
        per_case.append({"case": case, "trials": trials, **s, "baseline": b})
    return {"kind": "motion", "machine": {"python": platform.python_version(), "platform": platform.platform(),
                                          "processor": platform.processor()},
            "per_case": per_case, "wall_s": time.perf_counter() - t0,
            "cases_not_covered": sorted(set(range(1, 9)) - set(cases))}


def print_table(data: dict[str, Any]) -> None:
    print(f"{'case':>4} {'trials':>6} {'median s':>9} {'p90 s':>7} {'ok':>5} {'checks/s':>9} {'queries ok':>10} | "
          f"{'base med s':>10} {'base ok':>7} {'base q ok':>9}")
    for r in data["per_case"]:
        b = r["baseline"]
        print(f"{r['case']:>4} {r['trials']:>6} {r['median_s']:>9.3f} {r['p90_s']:>7.3f} {r['success_rate']:>5.0%} "
              f"{r['checks_per_s']:>9.0f} {r['planner_success_rate']:>10.1%} | {b['median_s']:>10.3f} {b['success_rate']:>7.0%} "
              f"{b['planner_success_rate']:>9.1%}")


def write_json(data: dict[str, Any], path: str) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=2)
