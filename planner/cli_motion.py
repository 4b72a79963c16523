"""``stamp bench motion``: motion planning per case against a plain OMPL baseline (see planner.motion.bench_motion)."""

from __future__ import annotations

import argparse
from typing import Any

from reasoner.errors import StampError


def _cmd_bench_motion(args: argparse.Namespace) -> int:
    from planner.motion import bench_motion

    if args.trials < 1:
        raise StampError("--trials must be at least 1")
    from planner.bench_cases import parse_cases

    cases = parse_cases(args.cases) if args.cases else list(bench_motion.CASES)  # "1-8", "1,3,5"
    data = bench_motion.bench(args.trials, cases)
    bench_motion.print_table(data)
    if args.json:
        bench_motion.write_json(data, args.json)
    return 0


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add ``bench motion``."""
    p = bench_sub.add_parser("motion", parents=[common], help="motion planning per case vs plain OMPL RRTConnect")
    p.add_argument("--trials", type=int, default=50)
    p.add_argument("--cases", default="", help="comma-separated case numbers (default: all covered)")
    p.add_argument("--json", metavar="PATH")
    p.set_defaults(handler=_cmd_bench_motion)
