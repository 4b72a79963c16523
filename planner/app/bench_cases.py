"""``stamp bench cases``: the paper's Table 2, ours beside the paper's.

Each trial runs one case end to end in its own PyBullet client (on a local process or a Ray
task, ``stamp.planner.app.bench_exec``) with seeded, randomized poses; the table gives success rates and mean/median module times, the targets of
issue 7 are checked and printed, and the result is saved as JSON, Markdown, CSV and a PNG chart.
"""

from __future__ import annotations

import argparse
import csv
import platform
import statistics
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from stamp.planner.app.bench_exec import Shipped, Trial
from stamp.planner.app.bench_run import BenchSpec, run_bench, write_json
from stamp.planner.app.data import scenarios_dir
from stamp.reasoner.errors import StampError

SCENARIOS = scenarios_dir()

# The paper's Table 2 (CoppeliaSim, 50 trials each): success, reasoning, task plan, motion plan,
# robot movement, total (seconds).
PAPER = {
    1: (1.00, 0.08, 0.32, 3.41, 34.42, 38.23),
    2: (1.00, 0.08, 0.43, 4.74, 31.38, 36.63),
    3: (0.86, 0.05, 0.28, 9.06, 57.45, 66.84),
    4: (1.00, 0.37, 0.25, 5.54, 32.60, 38.76),
    5: (0.92, 1.52, 0.47, 8.42, 24.19, 34.60),
    6: (0.98, 1.81, 0.31, 6.38, 13.78, 22.28),
    7: (0.98, 1.62, 0.49, 7.47, 245.12, 254.70),
    8: (0.92, 1.38, 0.51, 8.62, 320.89, 331.40),
}
MODULES = ("knowledge_reasoning", "task_planning", "motion_planning", "robot_movement", "total")
SUCCESS_TARGET = 0.98  # every case (issue 12: 49 of 50 trials)
PER_CALL_TARGETS = {"knowledge_reasoning": 0.005, "task_planning": 0.020}  # one call inside a run (issue 14)
RUN_TARGETS = {"motion_planning": 1.0}  # the sum over a run's calls
PER_CALL = ("knowledge_reasoning", "task_planning", "motion_planning")
TOGETHER_TARGET_S = 40.0  # issue 14 (60 s in issue 6): the eight cases together, headless, on this machine
POUR_TARGETS = {"pace": 5.0, "poured_fraction": 0.90, "spill_fraction": 0.10}  # a pour (issue 14): x real time, worst trial


def parse_cases(text: str) -> list[int]:
    """``"1-8"`` or ``"1,3,5"`` -> case numbers; a bad list is a StampError."""
    out: list[int] = []
    try:
        for part in text.split(","):
            if "-" in part:
                a, b = part.split("-", 1)
                out.extend(range(int(a), int(b) + 1))
            elif part.strip():
                out.append(int(part))
    except ValueError:
        raise StampError(f"--cases {text!r}: expected numbers like 1-8 or 1,3,5") from None
    bad = [c for c in out if c not in PAPER]
    if bad:
        raise StampError(f"--cases: no paper case {bad[0]} (cases are 1-8)")
    return out


def machine() -> dict[str, Any]:
    import os

    return {"platform": platform.platform(), "python": platform.python_version(), "cpus": os.cpu_count()}


def _trial(case: int, seed: int, scenario: str, randomize: float, kb: str | None, rules: str | None,
           spread: str = "default") -> dict[str, Any]:
    """One seeded run of a case's scenario file (a task's outcome, module times, calls and metrics)."""
    from stamp.planner.app.runtime import RunOptions, run_command
    from stamp.planner.app.scenario import load_scenario

    sc = load_scenario(scenario)
    opts = RunOptions(scene=sc.scene, context=sc.context, seed=seed, kb=kb, rules=rules, randomize=randomize, spread=spread)
    try:
        out = run_command(sc.command, opts)
    except StampError as exc:  # an error is a failed trial, recorded with its reason
        return {"case": case, "seed": seed, "success": False, "failure": str(exc), "timings": {}}
    return {"case": case, "seed": seed, "success": bool(out["success"]), "failure": out.get("failure"),
            "timings": out["timings"], "calls": out.get("calls", {}), "retries": out["retries"],
            "metrics": out.get("metrics", {})}


def _raised(trial: Trial, reason: str) -> dict[str, Any]:
    return {"case": trial.kwargs["case"], "seed": trial.kwargs["seed"], "success": False,
            "failure": f"the trial raised {reason}", "timings": {}}


def case_trials(args: argparse.Namespace, cases: Sequence[int]) -> list[Trial]:
    """Seeds 0..trials-1 of each case (seed-major), with the case's scenario file and the kb and rules folders to ship."""
    from stamp.planner.app.scenario import find_case
    from stamp.reasoner.paths import kb_dir, rules_dir

    kb, rules = Shipped(str(kb_dir(args.kb))), Shipped(str(rules_dir(args.rules)))
    files = {c: Shipped(str(find_case(SCENARIOS, c).path)) for c in cases}
    # seed by seed, so that an interrupted bench has figures for every case
    return [Trial(f"case{c}/seed{s}", {"case": c, "seed": s, "scenario": files[c], "randomize": args.randomize,
                                        "kb": kb, "rules": rules, "spread": args.spread})
            for s in range(args.trials) for c in cases]


def settings(args: argparse.Namespace) -> dict[str, Any]:
    """What a trial's outcome depends on besides its case and seed (``--resume`` checks these)."""
    return {"randomize": args.randomize, "spread": args.spread,
            "kb": str(Path(args.kb).resolve()) if args.kb else None,
            "rules": str(Path(args.rules).resolve()) if args.rules else None}


def _summary(case: int, trials: list[dict[str, Any]]) -> dict[str, Any]:
    row: dict[str, Any] = {"case": case, "trials": len(trials),
                           "success_rate": sum(t["success"] for t in trials) / max(len(trials), 1)}
    for m in MODULES:
        values = [t["timings"][m] for t in trials if m in t.get("timings", {})]
        row[f"{m}_s"] = statistics.median(values) if values else None
        row[f"{m}_mean_s"] = statistics.fmean(values) if values else None
    row["median_s"] = row["total_s"]
    for m in PER_CALL:  # one call's time (a run sums many: an inference before and after each action)
        values = [t["timings"][m] / t["calls"][m] for t in trials if t.get("calls", {}).get(m)]
        row[f"{m}_per_call_s"] = statistics.median(values) if values else None
        counts = [t["calls"][m] for t in trials if t.get("calls", {}).get(m)]
        row[f"{m}_calls"] = statistics.median(counts) if counts else None
    row["failures"] = sorted({t["failure"] for t in trials if not t["success"] and t.get("failure")})[:5]
    # how much faster than real time a run goes: the robot's simulated movement over the run's wall time
    paces = [t["timings"]["robot_movement"] / t["timings"]["total"] for t in trials if t.get("timings", {}).get("total")]
    row["pace"] = statistics.median(paces) if paces else None
    poured = [t["metrics"] for t in trials if t["success"] and "poured_fraction" in t.get("metrics", {})]
    row["pours"] = len(poured)  # a pour's quality, over the trials that poured: the worst one
    row["poured_fraction_min"] = min(m["poured_fraction"] for m in poured) if poured else None
    row["spill_fraction_max"] = max(m.get("spill_fraction", 0.0) for m in poured) if poured else None
    return row


def _fmt(v: float | None, unit_ms: bool = False) -> str:
    if v is None:
        return "-"
    return f"{v * 1000:.1f} ms" if unit_ms else f"{v:.2f} s"


def table_markdown(rows: Iterable[dict[str, Any]]) -> str:
    lines = ["| case | success (paper) | reasoning (paper) | task planning (paper) | motion planning (paper) | robot movement, sim (paper) | total (paper) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        p = PAPER[r["case"]]
        lines.append(
            f"| {r['case']} | {r['success_rate'] * 100:.0f}% ({p[0] * 100:.0f}%) | {_fmt(r['knowledge_reasoning_s'], True)} ({p[1]:.2f} s)"
            f" | {_fmt(r['task_planning_s'], True)} ({p[2]:.2f} s) | {_fmt(r['motion_planning_s'])} ({p[3]:.2f} s)"
            f" | {_fmt(r['robot_movement_s'])} ({p[4]:.2f} s) | {_fmt(r['total_s'])} ({p[5]:.2f} s) |"
        )
    return "\n".join(lines) + "\n\nMedians over the trials; the paper's figures (CoppeliaSim, means of 50 trials) in brackets.\n"


def per_call_markdown(rows: Iterable[dict[str, Any]]) -> str:
    """Each module's time per call (median over trials of a run's sum / its calls) and calls per run."""
    lines = ["| case | reasoning per call (calls) | task planning per call (calls) | motion planning per call (calls) | pace (x real time) |",
             "|---|---|---|---|---|"]
    for r in rows:
        cells = []
        for m in PER_CALL:
            v, n = r.get(f"{m}_per_call_s"), r.get(f"{m}_calls")
            cells.append("-" if v is None else f"{v * 1000:.1f} ms ({n:g})")
        cells.append("-" if r.get("pace") is None else f"{r['pace']:.1f}x")
        lines.append(f"| {r['case']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def target_lines(rows: Iterable[dict[str, Any]]) -> list[str]:
    out = []
    for r in rows:
        misses = []
        if r["success_rate"] < SUCCESS_TARGET:
            misses.append(f"success {r['success_rate'] * 100:.0f}% < {SUCCESS_TARGET * 100:g}%")
        for m, bound in PER_CALL_TARGETS.items():
            v = r.get(f"{m}_per_call_s")
            if v is None or v > bound:
                misses.append(f"{m} {_fmt(v, True)} per call > {bound * 1000:g} ms")
        for m, bound in RUN_TARGETS.items():
            v = r.get(f"{m}_s")
            if v is None or v > bound:
                misses.append(f"{m} {_fmt(v)} > {bound:g} s")
        if r.get("pours"):
            pace, poured, spill = r.get("pace"), r["poured_fraction_min"], r["spill_fraction_max"]
            if pace is None or pace < POUR_TARGETS["pace"]:
                misses.append(f"a pour at {pace or 0:.1f}x real time < {POUR_TARGETS['pace']:g}x")
            if poured < POUR_TARGETS["poured_fraction"]:
                misses.append(f"a pour {poured:.0%} poured < {POUR_TARGETS['poured_fraction']:.0%}")
            if spill > POUR_TARGETS["spill_fraction"]:
                misses.append(f"a pour {spill:.0%} spilled > {POUR_TARGETS['spill_fraction']:.0%}")
        mv = r.get("robot_movement_s")
        if mv is None or mv > PAPER[r["case"]][4]:
            misses.append(f"robot movement {_fmt(mv)} > paper {PAPER[r['case']][4]} s")
        out.append(f"case {r['case']}: " + ("all targets met" if not misses else "MISSES " + "; ".join(misses)))
    return out


def save_chart(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mods = ("knowledge_reasoning", "task_planning", "motion_planning", "robot_movement")
    fig, axes = plt.subplots(1, len(mods), figsize=(16, 4), sharey=False)
    cases = [r["case"] for r in rows]
    for ax, (k, m) in zip(axes, enumerate(mods)):
        ours = [max(r.get(f"{m}_s") or 1e-5, 1e-5) for r in rows]
        paper = [PAPER[c][k + 1] for c in cases]
        xs = range(len(cases))
        ax.bar([x - 0.2 for x in xs], ours, width=0.4, label="stamp (median)")
        ax.bar([x + 0.2 for x in xs], paper, width=0.4, label="paper (mean)")
        ax.set_yscale("log")
        ax.set_xticks(list(xs), [str(c) for c in cases])
        ax.set_xlabel("case")
        ax.set_title(m.replace("_", " ") + (" (sim s)" if m == "robot_movement" else " (s)"))
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _report(args: argparse.Namespace, cases: Sequence[int], t0: float) -> Callable[[list[dict[str, Any]]], dict[str, Any]]:
    """The bench's JSON object from the finished trials (a case with none yet has no row)."""
    from stamp.sim.types import SPREADS

    def report(records: list[dict[str, Any]]) -> dict[str, Any]:
        rows = [_summary(c, [r for r in records if r["case"] == c]) for c in cases if any(r["case"] == c for r in records)]
        together = sum(r["total_s"] for r in rows if r["total_s"] is not None)
        return {"kind": "cases", "machine": machine(), "trials": args.trials, "jobs": args.jobs, "randomize": args.randomize,
                "spread": {"name": args.spread, **vars(SPREADS[args.spread])} if args.spread in SPREADS else args.spread,
                "wall_s": time.perf_counter() - t0, "per_case": rows, "cases_together_s": together,
                "targets": target_lines(rows),
                "paper": {str(c): dict(zip(("success_rate",) + tuple(f"{m}_s" for m in MODULES), PAPER[c])) for c in cases}}

    return report


def _write_outputs(out: Path, rows: list[dict[str, Any]], md: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "table2.md").write_text(md)
    with (out / "table2.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "trials", "success_rate"] + [f"{m}_s" for m in MODULES] + [f"paper_{m}" for m in ("success",) + MODULES])
        for r in rows:
            w.writerow([r["case"], r["trials"], r["success_rate"]] + [r[f"{m}_s"] for m in MODULES] + list(PAPER[r["case"]]))
    save_chart(rows, out / "table2.png")


def bench_cases(args: argparse.Namespace) -> int:
    from stamp.sim.types import SPREADS

    cases = parse_cases(args.cases)
    if args.trials < 1 or args.jobs < 1:
        raise StampError("--trials and --jobs must be at least 1")
    if args.spread not in SPREADS:
        raise StampError(f"--spread {args.spread!r}: the spreads are {', '.join(SPREADS)}")
    out = Path(args.out)
    json_paths = [out / "table2.json"] + [Path(p) for p in (args.json or args.resume,) if p]
    t0 = time.perf_counter()
    spec = BenchSpec("cases", settings(args), case_trials(args, cases), _trial, _raised, _report(args, cases, t0))
    _, data = run_bench(args, spec, json_paths)
    rows = data["per_case"]
    md = table_markdown(rows) + "\n" + per_call_markdown(rows)
    print(md)
    for line in data["targets"]:
        print(line)
    print(f"the {len(rows)} case(s) one after the other (sum of the median totals): {data['cases_together_s']:.1f} s"
          f"{f' (target for the eight: {TOGETHER_TARGET_S:g} s)' if len(rows) == 8 else ''}")
    ran = len(spec.trials) - data["resumed"]
    print(f"wall time {data['wall_s']:.1f} s for {ran} trial(s) on {data['executor']['name']} with {args.jobs} job(s)"
          + (f" ({data['resumed']} resumed)" if data["resumed"] else ""))
    _write_outputs(out, rows, md)
    for p in json_paths:
        write_json(p, data)
    print(f"wrote {out}/table2.md, table2.csv, table2.png, table2.json")
    return 0
