"""``stamp bench faults``: success per injected fault kind over N seeded trials.

The faults are the scenario files ``tests/scenarios/fault_*.toml`` and, so that every fault kind is
reported, the pending ones in ``tests/scenarios/pending/`` (marked ``pending``); each names its
fault kind in ``[faults]``. A trial passes when the scenario's expectations hold for that seed.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from planner.bench_cases import SCENARIOS, machine
from planner.scenario import load_scenario


def _trial(path: str, seed: int, kb: str | None, rules: str | None) -> dict[str, Any]:
    from planner.cli_run import run_scenario_file

    res = run_scenario_file(path, seed, kb=kb, rules=rules)
    run = res["runs"][0]
    out = run["outcome"]
    return {"file": Path(path).name, "seed": seed, "passed": run["passed"], "problems": run["problems"],
            "retries": out.get("retries", 0), "failure": out.get("failure")}


def bench_faults(args: argparse.Namespace) -> int:
    files = sorted(SCENARIOS.glob("fault_*.toml")) + sorted((SCENARIOS / "pending").glob("fault_*.toml"))
    kinds = {str(f): str(load_scenario(f).faults.get("kind", "?")) for f in files}
    pending = {kinds[str(f)] for f in files if f.parent.name == "pending"}
    jobs = [(str(f), s) for f in files for s in range(args.trials)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(_trial, *zip(*[(p, s, args.kb, args.rules) for p, s in jobs]))) if jobs else []
    per: dict[str, list[dict[str, Any]]] = {}
    for r, (p, _) in zip(results, jobs):
        per.setdefault(kinds[p], []).append(r)
    rows = []
    print(f"{'fault kind':<28} trials  success  retries(mean)  first failure")
    for kind, rs in sorted(per.items()):
        ok = sum(r["passed"] for r in rs)
        first = next((("; ".join(r["problems"]) or str(r["failure"]))[:70] for r in rs if not r["passed"]), "")
        mean_retries = sum(r["retries"] for r in rs) / len(rs)
        rows.append({"fault": kind, "trials": len(rs), "success_rate": ok / len(rs), "mean_retries": mean_retries,
                     "pending": kind in pending, "failures": [r for r in rs if not r["passed"]][:5]})
        label = kind + (" (pending)" if kind in pending else "")
        print(f"{label:<28} {len(rs):>6}  {ok / len(rs) * 100:6.1f}%  {mean_retries:13.2f}  {first}")
    wall = time.perf_counter() - t0
    print(f"target: at least 95% per recoverable fault; wall time {wall:.1f} s")
    data = {"kind": "faults", "machine": machine(), "trials": args.trials, "per_fault": rows, "wall_s": wall}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=2, default=str))
    return 0
