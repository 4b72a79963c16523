"""Where a bench's trials run: local processes (the default) or a Ray cluster (``stamp.planner.app.bench_ray``).

A bench describes its trials as :class:`Trial` values (a key that names the trial in the JSON,
keyword arguments for the trial function) and hands them with the function to an executor's
``map_trials``, which yields a :class:`TrialResult` per trial as it finishes, in any order.  A
trial that raises is a result with an ``error`` (its exception, said in one line), never an
exception of the bench.  Files and folders a trial reads (the kb, the rules, a scenario file) are
given as :class:`Shipped` paths: run locally they are the paths themselves; on Ray their content
travels with the task, so a worker on another machine reads the same files.
"""

from __future__ import annotations

import argparse
import multiprocessing
import traceback
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Protocol, Sequence


EXECUTORS = ("local", "ray")


@dataclass(frozen=True)
class Shipped:
    """A file or folder a trial reads; its content is sent with the trial where the trial runs remotely."""

    path: str


@dataclass(frozen=True)
class Trial:
    """One trial: ``key`` names it in the JSON (and for ``--resume``), ``kwargs`` go to the trial function."""

    key: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TrialResult:
    trial: Trial
    value: Any = None
    error: str | None = None  # the exception the trial raised, in one line; None when it returned


class Executor(Protocol):
    name: str

    def describe(self) -> dict[str, Any]: ...

    def map_trials(self, fn: Callable[..., Any], trials: Sequence[Trial]) -> Iterator[TrialResult]: ...

    def close(self) -> None: ...


def error_text(exc: BaseException) -> str:
    """``"ValueError: math domain error (at planner/x.py:12)"``: the exception and where it was raised."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {Path(frames[-1].filename).name}:{frames[-1].lineno})" if frames else ""
    return f"{type(exc).__name__}: {exc}{where}"


def call_trial(fn: Callable[..., Any], kwargs: Mapping[str, Any]) -> tuple[Any, str | None]:
    """Run one trial where it is executed: ``(value, None)``, or ``(None, reason)`` when it raised."""
    try:
        return fn(**kwargs), None
    except Exception as exc:  # a crashing trial is a failed trial; the bench goes on
        return None, error_text(exc)


def local_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The trial's arguments with each Shipped replaced by its path (the files are right here)."""
    return {k: v.path if isinstance(v, Shipped) else v for k, v in kwargs.items()}


class LocalExecutor:
    """``--jobs N`` processes on this machine (concurrent.futures)."""

    name = "local"

    def __init__(self, jobs: int) -> None:
        self.jobs = jobs
        # spawned, not forked: a worker shares nothing native with this process (a clingo session the task
        # planner keeps, a PyBullet client), whose collection in a forked child may crash it
        self._pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
        self._unfinished = False

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "jobs": self.jobs}

    def map_trials(self, fn: Callable[..., Any], trials: Sequence[Trial]) -> Iterator[TrialResult]:
        pending: dict[Future, Trial] = {self._pool.submit(call_trial, fn, local_kwargs(t.kwargs)): t for t in trials}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    trial = pending.pop(fut)
                    try:
                        value, error = fut.result()
                    except Exception as exc:  # the worker process died (a crash in a native library)
                        value, error = None, f"the worker process failed: {error_text(exc)}"
                    yield TrialResult(trial, value, error)
        finally:
            self._unfinished = bool(pending)
            for fut in pending:
                fut.cancel()

    def close(self) -> None:
        """Shut the pool; after an interrupted map the running trials are stopped, not waited for."""
        if self._unfinished:
            terminate = getattr(self._pool, "terminate_workers", None)  # Python 3.14
            if terminate is not None:
                terminate()
            else:  # earlier Pythons: a worker inside a native call (OMPL, clingo) would finish its trial first
                for proc in list(getattr(self._pool, "_processes", {}).values()):
                    proc.terminate()
        self._pool.shutdown(wait=False, cancel_futures=True)


def add_executor_args(p: argparse.ArgumentParser, jobs: int) -> None:
    """``--jobs``, ``--executor``, ``--address`` and ``--resume`` of a bench."""
    p.add_argument("--jobs", type=int, default=jobs,
                   help=f"local worker processes (default {jobs}); with --executor ray and no --address, the CPUs of the local Ray")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="where the trials run: local processes (default) or Ray (pip install 'social-tamp[ray]')")
    p.add_argument("--address", metavar="ADDR", help="the Ray cluster's head, e.g. 10.0.0.5:6379 (default: a Ray started here)")
    p.add_argument("--resume", metavar="FILE", help="continue the bench of this partial JSON: its finished trials are kept, not re-run")
