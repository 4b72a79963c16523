"""``stamp bench motion``: motion planning per case, stamp's behaviors against plain OMPL on the same queries.

Each trial runs a paper case end to end through the system (its scenario file
``tests/scenarios/caseN_*.toml``, seeded randomized poses): the plan, the constraints and the
re-plans come from the ontology and the rules, as in ``stamp run``. At every GetMotion the same
message in the same state is planned twice, by the behavior manager (straight line first, ordered
candidates) and by the baseline (RRTConnect only, candidates as generated); the behavior
manager's plan is the one executed. The trials run on the bench executor (``stamp.planner.app.bench_exec``:
local processes or Ray) and are gathered by ``stamp.planner.app.bench_run``. Reported per case: median/p90 of the summed motion planning
time, collision checks per second, the rate of successful planner queries and of whole runs.
"""

from __future__ import annotations

import json
import platform
import statistics
from typing import Any, Sequence

from stamp.planner.app.data import scenarios_dir

SCENARIOS = scenarios_dir()
CASES = tuple(range(1, 9))  # the paper's cases, each with its scenario file


def scene_spec(scene: str) -> Any:
    """The SceneSpec of a knowledge-base scene (scene_description keeps a repeatable order)."""
    from stamp.reasoner.paths import kb_dir
    from stamp.reasoner.scene import load_scene_graph, scene_description
    from stamp.sim.types import SceneSpec

    return SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))


def run_trial(case: int, seed: int, randomize: float = 1.0, scenario: str | None = None,
              kb: str | None = None, rules: str | None = None) -> dict[str, Any]:
    """One seeded run of a case: per side (stamp, baseline) planning time, checks, queries, success."""
    # the whole system drives the trial (a lazy import: the behavior manager does not need it)
    from stamp.planner.app.runtime import RunOptions, run_command
    from stamp.planner.app.scenario import find_case, load_scenario

    sc = load_scenario(scenario) if scenario else find_case(SCENARIOS, case)
    out = run_command(sc.command, RunOptions(scene=sc.scene, context=tuple(sc.context), seed=seed, kb=kb, rules=rules,
                                             randomize=randomize, shadow_baseline=True))
    acc = {k: {"time": 0.0, "checks": 0, "check_time": 0.0, "queries": 0, "queries_ok": 0, "ok": True}
           for k in ("stamp", "baseline")}
    for entry in out["motion_log"]:
        for key, a in acc.items():
            r = entry[key]
            a["time"] += r["seconds"]
            a["checks"] += r["checks"]
            a["check_time"] += r["check_seconds"]
            a["queries"] += r["queries"]
            a["queries_ok"] += r["queries_ok"]
            a["ok"] = a["ok"] and r["ok"]
    acc["stamp"]["ok"] = bool(out["success"])  # the run reached its goal (re-plans included)
    acc["stamp"]["primitives"] = len(out["motion_log"])
    return {"case": case, "seed": seed, **acc}


def raised_record(case: int, seed: int) -> dict[str, Any]:
    """The record of a trial that raised: not a success, no time (left out of the medians)."""
    side = {"time": None, "checks": 0, "check_time": 0.0, "queries": 0, "queries_ok": 0, "ok": False}
    return {"case": case, "seed": seed, "stamp": dict(side), "baseline": dict(side)}


def _summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    times = sorted(r["time"] for r in rows if r["time"] is not None)
    checks = sum(r["checks"] for r in rows)
    ctime = sum(r["check_time"] for r in rows)
    q = sum(r["queries"] for r in rows)
    return {
        "median_s": statistics.median(times) if times else None,
        "p90_s": times[min(len(times) - 1, int(0.9 * len(times)))] if times else None,
        "success_rate": sum(r["ok"] for r in rows) / len(rows),
        "checks_per_s": checks / ctime if ctime > 0 else 0.0,
        "planner_success_rate": (sum(r["queries_ok"] for r in rows) / q) if q else 1.0,
        "queries": q,
    }


def report(records: Sequence[dict[str, Any]], cases: Sequence[int], wall_s: float) -> dict[str, Any]:
    """DESIGN.md's JSON object for ``kind = motion`` from the per-trial records (a case with none has no row)."""
    per_case = []
    for case in cases:
        rows = [r for r in records if r["case"] == case]
        if rows:
            per_case.append({"case": case, "trials": len(rows), **_summary([r["stamp"] for r in rows]),
                             "baseline": _summary([r["baseline"] for r in rows])})
    return {"kind": "motion", "machine": {"python": platform.python_version(), "platform": platform.platform(),
                                          "processor": platform.processor()},
            "per_case": per_case, "wall_s": wall_s,
            "cases_not_covered": sorted(set(CASES) - set(cases))}


def _s(v: float | None, width: int) -> str:
    return f"{'-':>{width}}" if v is None else f"{v:>{width}.3f}"


def print_table(data: dict[str, Any]) -> None:
    print(f"{'case':>4} {'trials':>6} {'median s':>9} {'p90 s':>7} {'ok':>5} {'checks/s':>9} {'queries ok':>10} | "
          f"{'base med s':>10} {'base ok':>7} {'base q ok':>9}")
    for r in data["per_case"]:
        b = r["baseline"]
        print(f"{r['case']:>4} {r['trials']:>6} {_s(r['median_s'], 9)} {_s(r['p90_s'], 7)} {r['success_rate']:>5.0%} "
              f"{r['checks_per_s']:>9.0f} {r['planner_success_rate']:>10.1%} | {_s(b['median_s'], 10)} {b['success_rate']:>7.0%} "
              f"{b['planner_success_rate']:>9.1%}")
    for line in target_lines(data):
        print(line)


MOTION_TARGET_S = 1.0  # issue 5: motion planning per case (the paper: 3.4-9.1 s)
QUERY_TARGET = 0.99  # ... and the planner's success per query


def target_lines(data: dict[str, Any]) -> list[str]:
    """Issue 5's targets per case: met, or which figure misses."""
    out = []
    for r in data["per_case"]:
        misses = []
        if r["median_s"] is None:
            misses.append("no trial finished without raising")
        elif r["median_s"] > MOTION_TARGET_S:
            misses.append(f"motion planning {r['median_s']:.2f} s > {MOTION_TARGET_S:g} s")
        if r["planner_success_rate"] < QUERY_TARGET:
            misses.append(f"planner queries {r['planner_success_rate']:.1%} < {QUERY_TARGET:.0%}")
        out.append(f"case {r['case']}: " + ("targets met" if not misses else "MISSES " + "; ".join(misses)))
    return out


def write_json(data: dict[str, Any], path: str) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=2)
