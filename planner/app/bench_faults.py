"""``stamp bench faults``: success per injected fault kind over N seeded trials.

The faults are the scenario files ``tests/scenarios/fault_*.toml`` and, so that every fault kind is
reported, the pending ones in ``tests/scenarios/pending/`` (marked ``pending``); each names its
fault kind in ``[faults]``. A trial passes when the scenario's expectations hold for that seed.
The trials run on the executor of ``stamp.planner.app.bench_exec`` (local processes or Ray).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Callable

from stamp.planner.app.bench_cases import SCENARIOS, machine
from stamp.planner.app.bench_exec import Shipped, Trial
from stamp.planner.app.bench_run import BenchSpec, run_bench, write_json
from stamp.planner.app.scenario import load_scenario, run_scenario_file
from stamp.reasoner.errors import StampError


def _trial(path: str, seed: int, kb: str | None, rules: str | None) -> dict[str, Any]:
    res = run_scenario_file(path, seed, kb=kb, rules=rules)
    run = res["runs"][0]
    out = run["outcome"]
    return {"file": Path(path).name, "seed": seed, "passed": run["passed"], "problems": run["problems"],
            "retries": out.get("retries", 0), "failure": out.get("failure")}


def _raised(trial: Trial, reason: str) -> dict[str, Any]:
    return {"file": Path(trial.kwargs["path"].path).name, "seed": trial.kwargs["seed"], "passed": False,
            "problems": [f"the trial raised {reason}"], "retries": 0, "failure": reason}


def fault_files() -> list[Path]:
    return sorted(SCENARIOS.glob("fault_*.toml")) + sorted((SCENARIOS / "pending").glob("fault_*.toml"))


def fault_trials(args: argparse.Namespace, files: list[Path]) -> list[Trial]:
    """Seeds 0..trials-1 of each fault file (seed-major), each with the kb and rules folders it uses, to ship."""
    from stamp.reasoner.paths import kb_dir, rules_dir

    shipped = {}
    for f in files:
        sc = load_scenario(f)
        shipped[f] = {"path": Shipped(str(f)), "kb": Shipped(str(kb_dir(args.kb or sc.kb))),
                      "rules": Shipped(str(rules_dir(args.rules or sc.rules)))}
    # seed by seed, so that an interrupted bench has figures for every fault kind
    return [Trial(f"{f.name}/seed{s}", {**shipped[f], "seed": s}) for s in range(args.trials) for f in files]


def _report(args: argparse.Namespace, files: list[Path], t0: float) -> Callable[[list[dict[str, Any]]], dict[str, Any]]:
    kinds = {f.name: str(load_scenario(f).faults.get("kind", "?")) for f in files}
    pending = {kinds[f.name] for f in files if f.parent.name == "pending"}

    def report(records: list[dict[str, Any]]) -> dict[str, Any]:
        per: dict[str, list[dict[str, Any]]] = {}
        for r in records:
            per.setdefault(kinds[r["file"]], []).append(r)
        rows = []
        for kind, rs in sorted(per.items()):
            ok = sum(r["passed"] for r in rs)
            rows.append({"fault": kind, "trials": len(rs), "success_rate": ok / len(rs),
                         "mean_retries": sum(r["retries"] for r in rs) / len(rs),
                         "pending": kind in pending, "failures": [r for r in rs if not r["passed"]][:5]})
        return {"kind": "faults", "machine": machine(), "trials": args.trials, "per_fault": rows,
                "wall_s": time.perf_counter() - t0}

    return report


def _print_table(rows: list[dict[str, Any]], wall: float) -> None:
    print(f"{'fault kind':<28} trials  success  retries(mean)  first failure")
    for row in rows:
        first = next((("; ".join(r["problems"]) or str(r["failure"]))[:70] for r in row["failures"]), "")
        label = row["fault"] + (" (pending)" if row["pending"] else "")
        print(f"{label:<28} {row['trials']:>6}  {row['success_rate'] * 100:6.1f}%  {row['mean_retries']:13.2f}  {first}")
    print(f"target: at least 95% per recoverable fault; wall time {wall:.1f} s")


def bench_faults(args: argparse.Namespace) -> int:
    if args.trials < 1:
        raise StampError("--trials must be at least 1")
    files = fault_files()
    t0 = time.perf_counter()
    settings = {"kb": str(Path(args.kb).resolve()) if args.kb else None,
                "rules": str(Path(args.rules).resolve()) if args.rules else None}
    spec = BenchSpec("faults", settings, fault_trials(args, files), _trial, _raised, _report(args, files, t0))
    json_paths = [p for p in (args.json or args.resume,) if p]
    _, data = run_bench(args, spec, json_paths)
    _print_table(data["per_fault"], data["wall_s"])
    for p in json_paths:
        write_json(p, data)
    return 0
