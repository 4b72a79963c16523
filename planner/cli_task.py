"""Subcommands ``stamp plan``, ``stamp pddl`` and ``stamp bench planning``.

``plan`` runs the knowledge manager (states, goal, constraints) and the task planner, binds the
constraints to the plan (GetConstraints) and decomposes it (DecodePlan).  The percepts come from
a function (default: the scene's percept fixture), so the simulator can be plugged in later.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any, Callable, Sequence

from planner import pddl
from planner.decompose import decompose
from planner.task import Limits, TaskPlanner
from planner.types import PlanStatus
from reasoner.errors import ScenarioError

_REPO = Path(__file__).resolve().parent.parent
PerceptSource = Callable[[str], Sequence[str]]


def fixture_percepts(scene: str) -> list[str]:
    """The hand-written percepts of a scene (``tests/fixtures/percepts/<scene>.lp``)."""
    from reasoner.knowledge import read_facts

    path = _REPO / "tests" / "fixtures" / "percepts" / f"{scene}.lp"
    if not path.is_file():
        raise ScenarioError(f"no percepts for scene {scene!r}: {path} is missing (run with the simulator)")
    return read_facts(path)


def _planning_inputs(inf: Any) -> tuple[list[str], list[str], list[str]]:
    facts = [*inf.facts, *inf.suitable, *inf.context]
    return list(inf.states), list(inf.goal), facts


def plan_command(
    command: str, scene: str, context: Sequence[str] = (), percepts: PerceptSource = fixture_percepts,
    kb: str | None = None, rules: str | None = None, limits: Limits = Limits(),
) -> dict[str, Any]:
    """Reasoning + task planning + decomposition of one command; the DESIGN.md JSON object."""
    from reasoner.knowledge import KnowledgeManager

    km = KnowledgeManager(kb, rules)
    t0 = time.perf_counter()
    inf = km.infer(command, scene, percepts(scene), list(context))
    t1 = time.perf_counter()
    init, goal, facts = _planning_inputs(inf)
    result = TaskPlanner(rules, limits).plan(init, goal, facts)
    t2 = time.perf_counter()
    out: dict[str, Any] = {
        "command": command, "scene": scene, "context": list(inf.context), "requests": list(inf.requests),
        "ignored": list(inf.ignored), "goal": list(inf.goal),
        "states": list(inf.states), "constraints": list(inf.constraints), "status": result.status.value,
        "messages": list(result.messages), "compound_plan": [], "primitive_plan": [],
        "timings": {"knowledge_reasoning": inf.timings.get("knowledge_reasoning", t1 - t0), "task_planning": t2 - t1,
                    "ontology_load": inf.timings.get("ontology_load_s", 0.0)},
    }
    if result.plan is not None and result.plan.steps:
        compound = result.plan.as_strings()
        bound = km.constraints_for_plan(inf, compound)
        atoms = [*inf.constraints, *(f"bound({b.step + 1},{b.action},{b.key},{b.value})" for b in bound)]
        out["compound_plan"] = compound
        out["bound_constraints"] = [f"bound({b.step + 1},{b.action},{b.key},{b.value})" for b in bound]
        out["primitive_plan"] = [p.as_dict() for p in decompose(result.plan, atoms, rules)]
    return out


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
        from planner.runtime import RunOptions, live_percepts

        opts = RunOptions(scene=args.scene, context=tuple(args.context or ()), kb=args.kb, rules=args.rules)
        return lambda _scene: live_percepts(opts)
    if choice == "fixture":
        return fixture_percepts
    from reasoner.knowledge import read_facts

    path = Path(args.percepts)
    if not path.is_file():
        raise ScenarioError(f"percept file not found: {path}")
    return lambda _scene: read_facts(path)


def _cmd_plan(args: argparse.Namespace) -> int:
    limits = Limits(args.max_horizon, args.time_limit, args.memory_limit)
    out = plan_command(
        args.text, args.scene, args.context or [], _percept_source(args), kb=args.kb, rules=args.rules, limits=limits
    )
    _print_plan(out)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0 if out["status"] == PlanStatus.SOLVED.value else 1


def _cmd_pddl(args: argparse.Namespace) -> int:
    from reasoner.knowledge import KnowledgeManager

    km = KnowledgeManager(args.kb, args.rules)
    inf = km.infer(args.text, args.scene, _percept_source(args)(args.scene), args.context or [])
    init, goal, facts = _planning_inputs(inf)
    if args.lifted:
        from planner.pddl_lifted import write_lifted

        d, p = write_lifted(args.out, init, goal, facts, args.rules)
    else:
        d, p = pddl.write(args.out, init, goal, facts, args.rules)
    print(f"wrote {d} and {p}")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from planner.bench_planning import run_bench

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
