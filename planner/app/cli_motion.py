"""``stamp bench motion``: motion planning per case against a plain OMPL baseline (see stamp.planner.app.bench_motion)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from stamp.reasoner.errors import StampError


def _cmd_bench_motion(args: argparse.Namespace) -> int:
    from stamp.planner.app.bench_cases import parse_cases
    from stamp.planner.app.bench_exec import Shipped, Trial
    from stamp.planner.app.bench_run import BenchSpec, run_bench, write_json
    from stamp.planner.app import bench_motion
    from stamp.planner.app.scenario import find_case
    from stamp.reasoner.paths import kb_dir, rules_dir

    if args.trials < 1:
        raise StampError("--trials must be at least 1")
    cases = parse_cases(args.cases) if args.cases else list(bench_motion.CASES)  # "1-8", "1,3,5"
    kb, rules = Shipped(str(kb_dir(args.kb))), Shipped(str(rules_dir(args.rules)))
    files = {c: Shipped(str(find_case(bench_motion.SCENARIOS, c).path)) for c in cases}
    trials = [Trial(f"case{c}/seed{s}", {"case": c, "seed": s, "scenario": files[c], "kb": kb, "rules": rules})
              for c in cases for s in range(args.trials)]
    t0 = time.perf_counter()
    settings = {"kb": str(Path(args.kb).resolve()) if args.kb else None,
                "rules": str(Path(args.rules).resolve()) if args.rules else None}
    spec = BenchSpec("motion", settings, trials, bench_motion.run_trial,
                     lambda t, _reason: bench_motion.raised_record(t.kwargs["case"], t.kwargs["seed"]),
                     lambda records: bench_motion.report(records, cases, time.perf_counter() - t0))
    json_paths = [p for p in (args.json or args.resume,) if p]
    _, data = run_bench(args, spec, json_paths)
    bench_motion.print_table(data)
    for p in json_paths:
        write_json(p, data)
    return 0


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add ``bench motion``."""
    from stamp.planner.app.bench_exec import add_executor_args

    p = bench_sub.add_parser("motion", parents=[common], help="motion planning per case vs plain OMPL RRTConnect")
    p.add_argument("--trials", type=int, default=50)
    p.add_argument("--cases", default="", help="comma-separated case numbers (default: all covered)")
    p.add_argument("--json", metavar="PATH")
    add_executor_args(p, jobs=1)
    p.set_defaults(handler=_cmd_bench_motion)
