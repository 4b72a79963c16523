"""Fast Downward's lama-first as the peer planner of ``stamp bench planning``.

PATH is either a build's driver (``fast-downward.py``: it is given ``--alias lama-first`` and
translates by itself) or its ``downward`` search binary (the PDDL is translated first with the
``fast-downward-translate`` package).  The option syntax of the search binary changed across
releases; the spelling of lama-first this build accepts is found by asking the binary which
features it registers (``downward --help NAME ...`` exits 0 only when it knows every NAME).

A run that does not end in a plan is reported as failed or timed out, with the reason, never as
a time.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from stamp.reasoner.errors import StampError

# Spellings of lama-first, newest first, each with the features the search binary must register.
# (The let-expressions replaced --evaluator; landmark_sum replaced lmcount; eval_modify_costs
# replaced the transform=adapt_costs(one) option.)
_LAMA = "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false)"
SPELLINGS: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...] = (
    (("landmark_sum", "eval_modify_costs", "lm_reasonable_orders_hps", "lm_rhw", "ff", "lazy_greedy"),
     ("--search",
      "let(hlm,eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),pref=false),cost_type=one),"
      f"let(hff,eval_modify_costs(ff(),cost_type=one),{_LAMA}))")),
    (("landmark_sum", "adapt_costs", "lm_reasonable_orders_hps", "lm_rhw", "ff", "lazy_greedy"),
     ("--search",
      "let(hlm,landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),transform=adapt_costs(one),pref=false),"
      f"let(hff,ff(transform=adapt_costs(one)),{_LAMA}))")),
    (("lmcount", "adapt_costs", "lm_reasonable_orders_hps", "lm_rhw", "ff", "lazy_greedy"),
     ("--evaluator", "hlm=lmcount(lm_factory=lm_reasonable_orders_hps(lm_rhw()),transform=adapt_costs(one),pref=false)",
      "--evaluator", "hff=ff(transform=adapt_costs(one))", "--search", _LAMA)),
    (("lmcount", "adapt_costs", "lm_rhw", "ff", "lazy_greedy"),
     ("--evaluator", "hlm=lmcount(lm_rhw(reasonable_orders=true),transform=adapt_costs(one),pref=false)",
      "--evaluator", "hff=ff(transform=adapt_costs(one))", "--search", _LAMA)),
)

# Fast Downward's exit codes (driver/returncodes.py) that say why no plan came.
EXIT_CODES = {
    10: "translate: unsolvable", 11: "search: unsolvable", 12: "search: unsolved (incomplete)",
    20: "translate: out of memory", 21: "translate: out of time", 22: "search: out of memory",
    23: "search: out of time", 24: "search: out of memory and time", 30: "translate: critical error",
    31: "translate: input error", 32: "search: critical error", 33: "search: input error (usage)",
    34: "search: unsupported", 35: "driver: critical error", 36: "driver: input error", 37: "driver: unsupported",
}
_PLAN_FOUND = (0, 1, 2, 3)  # success, or a plan found before memory/time ran out


class FastDownwardError(StampError):
    """PATH is no Fast Downward this bench can drive."""


@dataclass(frozen=True)
class Outcome:
    """One external run: ``status`` is ``solved``, ``failed`` or ``timeout``; ``seconds`` and
    ``length`` are set only when solved; ``error`` says why not otherwise."""

    status: str
    seconds: float | None = None
    length: int | None = None
    error: str = ""


def is_driver(path: str) -> bool:
    """The driver is ``fast-downward.py`` (or any other Python script but one named
    ``downward``, the search binary's name)."""
    p = Path(path)
    if not p.is_file() or p.stem == "downward":
        return False
    if p.suffix == ".py" or p.name.startswith("fast-downward"):
        return True
    with p.open("rb") as f:
        first = f.readline(256)
    return first.startswith(b"#!") and b"python" in first


def _check_path(path: str) -> None:
    p = Path(path)
    if not p.is_file():
        raise FastDownwardError(f"--fast-downward {path}: no such file (give the build's fast-downward.py or its downward binary)")
    if not is_driver(path) and not os.access(p, os.X_OK):
        raise FastDownwardError(f"--fast-downward {path}: not executable")


def _run(cmd: Sequence[str], timeout: float, **kw: object) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` in its own process group; on timeout kill the whole group (the driver's
    children too) and raise ``subprocess.TimeoutExpired``."""
    proc = subprocess.Popen(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, **kw)  # type: ignore[call-overload]
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise
    return subprocess.CompletedProcess(list(cmd), proc.returncode, out, err)


def search_options(binary: str, timeout: float = 30.0) -> list[str]:
    """The lama-first options the search binary ``binary`` accepts (first spelling whose
    features it registers)."""
    _check_path(binary)
    for features, options in SPELLINGS:
        try:
            r = _run([binary, "--help", *features], timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise FastDownwardError(f"{binary} --help took over {timeout:.0f} s") from None
        if r.returncode == 0:
            return list(options)
    raise FastDownwardError(
        f"{binary} registers none of the known spellings of lama-first (tried features: "
        + "; ".join(" ".join(f) for f, _ in SPELLINGS) + "); pass the build's fast-downward.py driver instead")


def _why(r: subprocess.CompletedProcess[str]) -> str:
    code = EXIT_CODES.get(r.returncode, "signal" if r.returncode < 0 else "error")
    lines = [ln.strip() for ln in (r.stderr + "\n" + r.stdout).splitlines() if ln.strip()]
    hint = next((ln for ln in lines if "error" in ln.lower() or "could not" in ln.lower()), lines[-1] if lines else "")
    return f"exit {r.returncode} ({code}){': ' + hint[:200] if hint else ''}"


def _plan_length(plan_file: Path) -> int:
    return sum(1 for line in plan_file.read_text().splitlines() if line.startswith("("))


def _outcome(r: subprocess.CompletedProcess[str], plan_file: Path, secs: float) -> Outcome:
    if r.returncode not in _PLAN_FOUND:
        return Outcome("failed", error=_why(r))
    if not plan_file.is_file():
        return Outcome("failed", error=f"exit {r.returncode} but no plan file")
    return Outcome("solved", secs, _plan_length(plan_file))


def solve_sas(binary: str, sas: Path, out: Path, timeout: float, options: Sequence[str]) -> Outcome:
    """Run the search binary with ``options`` on the translated task ``sas`` in folder ``out``."""
    plan_file = out / "sas_plan"
    plan_file.unlink(missing_ok=True)
    t0 = time.perf_counter()
    try:
        with sas.open() as stdin:
            r = _run([binary, *options], timeout, cwd=out, stdin=stdin)
    except subprocess.TimeoutExpired:
        return Outcome("timeout", error=f"no plan within {timeout:g} s")
    return _outcome(r, plan_file, time.perf_counter() - t0)


def solve(fd: str, domain: Path, problem: Path, out: Path, timeout: float, options: Sequence[str] | None = None) -> Outcome:
    """Run lama-first on ``domain``/``problem`` in folder ``out``; seconds count translate + search.

    :param options: the search binary's options (``search_options``), found here when not given;
        unused for a driver
    """
    _check_path(fd)
    t0 = time.perf_counter()
    if not is_driver(fd):
        opts = list(options) if options is not None else search_options(fd)
        sas = out / "output.sas"
        sas.unlink(missing_ok=True)
        try:
            r = _run([sys.executable, "-m", "fast_downward.translate", str(domain), str(problem), "--sas-file", str(sas)],
                     timeout, cwd=out, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return Outcome("timeout", error=f"no plan within {timeout:g} s (still translating)")
        if r.returncode != 0:
            return Outcome("failed", error="translate " + _why(r))
        got = solve_sas(fd, sas, out, max(0.1, timeout - (time.perf_counter() - t0)), opts)
        return got if got.seconds is None else dataclasses.replace(got, seconds=time.perf_counter() - t0)
    plan_file = out / "sas_plan"
    plan_file.unlink(missing_ok=True)
    cmd = [sys.executable, fd] if Path(fd).suffix == ".py" or not os.access(fd, os.X_OK) else [fd]
    try:
        r = _run([*cmd, "--alias", "lama-first", "--plan-file", str(plan_file), str(domain), str(problem)],
                 timeout, cwd=out, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return Outcome("timeout", error=f"no plan within {timeout:g} s")
    return _outcome(r, plan_file, time.perf_counter() - t0)
