"""``stamp bench planning``: task planning per case (median of N) and scaling against pyperplan.

Per case: the knowledge manager's states and goal for each case file (inferred once), planned N
times.  Scaling: generated kitchens (10/50/100/200 objects, obstacle chains of depth 0..5),
stamp and pyperplan (its ground STRIPS export, greedy best-first with h_FF, in a subprocess with
a timeout) side by side in the same run.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import multiprocessing as mp
import queue
import platform
import statistics
import time
import tempfile
import tomllib
from pathlib import Path
from typing import Any, Sequence

from stamp.planner import fast_downward as fdw, pddl
from stamp.planner.app.kitchen_gen import kitchen
from stamp.planner.task import plan

SIZES = (10, 50, 100, 200)
DEPTHS = (0, 1, 2, 3, 4, 5)


def _external(domain: str, problem: str, q: Any) -> None:
    t0 = time.perf_counter()
    sol = pddl.solve_with_pyperplan(Path(domain), Path(problem), "gbf")
    q.put((time.perf_counter() - t0, None if sol is None else len(pddl.library_steps(sol))))


def external_plan(init: list[str], goal: list[str], facts: list[str], out: Path, timeout: float) -> tuple[float | None, int | None]:
    """Seconds and plan length of pyperplan on the exported files (export time included)."""
    t0 = time.perf_counter()
    d, p = pddl.write(out, init, goal, facts)
    export_s = time.perf_counter() - t0
    q: Any = mp.Queue()
    proc = mp.Process(target=_external, args=(str(d), str(p), q))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return None, None
    if proc.exitcode != 0:  # pyperplan missing or crashed: no figure (a wait on its queue would hang)
        return None, None
    try:
        secs, length = q.get(timeout=5.0)
    except queue.Empty:
        return None, None
    return export_s + secs, length


def fast_downward_plan(
    fd: str, init: list[str], goal: list[str], facts: list[str], out: Path, timeout: float,
    options: Sequence[str] | None = None,
) -> fdw.Outcome:
    """Fast Downward lama-first on the lifted ADL export; seconds count export + translate + search
    (the paper's pipeline), and only a run that ends in a plan has them.

    :param fd: a Fast Downward build's driver (``fast-downward.py``) or its ``downward`` search
        binary (then the translator is the ``fast-downward-translate`` package)
    :param options: the search binary's lama-first options (``fdw.search_options``)
    """
    from stamp.planner.pddl_lifted import write_lifted

    t0 = time.perf_counter()
    d, p = write_lifted(out, init, goal, facts)
    export_s = time.perf_counter() - t0
    r = fdw.solve(fd, d, p, out, max(0.1, timeout - export_s), options)
    return r if r.seconds is None else dataclasses.replace(r, seconds=r.seconds + export_s)


def per_case(trials: int, rules: str | None) -> list[dict[str, Any]]:
    from stamp.planner.app.data import fixture_percepts, scenarios_dir
    from stamp.planner.symbolic import planning_inputs
    from stamp.reasoner.knowledge import KnowledgeManager

    km = KnowledgeManager(None, rules)
    rows = []
    for f in sorted(scenarios_dir().glob("case*.toml")):
        case = tomllib.loads(f.read_text())
        inf = km.infer(case["command"], case["scene"], fixture_percepts(case["scene"]), case.get("context", []))
        init, goal, facts = planning_inputs(inf)
        times, length, status = [], 0, ""
        for _ in range(trials):
            r = plan(init, goal, facts, rules)
            times.append(r.stats["total_s"])
            length, status = (len(r.plan) if r.plan else 0), r.status.value
        rows.append({"case": case.get("case"), "trials": trials, "median_s": statistics.median(times),
                     "plan_length": length, "status": status})
        print(f"case {case.get('case')}: {status:<24} length {length:2}  median {statistics.median(times) * 1000:7.1f} ms")
    return rows


def scaling(
    trials: int, rules: str | None, timeout: float, sizes: Sequence[int] = SIZES, depths: Sequence[int] = DEPTHS,
    fast_downward_path: str | None = None,
) -> list[dict[str, Any]]:
    rows = []
    fd_options = None
    if fast_downward_path and not fdw.is_driver(fast_downward_path):
        fd_options = fdw.search_options(fast_downward_path)
        print(f"fast downward: {fast_downward_path} (search binary) takes lama-first as {' '.join(fd_options)}")
    out = Path(tempfile.mkdtemp(prefix="stamp_bench_pddl_"))
    have_pyperplan = importlib.util.find_spec("pyperplan") is not None
    if not have_pyperplan:
        print("pyperplan is not installed (pip install pyperplan, or the project's [test] extra): no pyperplan figures")
    for n in sizes:
        for d in depths:
            p = kitchen(n, d, seed=0)
            times, length = [], None
            for _ in range(trials):
                r = plan(list(p.init), list(p.goal), list(p.facts), rules)
                times.append(r.stats["total_s"])
                length = len(r.plan) if r.plan else None
            ext_s, ext_len = external_plan(list(p.init), list(p.goal), list(p.facts), out, timeout) if have_pyperplan else (None, None)
            row = {"objects": n, "depth": d, "stamp_s": statistics.median(times), "external_s": ext_s,
                   "stamp_len": length, "external_len": ext_len,
                   "ratio": (statistics.median(times) / ext_s) if ext_s else None}
            line = ""
            if fast_downward_path:
                fd = fast_downward_plan(fast_downward_path, list(p.init), list(p.goal), list(p.facts), out, timeout, fd_options)
                row.update({"fd_s": fd.seconds, "fd_len": fd.length, "fd_status": fd.status, "fd_error": fd.error,
                            "stamp_ahead": length is not None and (fd.status != "solved" or row["stamp_s"] < fd.seconds)})
                line = (f"   fast downward {fd.seconds:7.3f} s (len {fd.length})" if fd.status == "solved"
                        else f"   fast downward {fd.status.upper()}: {fd.error}")
            rows.append(row)
            ext = f"{ext_s:7.3f} s" if ext_s is not None else "timeout" if have_pyperplan else "not run"
            print(f"{n:4} objects depth {d}: stamp {row['stamp_s']:7.3f} s (len {length})   pyperplan {ext} (len {ext_len}){line}")
    return rows


def fd_summary(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Print whether stamp is ahead of Fast Downward at every size and depth; return the rows
    where it is not (empty when it is ahead everywhere)."""
    behind = [{"objects": r["objects"], "depth": r["depth"], "stamp_s": r["stamp_s"], "fd_s": r["fd_s"]}
              for r in rows if not r["stamp_ahead"]]
    failed = [r for r in rows if r["fd_status"] != "solved"]
    if failed:
        print(f"fast downward found no plan in {len(failed)} of {len(rows)} problems "
              f"(first: {failed[0]['objects']} objects depth {failed[0]['depth']}: {failed[0]['fd_error']})")
    if behind:
        print("stamp behind fast downward at " + ", ".join(f"{b['objects']} objects depth {b['depth']}" for b in behind))
    else:
        print(f"stamp ahead of fast downward at every size ({len(rows) - len(failed)} problems solved by both)")
    return behind


def run_bench(
    trials: int = 50, json_path: str | None = None, rules: str | None = None, timeout: float = 10.0,
    sizes: Sequence[int] = SIZES, depths: Sequence[int] = DEPTHS, fast_downward: str | None = None,
) -> dict[str, Any]:
    """Run both parts, print the figures, write the JSON of DESIGN.md.

    :param trials: runs per case (the scaling rows take the median of 3)
    :param timeout: seconds the external planner may take per problem
    :param fast_downward: a Fast Downward build's driver (``fast-downward.py``) or its ``downward``
        search binary: also run it (lama-first on the lifted ADL export; satisficing, so its plans
        may be longer); a bad PATH is refused before anything runs
    """
    if fast_downward and not fdw.is_driver(fast_downward):
        fdw.search_options(fast_downward)
    result: dict[str, Any] = {
        "kind": "planning",
        "machine": {"python": platform.python_version(), "platform": platform.platform(), "cpus": mp.cpu_count()},
        "external": "pyperplan (gbf, hff) on the ground STRIPS export"
        + ("; fast downward lama-first (satisficing) on the lifted ADL export (fd_s, fd_len)" if fast_downward else ""),
        "per_case": per_case(trials, rules),
        "scaling": scaling(3, rules, timeout, sizes, depths, fast_downward),
    }
    if fast_downward:
        result["fd_behind_at"] = fd_summary(result["scaling"])
    if json_path:
        Path(json_path).parent.mkdir(parents=True, exist_ok=True)
        Path(json_path).write_text(json.dumps(result, indent=2))
    return result
