"""``stamp bench commands``: the command corpus (``tests/commands/corpus.toml``, shipped as package data: planner/app/data.py) through the knowledge manager.

Each phrasing of the corpus is parsed and reasoned over in its scene (the scene's percept
fixture, no simulator) and its goal compared with the one the corpus gives, or its refusal with
the error kind and message the corpus expects.  The same function backs the corpus test.  In the
bench each scene's phrasings are one trial (one knowledge manager), run on the bench executor
(``stamp.planner.app.bench_exec``: local processes or Ray).
"""

from __future__ import annotations

import argparse
import platform
import re
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from stamp.planner.app.bench_exec import Shipped, Trial, add_executor_args
from stamp.planner.app.data import command_corpus
from stamp.reasoner.errors import CommandError, GoalError, ScenarioError

CORPUS = command_corpus()
_GROUP_KEYS = {"scene", "context", "phrasings", "goal", "requests", "error", "match"}
_ERRORS = {"CommandError": CommandError, "GoalError": GoalError}


@dataclass(frozen=True)
class Phrasing:
    """One command of the corpus with the outcome it must have."""

    text: str
    scene: str
    context: tuple[str, ...] = ()
    goal: tuple[str, ...] | None = None  # exact goal set, or None for a refusal
    requests: tuple[str, ...] | None = None  # exact request facts, when the corpus gives them
    error: str | None = None  # "CommandError" or "GoalError"
    match: str = ""  # regex the error message must contain

    @property
    def expected(self) -> str:
        return " ".join(self.goal) if self.goal is not None else f"{self.error}: /{self.match}/"


def _norm(atom: str) -> str:
    return re.sub(r"\s+", "", atom)


def load_corpus(path: str | Path = CORPUS) -> list[Phrasing]:
    """Read a corpus file (format in its header); a malformed one raises ScenarioError naming the group."""
    from stamp.planner.app.scenario import read_toml

    p = Path(path)
    data = read_toml(p, "corpus file")
    groups = data.get("group")
    if not isinstance(groups, list) or not groups:
        raise ScenarioError(f"{p}: no [[group]] tables")
    out: list[Phrasing] = []
    for n, g in enumerate(groups, 1):
        where = f"{p}: group {n}"
        bad = set(g) - _GROUP_KEYS
        if bad:
            raise ScenarioError(f"{where}: unknown key(s) {', '.join(sorted(bad))}; known: {', '.join(sorted(_GROUP_KEYS))}")
        if not isinstance(g.get("scene"), str) or not isinstance(g.get("phrasings"), list):
            raise ScenarioError(f"{where}: needs 'scene' (a string) and 'phrasings' (a list of strings)")
        if ("goal" in g) == ("error" in g):
            raise ScenarioError(f"{where}: give either 'goal' or 'error' (with 'match')")
        if "error" in g and g["error"] not in _ERRORS:
            raise ScenarioError(f"{where}: 'error' must be one of {', '.join(_ERRORS)}, not {g['error']!r}")
        goal = tuple(sorted(_norm(a) for a in g["goal"])) if "goal" in g else None
        requests = tuple(_norm(a) for a in g["requests"]) if "requests" in g else None
        for text in g["phrasings"]:
            out.append(Phrasing(str(text), g["scene"], tuple(g.get("context", ())), goal, requests,
                                g.get("error"), str(g.get("match", ""))))
    return out


def check_phrasing(km: Any, ph: Phrasing, percepts: Sequence[str]) -> dict[str, Any]:
    """Run one phrasing; ``{"text", "scene", "expected", "got", "ok", "seconds"}`` (got: the goal or the error)."""
    t0 = time.perf_counter()
    problem = ""
    try:
        inf = km.infer(ph.text, ph.scene, percepts, list(ph.context))
    except (CommandError, GoalError) as exc:
        seconds = time.perf_counter() - t0
        got = f"{type(exc).__name__}: {exc}"
        if ph.error is None:
            problem = "refused"
        elif not isinstance(exc, _ERRORS[ph.error]) or not re.search(ph.match, str(exc)):
            problem = "another refusal"
    else:
        seconds = time.perf_counter() - t0
        goal = tuple(sorted(_norm(a) for a in inf.goal))
        got = " ".join(goal)
        if ph.goal is None:
            problem = "not refused"
        elif goal != ph.goal:
            problem = "another goal"
        elif ph.requests is not None and tuple(_norm(r) for r in inf.requests) != ph.requests:
            problem = "other request facts"
            got += "  (requests " + " ".join(inf.requests) + ")"
    return {"text": ph.text, "scene": ph.scene, "context": list(ph.context), "expected": ph.expected, "got": got,
            "ok": not problem, "problem": problem, "seconds": seconds}


def check_scene(phrasings: Sequence[Phrasing], kb: str | None = None, rules: str | None = None) -> list[dict[str, Any]]:
    """Every phrasing through one fresh knowledge manager: a row each (see check_phrasing)."""
    from stamp.planner.app.data import fixture_percepts_or_none as fixture_percepts
    from stamp.reasoner.knowledge import KnowledgeManager

    km = KnowledgeManager(kb, rules)
    percepts: dict[str, list[str]] = {}
    rows = []
    for ph in phrasings:
        if ph.scene not in percepts:
            percepts[ph.scene] = fixture_percepts(ph.scene)
            km.scene(ph.scene)
            km.lexicon.prepare()
        rows.append(check_phrasing(km, ph, percepts[ph.scene]))
    return rows


def summarize(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The bench's JSON object (``kind`` commands) from the rows of the phrasings."""
    passed = sum(r["ok"] for r in rows)
    refusals = [r for r in rows if r["expected"].split(":")[0] in _ERRORS]
    return {
        "kind": "commands",
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "processor": platform.processor() or platform.machine()},
        "phrasings": len(rows),
        "passed": passed,
        "accuracy": passed / len(rows) if rows else 0.0,
        "refusals": len(refusals),
        "median_s": statistics.median(r["seconds"] for r in rows) if rows else 0.0,
        "misses": [r for r in rows if not r["ok"]],
        "per_case": list(rows),
    }


def run_corpus(phrasings: Sequence[Phrasing], kb: str | None = None, rules: str | None = None) -> dict[str, Any]:
    """Every phrasing through a fresh knowledge manager, here: the bench's JSON object."""
    return summarize(check_scene(phrasings, kb, rules))


def scene_trial(corpus: str, scene: str, kb: str | None, rules: str | None) -> dict[str, Any]:
    """A trial of the bench: the corpus' phrasings of one scene (the corpus file read where the trial runs)."""
    return {"scene": scene, "rows": check_scene([ph for ph in load_corpus(corpus) if ph.scene == scene], kb, rules)}


def _raised(corpus: Sequence[Phrasing]) -> Any:
    """The record of a scene's trial that raised: each of its phrasings a miss with the reason."""
    def failed(trial: Trial, reason: str) -> dict[str, Any]:
        scene = trial.kwargs["scene"]
        return {"scene": scene, "rows": [{"text": ph.text, "scene": scene, "context": list(ph.context), "expected": ph.expected,
                                          "got": f"the trial raised {reason}", "ok": False, "problem": "trial raised",
                                          "seconds": 0.0} for ph in corpus if ph.scene == scene]}
    return failed


def _cmd_bench_commands(args: argparse.Namespace) -> int:
    from stamp.planner.app.bench_run import BenchSpec, run_bench, write_json
    from stamp.reasoner.paths import kb_dir, rules_dir

    corpus = load_corpus(args.corpus)
    scenes = list(dict.fromkeys(ph.scene for ph in corpus))  # in corpus order
    shipped = {"corpus": Shipped(str(args.corpus)), "kb": Shipped(str(kb_dir(args.kb))), "rules": Shipped(str(rules_dir(args.rules)))}
    trials = [Trial(f"scene:{s}", {"scene": s, **shipped}) for s in scenes]
    settings = {"corpus": str(Path(args.corpus).resolve()), "kb": str(Path(args.kb).resolve()) if args.kb else None,
                "rules": str(Path(args.rules).resolve()) if args.rules else None}
    spec = BenchSpec("commands", settings, trials, scene_trial, _raised(corpus),
                     lambda records: summarize([row for r in records for row in r["rows"]]) | {"corpus": str(args.corpus)})
    json_paths = [p for p in (args.json or args.resume,) if p]
    _, result = run_bench(args, spec, json_paths)
    print(f"command corpus {args.corpus}: {result['phrasings']} phrasings ({result['refusals']} to refuse) in {', '.join(sorted(scenes))}")
    for m in result["misses"]:
        print(f"MISS [{m['scene']}] {m['text']!r}: {m['problem']}\n     expected {m['expected']}\n     got      {m['got']}")
    print(f"accuracy {result['accuracy'] * 100:.1f}% ({result['passed']}/{result['phrasings']}), "
          f"median {result['median_s'] * 1000:.1f} ms per phrasing (parse + reasoning)")
    for p in json_paths:
        write_json(p, result)
    return 0 if not result["misses"] else 1


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add ``bench commands``."""
    b = bench_sub.add_parser("commands", parents=[common], help="the command corpus: accuracy of everyday phrasings")
    b.add_argument("--corpus", default=str(CORPUS), metavar="FILE", help="corpus file (default: the shipped corpus)")
    b.add_argument("--json", metavar="PATH")
    add_executor_args(b, jobs=1)
    b.set_defaults(handler=_cmd_bench_commands)
