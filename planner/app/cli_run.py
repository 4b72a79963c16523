"""``stamp run``, ``stamp scenario``, ``stamp bench cases`` and ``stamp bench faults``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Mapping

from stamp.planner.app.bench_exec import add_executor_args
from stamp.planner.app.scenario import load_scenario, run_scenario_file
from stamp.reasoner.errors import StampError


def _write_json(path: str | None, data: Mapping[str, Any]) -> None:
    if path:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(data, indent=2, default=str) + "\n")


def _print_transition(tr: Any) -> None:
    detail = f"  {tr.detail}" if tr.detail else ""
    print(f"[{tr.t * 1000:8.1f} ms] {tr.state:<18}{detail}", flush=True)


def _cmd_run(args: argparse.Namespace) -> int:
    from stamp.planner.app.runtime import RunOptions, run_command

    options = RunOptions(
        scene=args.scene,
        context=tuple(args.context or ()),
        seed=args.seed,
        kb=args.kb,
        rules=args.rules,
        gif=args.gif,
        gui=args.gui,
        randomize=args.randomize,
        spread=args.spread,
        max_retries=args.max_retries,
    )
    outcome = run_command(args.cmd, options, trace=None if args.quiet else _print_transition)
    _write_json(args.json, outcome)
    t = outcome["timings"]
    print(
        f"{'SUCCESS' if outcome['success'] else 'FAILED'}: {outcome['command']!r} on {outcome['scene']}"
        f" — reasoning {t.get('knowledge_reasoning', 0) * 1000:.1f} ms, task planning {t.get('task_planning', 0) * 1000:.1f} ms,"
        f" motion planning {t.get('motion_planning', 0):.2f} s, robot movement {t.get('robot_movement', 0):.1f} s (simulated),"
        f" total {t.get('total', 0):.2f} s, retries {outcome['retries']}"
    )
    if outcome.get("metrics"):
        print("metrics: " + ", ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in outcome["metrics"].items()))
    if not outcome["success"]:
        print(f"reason: {outcome['failure']}", file=sys.stderr)
        return 1
    return 0


def _cmd_scenario(args: argparse.Namespace) -> int:
    from stamp.planner.app.scenario import scenario_paths

    files, skipped = scenario_paths(args.files)
    for note in skipped:
        print(f"skipped {note}", file=sys.stderr)
    if not files:
        raise StampError(f"no scenario files (*.toml) in {' '.join(args.files)}")
    rows = []
    for path in map(str, files):
        for trial in range(args.trials):
            sc = load_scenario(path)
            seeds = list(sc.seeds) if args.trials == 1 else [sc.seeds[0] + trial]
            for s in seeds:
                res = run_scenario_file(path, s, kb=args.kb, rules=args.rules)
                rows.extend(res["runs"])
    width = max([len(r["name"]) for r in rows] + [8])
    print(f"{'scenario':<{width}}  seed  result  notes")
    for r in rows:
        note = "; ".join(r["problems"])[:160]
        print(f"{r['name']:<{width}}  {r['seed']:>4}  {'pass' if r['passed'] else 'FAIL':<6}  {note}")
    passed = sum(r["passed"] for r in rows)
    print(f"{passed} passed, {len(rows) - passed} failed")
    _write_json(args.json, {"scenarios": [{k: v for k, v in r.items() if k != "outcome"} | {"timings": r["outcome"].get("timings", {})} for r in rows],
                            "passed": passed, "failed": len(rows) - passed})
    return 0 if passed == len(rows) else 1


def _cmd_bench_cases(args: argparse.Namespace) -> int:
    from stamp.planner.app.bench_cases import bench_cases

    return bench_cases(args)


def _cmd_bench_faults(args: argparse.Namespace) -> int:
    from stamp.planner.app.bench_faults import bench_faults

    return bench_faults(args)


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("run", parents=[common], help="carry out a request in the simulator (the main job)")
    p.add_argument("cmd", metavar="CMD", help='the request, e.g. "Give me a cup"')
    p.add_argument("--scene", default="cup_table", help="scene of kb/scenes (default: cup_table)")
    p.add_argument("--context", action="extend", nargs="+", metavar="ATOM", help="situation facts (ASP atoms)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--randomize", type=float, default=0.0, help="seeded pose randomization scale (0 = scene poses)")
    p.add_argument("--spread", default="default", help="how far randomization moves things: default (3 cm, 8 deg) or wide "
                   "(8 cm, 30 deg, people 15 cm)")
    p.add_argument("--max-retries", type=int, default=3)
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--gif", metavar="PATH")
    p.add_argument("--gui", action="store_true", help="open PyBullet's window (needs a display)")
    p.add_argument("--quiet", action="store_true", help="no per-transition trace")
    p.set_defaults(handler=_cmd_run)

    p = sub.add_parser("scenario", parents=[common], help="run scenario files and check their expectations")
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario files (*.toml) or folders of them; other files are skipped")
    p.add_argument("--trials", type=int, default=1, help="trials per file (seeds from the file's first seed on)")
    p.add_argument("--json", metavar="PATH")
    p.set_defaults(handler=_cmd_scenario)

    p = bench_sub.add_parser("cases", parents=[common], help="the paper's Table 2: success and module times per case")
    p.add_argument("--trials", type=int, default=50)
    p.add_argument("--cases", default="1-8", help="e.g. 1-8 or 1,3,5")
    add_executor_args(p, jobs=2)
    p.add_argument("--out", metavar="DIR", default="out/bench_cases")
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--randomize", type=float, default=1.0, help="pose randomization scale of the trials")
    p.add_argument("--spread", default="default", help="how far randomization moves things: default (objects 3 cm, 8 deg) or "
                   "wide (objects 8 cm, 30 deg, people 15 cm)")
    p.set_defaults(handler=_cmd_bench_cases)

    p = bench_sub.add_parser("faults", parents=[common], help="success per injected fault kind")
    p.add_argument("--trials", type=int, default=50)
    add_executor_args(p, jobs=2)
    p.add_argument("--json", metavar="PATH")
    p.set_defaults(handler=_cmd_bench_faults)
