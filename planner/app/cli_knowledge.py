"""Knowledge subcommands: `kb check`, `rules check`, `shell`, `query`, `ask`, `why`, `bench reasoning`."""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Callable, Sequence

from stamp.planner.app.data import fixture_percepts_or_none, scenarios_dir
from stamp.reasoner.checks import check_kb, check_rules
from stamp.reasoner.errors import ScenarioError, StampError
from stamp.reasoner.kb import java_available
from stamp.reasoner.knowledge import KnowledgeManager, explain, read_facts
from stamp.reasoner.paths import kb_dir, rules_dir
from stamp.reasoner.query import ask, sparql

CASES = scenarios_dir()

PerceptSource = Callable[[str], Sequence[str]]


# Where percepts come from, by name (`--percepts-from`); the live simulator can register here.
PERCEPT_SOURCES: dict[str, PerceptSource] = {"fixtures": fixture_percepts_or_none, "none": lambda _scene: []}


def _percepts(args: argparse.Namespace) -> PerceptSource:
    if getattr(args, "percepts", None):
        facts = read_facts(args.percepts)
        return lambda _scene: facts
    name = getattr(args, "percepts_from", "fixtures")
    if name not in PERCEPT_SOURCES:
        raise StampError(f"unknown percept source {name!r} (known: {', '.join(PERCEPT_SOURCES)})")
    return PERCEPT_SOURCES[name]


def _manager(args: argparse.Namespace) -> KnowledgeManager:
    return KnowledgeManager(kb_dir=args.kb, rules_dir=args.rules)


def _default_scene(km: KnowledgeManager, scene: str | None) -> str:
    if scene:
        return scene
    names = km.scenes()
    if not names:
        raise StampError(f"no scenes in {km.kb_dir / 'scenes'}")
    return "cup_table" if "cup_table" in names else names[0]


# -- handlers -----------------------------------------------------------------------------
def _cmd_kb_check(args: argparse.Namespace) -> int:
    if not java_available() and not args.no_reasoner:
        print("note: no Java runtime found; HermiT consistency check skipped", file=sys.stderr)
    report = check_kb(kb_dir(args.kb), args.scene or None, reasoner=not args.no_reasoner)
    print(report.format())
    return 0 if report.ok else 2


def _cmd_rules_check(args: argparse.Namespace) -> int:
    from stamp.planner.rules_check import check_actions

    folder = rules_dir(args.rules)
    report, warnings = check_rules(folder)
    for w in warnings:
        print(f"warning: {w}")
    print(report.format())
    # The action library's own checks: unknown predicates, missing primitives, unbound parameters.
    problems = check_actions(folder / "actions.lp") if (folder / "actions.lp").is_file() else []
    for line in problems:
        print(line)
    if not problems and (folder / "actions.lp").is_file():
        print("actions.lp: every action well formed")
    return 0 if report.ok and not problems else 2


def _cmd_shell(args: argparse.Namespace) -> int:
    from stamp.reasoner.shell import KnowledgeShell

    km = _manager(args)
    scene = _default_scene(km, args.scene)
    shell = KnowledgeShell(km, scene, _percepts(args))
    if args.context:
        shell.onecmd("context " + " ".join(args.context))
    shell.cmdloop()
    return 0


def _cmd_query(args: argparse.Namespace) -> int:
    km = _manager(args)
    scene = _default_scene(km, args.scene)
    print(sparql(km.scene(scene).kb, args.sparql).format())
    return 0


def _inference(args: argparse.Namespace, km: KnowledgeManager, scene: str) -> Any:
    percepts = _percepts(args)(scene)
    if args.command_text:
        inf = km.infer(args.command_text, scene, percepts, args.context or ())
    else:
        inf = km.infer_states(scene, percepts, args.context or ())
    for w in inf.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return inf


def _cmd_ask(args: argparse.Namespace) -> int:
    km = _manager(args)
    scene = _default_scene(km, args.scene)
    inf = _inference(args, km, scene)
    print(ask(km.model(inf), args.atom).format())
    return 0


def _cmd_why(args: argparse.Namespace) -> int:
    km = _manager(args)
    scene = _default_scene(km, args.scene)
    inf = _inference(args, km, scene)
    print(explain(km, args.atom, inf, args.depth).format())
    return 0


def bench_reasoning(km: KnowledgeManager, cases: Sequence[Any], trials: int, percepts: PerceptSource) -> dict[str, Any]:
    """Median seconds of parse + states + goal + constraints per case, ontology already loaded.

    :param cases: scenario objects with ``case``, ``scene``, ``command``, ``context``
    :param percepts: the percept source (scene -> facts)
    """
    load = {}
    for scene in sorted({c.scene for c in cases}):
        t0 = time.perf_counter()
        km.scene(scene)
        load[scene] = time.perf_counter() - t0
    per_case = []
    for c in cases:
        facts = list(percepts(c.scene))
        km.infer(c.command, c.scene, facts, c.context)  # warm-up
        times, parts = [], []
        for _ in range(trials):
            t0 = time.perf_counter()
            inf = km.infer(c.command, c.scene, facts, c.context)
            times.append(time.perf_counter() - t0)
            parts.append(inf.timings)
        per_case.append(
            {
                "case": c.case, "scene": c.scene, "command": c.command, "trials": trials,
                "median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
                "ground_median_s": statistics.median(p["ground_s"] for p in parts),
                "solve_median_s": statistics.median(p["solve_s"] for p in parts),
                "goal": list(inf.goal), "constraints": list(inf.constraints),
            }
        )
    return {
        "kind": "reasoning",
        "machine": {"platform": platform.platform(), "python": platform.python_version(), "processor": platform.processor() or platform.machine()},
        "target_s": 0.010,
        "ontology_load_s": load,
        "per_case": per_case,
    }


def _cmd_bench(args: argparse.Namespace) -> int:
    from stamp.planner.app.scenario import load_scenario

    files = sorted(Path(args.cases).glob("case*.toml"))
    if not files:
        raise ScenarioError(f"no case files (case*.toml) in {args.cases}")
    cases = sorted((load_scenario(f) for f in files), key=lambda s: s.case or 0)
    result = bench_reasoning(_manager(args), cases, args.trials, _percepts(args))
    for scene, s in result["ontology_load_s"].items():
        print(f"ontology load {scene:16s} {s * 1000:8.1f} ms (once)")
    for row in result["per_case"]:
        print(f"case {row['case']}  {row['scene']:16s} median {row['median_s'] * 1000:6.2f} ms  (ground {row['ground_median_s'] * 1000:.2f}, solve {row['solve_median_s'] * 1000:.2f}; {row['trials']} runs)")
    worst = max(r["median_s"] for r in result["per_case"])
    print(f"worst median {worst * 1000:.2f} ms (target {result['target_s'] * 1000:.0f} ms)")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2), encoding="utf-8")
    return 0


# -- registration -------------------------------------------------------------------------
def _scene_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", metavar="NAME", help="kb/scenes/NAME.ttl (default cup_table)")
    p.add_argument("--percepts", metavar="FILE.lp", help="percept facts from a file (default: the scene's fixture)")
    p.add_argument("--percepts-from", default="fixtures", metavar="SOURCE", help=f"percept source: {', '.join(PERCEPT_SOURCES)}")
    p.add_argument("--context", nargs="*", metavar="ATOM", help="situation facts, e.g. respectful(obj_human)")


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add the knowledge subcommands to the `stamp` parser."""
    kb = sub.add_parser("kb", help="ontology tools", parents=[common])
    kb_sub = kb.add_subparsers(dest="kb_command", metavar="ACTION")
    kb_sub.required = True
    c = kb_sub.add_parser("check", parents=[common], help="consistency (HermiT) and the project's own checks")
    c.add_argument("--scene", nargs="*", metavar="NAME", help="scenes to check (default all)")
    c.add_argument("--no-reasoner", action="store_true", help="skip HermiT")
    c.set_defaults(handler=_cmd_kb_check)

    rules = sub.add_parser("rules", help="rule tools", parents=[common])
    rules_sub = rules.add_subparsers(dest="rules_command", metavar="ACTION")
    rules_sub.required = True
    r = rules_sub.add_parser("check", parents=[common], help="load and ground every rule file, report file:line:col")
    r.set_defaults(handler=_cmd_rules_check)

    sh = sub.add_parser("shell", parents=[common], help="interactive SPARQL / ASP queries and why")
    _scene_args(sh)
    sh.set_defaults(handler=_cmd_shell)

    q = sub.add_parser("query", parents=[common], help="one SPARQL query (stamp: rdfs: owl: ... predefined)")
    q.add_argument("sparql", metavar="SPARQL")
    q.add_argument("--scene", metavar="NAME")
    q.set_defaults(handler=_cmd_query)

    for name, handler, helptext in (("ask", _cmd_ask, "one ASP query over the inferred model, e.g. \"graspedBy(H,O)\""),
                                    ("why", _cmd_why, "explain an atom by its rule and facts")):
        a = sub.add_parser(name, parents=[common], help=helptext)
        a.add_argument("atom", metavar="ATOM")
        a.add_argument("--command", dest="command_text", metavar="CMD", help="infer for this request first (goal, constraints)")
        if name == "why":
            a.add_argument("--depth", type=int, default=3, help="levels of derived atoms to explain (default 3)")
        _scene_args(a)
        a.set_defaults(handler=handler)

    b = bench_sub.add_parser("reasoning", parents=[common], help="knowledge reasoning per case (median of N runs)")
    b.add_argument("--trials", type=int, default=50)
    b.add_argument("--json", metavar="PATH")
    b.add_argument("--cases", default=str(CASES), metavar="DIR", help="folder of case*.toml")
    b.add_argument("--percepts", metavar="FILE.lp", help="one percept file for every case")
    b.add_argument("--percepts-from", default="fixtures", metavar="SOURCE", help=f"percept source: {', '.join(PERCEPT_SOURCES)}")
    b.set_defaults(handler=_cmd_bench)
