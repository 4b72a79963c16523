"""The Ray executor of the benches (``--executor ray [--address ADDR]``); the only module that imports ray.

Each trial is one Ray task of one CPU.  The files a trial reads (:class:`stamp.planner.app.bench_exec.Shipped`:
the kb and rules folders, a scenario or corpus file) are packed once per bench, put in Ray's object
store and unpacked by the worker into a folder named by their content hash, so a worker on another
machine runs the trial on the same files as this one.  Every node needs stamp installed (the same
version); nothing else is copied.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import socket
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from stamp.planner.app.bench_exec import Shipped, Trial, TrialResult, call_trial
from stamp.reasoner.errors import StampError

INSTALL_HINT = "pip install 'social-tamp[ray]'"
CONNECT_TIMEOUT_S = 5.0
WAIT_S = 0.5  # how often finished trials are collected


@dataclass(frozen=True)
class Bundle:
    """The content of a shipped file or folder: ``files`` maps paths relative to it to their bytes."""

    digest: str
    name: str
    files: Mapping[str, bytes]
    is_dir: bool


@dataclass(frozen=True)
class _Slot:
    """Stands in a task's kwargs for the index-th bundle argument (Ray resolves top-level arguments only)."""

    index: int


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise StampError(f"--executor ray needs Ray, which is not installed here: {INSTALL_HINT}") from None
    return ray


def pack(path: str) -> Bundle:
    """Read a file, or a folder's files (hidden ones and caches left out), into a Bundle."""
    p = Path(path)
    if p.is_file():
        files = {p.name: p.read_bytes()}
    elif p.is_dir():
        files = {}
        for f in sorted(p.rglob("*")):
            rel = f.relative_to(p)
            if f.is_file() and not any(part.startswith(".") or part == "__pycache__" for part in rel.parts):
                files[rel.as_posix()] = f.read_bytes()
    else:
        raise StampError(f"{path}: no such file or folder to send with the trials")
    h = hashlib.sha256()
    for rel, data in sorted(files.items()):
        h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
    return Bundle(h.hexdigest()[:20], p.name, files, p.is_dir())


def unpack(bundle: Bundle, base: Path | None = None) -> str:
    """The bundle's path on this machine, written once (atomically) under ``base``/<digest>/."""
    root = (base or Path(tempfile.gettempdir()) / "stamp-ray-bundles") / bundle.digest
    target = root / bundle.name
    if not root.exists():
        root.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{bundle.digest}-", dir=root.parent))
        inner = tmp / bundle.name
        for rel, data in bundle.files.items():
            dest = inner / rel if bundle.is_dir else inner
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(data)
        try:
            os.rename(tmp, root)
        except OSError:  # another worker unpacked it first
            shutil.rmtree(tmp, ignore_errors=True)
    return str(target)


def _run_task(fn: Callable[..., Any], kwargs: Mapping[str, Any], *bundles: Bundle) -> tuple[Any, str | None]:
    """What a Ray worker runs: unpack the shipped files, then the trial (its exception caught)."""
    paths = [unpack(b) for b in bundles]
    return call_trial(fn, {k: paths[v.index] if isinstance(v, _Slot) else v for k, v in kwargs.items()})


def check_address(address: str) -> None:
    """A clear error, fast, when nothing listens at HOST:PORT (ray.init would wait and then dump a traceback)."""
    if address == "auto":
        return
    host, _, port = address.split("://", 1)[-1].rpartition(":")
    if not host or not port.isdigit():
        raise StampError(f"--address {address!r}: expected HOST:PORT (a Ray head's GCS port, e.g. 10.0.0.5:6379), ray://HOST:PORT or auto")
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise StampError(f"--address {address}: no Ray cluster can be reached there ({exc.strerror or exc}); "
                         "start one with `ray start --head` or check the address") from None


class RayExecutor:
    """Trials as Ray tasks, on the cluster at ``address`` or on a Ray started here with ``cpus`` CPUs."""

    name = "ray"

    def __init__(self, address: str | None, cpus: int) -> None:
        self._ray = ray = _import_ray()
        self.address = address
        self._owned = False
        if address:
            check_address(address)
        if ray.is_initialized():  # a Ray the caller started (a test, a notebook): used as it is
            pass
        elif address:
            self._init(address=address)
        else:
            self._init(num_cpus=cpus)
        self._remote = ray.remote(num_cpus=1)(_run_task)

    def _init(self, **kw: Any) -> None:
        try:
            self._ray.init(logging_level=logging.WARNING, log_to_driver=False, include_dashboard=False, **kw)
        except (ConnectionError, RuntimeError, TimeoutError, ValueError) as exc:
            where = kw.get("address") or "a local Ray"
            raise StampError(f"--executor ray: could not start or join {where}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
        self._owned = True

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "address": self.address or "local", "cpus": self._ray.cluster_resources().get("CPU")}

    def _submit(self, fn: Callable[..., Any], trial: Trial, refs: dict[str, Any]) -> Any:
        kwargs: dict[str, Any] = {}
        bundles = []
        for k, v in trial.kwargs.items():
            if isinstance(v, Shipped):
                if v.path not in refs:  # each file or folder goes into the object store once
                    refs[v.path] = self._ray.put(pack(v.path))
                kwargs[k] = _Slot(len(bundles))
                bundles.append(refs[v.path])
            else:
                kwargs[k] = v
        return self._remote.remote(fn, kwargs, *bundles)

    def map_trials(self, fn: Callable[..., Any], trials: Sequence[Trial]) -> Iterator[TrialResult]:
        ray = self._ray
        shipped: dict[str, Any] = {}
        tasks = {self._submit(fn, t, shipped): t for t in trials}
        pending = list(tasks)
        try:
            while pending:  # whatever finished within WAIT_S, so that a wait costs O(pending) only that often
                done, pending = ray.wait(pending, num_returns=len(pending), timeout=WAIT_S)
                for ref in done:
                    try:
                        value, error = ray.get(ref)
                    except ray.exceptions.RayError as exc:  # the worker or its node died, the task was cancelled
                        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                        value, error = None, f"the Ray task failed: {type(exc).__name__}: {first}"
                    yield TrialResult(tasks[ref], value, error)
        finally:
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # already finished or gone: nothing left to stop
                    pass

    def close(self) -> None:
        if self._owned:
            self._ray.shutdown()
            self._owned = False
