"""Subcommands ``stamp plan``, ``stamp pddl`` and ``stamp bench planning``.

``plan`` runs :func:`stamp.planner.symbolic.plan_command`: the knowledge manager (states, goal,
constraints), the task planner, GetConstraints and DecodePlan, on the percepts of ``--percepts``
(a file, the scene's fixture, or by default what the robot perceives in the built scene).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from stamp.planner import pddl
from stamp.planner.app.data import fixture_percepts
from stamp.planner.symbolic import PerceptSource, plan_command, planning_inputs
from stamp.planner.task import Limits
from stamp.planner.types import PlanStatus
from stamp.reasoner.errors import ScenarioError


def _print_plan(out: dict[str, Any]) -> None:
    print(f"command:     {out['command']}  (scene {out['scene']}, context {' '.join(out['context']) or '-'})")
    ignored = f"  (left out: {' '.join(out['ignored'])})" if out.get("ignored") else ""
    print(f"understood:  {' '.join(out.get('requests', []))}{ignored}")
    print(f"goal:        {' '.join(out['goal'])}")
    print(f"states:      {' '.join(out['states'])}")
    print(f"constraints: {' '.join(out['constraints']) or '-'}")
    if not out["compound_plan"]:
        print(f"no plan: {out['status']} {'; '.join(out['messages'])}")
        return
    print("compound plan:")
    for i, a in enumerate(out["compound_plan"], 1):
        print(f"  {i}. {a}")
    print("primitive plan:")
    for i, p in enumerate(out["primitive_plan"], 1):
        cons = ", ".join(f"{c['key']}={c['value']}" for c in p["constraints"])
        print(f"  {i:2}. {p['action']:<55} [{p['behavior']}]" + (f"  {cons}" if cons else ""))
    t = out["timings"]
    print(f"timings: knowledge reasoning {t['knowledge_reasoning'] * 1000:.1f} ms, task planning {t['task_planning'] * 1000:.1f} ms")


def _percept_source(args: argparse.Namespace) -> PerceptSource:
    """``--percepts FILE`` (e.g. the situation after a failure), ``--percepts fixture`` (the scene's
    hand-written fixture), or by default what the robot perceives in the freshly built scene."""
    choice = getattr(args, "percepts", None)
    if not choice:
        from stamp.planner.app.runtime import RunOptions, live_percepts

        opts = RunOptions(scene=args.scene, context=tuple(args.context or ()), kb=args.kb, rules=args.rules)
        return lambda _scene: live_percepts(opts)
    if choice == "fixture":
        return fixture_percepts
    from stamp.reasoner.knowledge import read_facts

    path = Path(args.percepts)
    if not path.is_file():
        raise ScenarioError(f"percept file not found: {path}")
    return lambda _scene: read_facts(path)


def _cmd_plan(args: argparse.Namespace) -> int:
    limits = Limits(args.max_horizon, args.time_limit, args.memory_limit)
    out = plan_command(
        args.text, args.scene, args.context or [], percepts=_percept_source(args), kb=args.kb, rules=args.rules, limits=limits
    )
    _print_plan(out)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0 if out["status"] == PlanStatus.SOLVED.value else 1


def _cmd_pddl(args: argparse.Namespace) -> int:
    from stamp.reasoner.knowledge import KnowledgeManager

    km = KnowledgeManager(args.kb, args.rules)
    inf = km.infer(args.text, args.scene, _percept_source(args)(args.scene), args.context or [])
    init, goal, facts = planning_inputs(inf)
    if args.lifted:
        from stamp.planner.pddl_lifted import write_lifted

        d, p = write_lifted(args.out, init, goal, facts, args.rules)
    else:
        d, p = pddl.write(args.out, init, goal, facts, args.rules)
    print(f"wrote {d} and {p}")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from stamp.planner.app.bench_planning import run_bench

    run_bench(args.trials, args.json, args.rules, args.external_timeout, fast_downward=args.fast_downward)
    return 0


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add ``plan``, ``pddl`` and ``bench planning``."""
    p = sub.add_parser("plan", parents=[common], help="reasoning + task plan (no motion)")
    p.add_argument("text", metavar="CMD", help='the request, e.g. "Give me a milk"')
    p.add_argument("--scene", default="cup_table")
    p.add_argument("--context", nargs="*", metavar="ATOM", help="situation facts, e.g. formal_serving")
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--percepts", metavar="FILE", help="percept facts (.lp), or 'fixture'; default: perceive the built scene")
    p.add_argument("--max-horizon", type=int, default=Limits.max_horizon)
    p.add_argument("--time-limit", type=float, default=Limits.time_s, metavar="S")
    p.add_argument("--memory-limit", type=int, default=Limits.memory_mb, metavar="MB")
    p.set_defaults(handler=_cmd_plan)
    q = sub.add_parser("pddl", parents=[common], help="write domain.pddl and problem.pddl of a request")
    q.add_argument("text", metavar="CMD")
    q.add_argument("--scene", default="cup_table")
    q.add_argument("--context", nargs="*", metavar="ATOM")
    q.add_argument("--out", required=True, metavar="DIR")
    q.add_argument("--percepts", metavar="FILE", help="percept facts (.lp), or 'fixture'; default: perceive the built scene")
    q.add_argument("--lifted", action="store_true",
                   help="the library's schemas as ADL (Fast Downward and editors) instead of ground STRIPS (any planner)")
    q.set_defaults(handler=_cmd_pddl)
    b = bench_sub.add_parser("planning", parents=[common], help="task planning per case and scaling vs pyperplan")
    b.add_argument("--trials", type=int, default=50)
    b.add_argument("--json", metavar="PATH")
    b.add_argument("--external-timeout", type=float, default=10.0, metavar="S", help="seconds per problem for the external planner")
    b.add_argument("--fast-downward", metavar="PATH",
                   help="a Fast Downward build's fast-downward.py driver (run with --alias lama-first) or its downward search binary (the lama-first syntax it accepts is detected; needs fast-downward-translate)")
    b.set_defaults(handler=_cmd_bench)
