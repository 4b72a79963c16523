"""The one loop of every trial bench: resume, run the trials on an executor, keep what finished.

A bench gives a :class:`BenchSpec` (its trials, the trial function, how a trial that raised is
recorded, how its JSON object is made from the per-trial records) and gets back the records in
trial order and its JSON object.  What this adds to every bench's JSON:

- ``trial_results``: one record per finished trial, ``{"trial": KEY, ...}`` (``error`` when it raised);
- ``settings``: what the outcomes depend on besides the trial keys (``--resume`` checks them);
- ``executor``: where the trials ran; ``resumed``: trials taken from the ``--resume`` file;
- ``complete``: false in a partial JSON (written every ``CHECKPOINT_S`` and on Ctrl-C).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from stamp.planner.app.bench_exec import Executor, LocalExecutor, Trial
from stamp.planner.app.bench_ray import RayExecutor
from stamp.reasoner.errors import StampError

CHECKPOINT_S = 30.0  # a partial JSON at most this often while a bench runs


@dataclass(frozen=True)
class BenchSpec:
    kind: str
    settings: dict[str, Any]
    trials: Sequence[Trial]
    fn: Callable[..., dict[str, Any]]
    failed: Callable[[Trial, str], dict[str, Any]]  # the record fields of a trial that raised (reason given)
    report: Callable[[list[dict[str, Any]]], dict[str, Any]]  # the bench's JSON object from records in trial order



def make_executor(args: argparse.Namespace) -> Executor:
    """The executor the command line asks for; Ray is imported only when it is asked for."""
    name = getattr(args, "executor", None) or "local"
    jobs = getattr(args, "jobs", 1)
    if jobs < 1:
        raise StampError("--jobs must be at least 1")
    if name == "ray":
        return RayExecutor(getattr(args, "address", None), jobs)
    if getattr(args, "address", None):
        raise StampError("--address is for --executor ray")
    return LocalExecutor(jobs)

def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically: an interrupted write never spoils the file a bench resumes from."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
    os.replace(tmp, p)


def _normal(data: Any) -> Any:
    return json.loads(json.dumps(data, default=str))


def load_resume(path: str, spec: BenchSpec) -> dict[str, dict[str, Any]]:
    """The finished trials of a partial JSON, by key; trials that raised are left out (they run again)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StampError(f"--resume {path}: no such file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise StampError(f"--resume {path}: not a bench JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("kind") != spec.kind:
        raise StampError(f"--resume {path}: a bench of kind {data.get('kind') if isinstance(data, dict) else '?'!r}, not {spec.kind!r}")
    if not isinstance(data.get("trial_results"), list):
        raise StampError(f"--resume {path}: no per-trial results in it (written by a stamp without --resume?)")
    ours, theirs = _normal(spec.settings), data.get("settings", {})
    differ = sorted(k for k in set(ours) | set(theirs) if ours.get(k) != theirs.get(k))
    if differ:
        raise StampError(f"--resume {path}: its trials ran with other settings ({', '.join(f'{k}={theirs.get(k)!r}, now {ours.get(k)!r}' for k in differ)})")
    keys = {t.key for t in spec.trials}
    return {r["trial"]: r for r in data["trial_results"]
            if isinstance(r, dict) and r.get("trial") in keys and not r.get("error")}


def _record(spec: BenchSpec, trial: Trial, value: Any, error: str | None) -> dict[str, Any]:
    if error is not None:
        return {"trial": trial.key, **spec.failed(trial, error), "error": error}
    return {"trial": trial.key, **value}


class _Progress:
    """tqdm's bar over all trials (resumed ones counted as done), or nothing when tqdm is missing."""

    def __init__(self, total: int, done: int) -> None:
        self.failed = 0
        try:
            from tqdm import tqdm
        except ImportError:
            self.bar = None
        else:
            self.bar = tqdm(total=total, initial=done, desc="trials", unit="trial", file=sys.stderr)

    def step(self, error: str | None, key: str) -> None:
        """One more trial finished; a failed one is counted on the bar and said with its reason."""
        if error is not None:
            self.failed += 1
            line = f"trial {key} failed: {error}"
            if self.bar is None:
                print(line, file=sys.stderr)
            else:
                self.bar.write(line, file=sys.stderr)
                self.bar.set_postfix(failed=self.failed)
        if self.bar is not None:
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_bench(args: argparse.Namespace, spec: BenchSpec, json_paths: Sequence[str | Path]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Run the bench's unfinished trials; ``(records in trial order, its JSON object)``.

    A partial JSON goes to ``json_paths`` every CHECKPOINT_S and when the bench is interrupted
    (the KeyboardInterrupt is raised again after it is written).
    """
    done = load_resume(args.resume, spec) if getattr(args, "resume", None) else {}
    resumed = len(done)
    todo = [t for t in spec.trials if t.key not in done]
    info: dict[str, Any] = {"executor": {"name": getattr(args, "executor", None) or "local"}, "resumed": resumed}

    def data(complete: bool) -> tuple[list[dict[str, Any]], dict[str, Any]]:
        records = [done[t.key] for t in spec.trials if t.key in done]
        return records, {**spec.report(records), "settings": spec.settings, **info, "complete": complete,
                         "trial_results": records}

    def save_partial() -> None:
        for p in json_paths:
            write_json(p, data(False)[1])

    if resumed:
        print(f"resuming from {args.resume}: {resumed} finished trial(s) kept, {len(todo)} to run", file=sys.stderr)
    if not todo:
        return data(True)
    executor = make_executor(args)
    bar = _Progress(len(spec.trials), resumed)
    last = time.monotonic()
    try:
        info["executor"] = executor.describe()
        for res in executor.map_trials(spec.fn, todo):
            done[res.trial.key] = _record(spec, res.trial, res.value, res.error)
            bar.step(res.error, res.trial.key)
            if time.monotonic() - last > CHECKPOINT_S:
                save_partial()
                last = time.monotonic()
    except KeyboardInterrupt:
        bar.close()
        save_partial()
        where = ", ".join(map(str, json_paths)) or "nowhere (no --json given)"
        print(f"interrupted: {len(done)} of {len(spec.trials)} trial(s) finished, kept in {where}; "
              f"continue with --resume", file=sys.stderr)
        raise
    finally:
        bar.close()
        executor.close()
    return data(True)
