"""The only clingo importer of stamp: a :class:`Session` wraps one ``clingo.Control``.

A session loads rule files with ``Control.load`` (so every message carries ``file:line:col``),
takes facts as strings or symbols, grounds named program parts, and solves with assumptions and
externals.  Solving returns a :class:`SolveResult` value ("unsat" is a result, as the task planner
needs it); :meth:`Session.solve_or_raise` turns unsat into a :class:`RuleError` that names the
files, as inference needs it.  Grounding and solving seconds are recorded per call.

Typical use::

    s = Session([Path("rules/states.lp")], args=["--warn=none"])
    s.add_facts(["gripper(left_hand,80)"])
    s.ground()                       # the "base" part
    result = s.solve_or_raise()      # SolveResult(status="sat", symbols=(...), ...)
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence, TypeVar

import clingo
from clingo import ast

from stamp.reasoner.errors import FactError, RuleError, SourceLocation

T = TypeVar("T")
FactLike = str | clingo.Symbol

# "rules/bad.lp:4:1-2: error: syntax error, ..." or "<block>:1:3-4:5: info: ..." (end line optional)
_MESSAGE = re.compile(
    r"^(?P<file>.*?):(?P<line>\d+):(?P<col>\d+)(?:-(?:\d+:)?\d+)?:\s*(?P<level>[a-z]+):\s*(?P<text>.*)$",
    re.DOTALL,
)


@dataclass(frozen=True)
class SolverMessage:
    """One message clingo logged: where (if known), how bad, and what."""

    code: str  # clingo.MessageCode name, e.g. "RuntimeError", "AtomUndefined"
    level: str  # "error", "warning" or "info" (clingo's own word)
    text: str
    location: SourceLocation | None = None

    @staticmethod
    def parse(code: clingo.MessageCode | str, text: str) -> "SolverMessage":
        """Split clingo's ``file:line:col-col: level: text`` into its parts.

        :param code: the message code clingo passed to the logger (or its name)
        :param text: the message text as clingo formats it
        """
        name = code if isinstance(code, str) else code.name
        m = _MESSAGE.match(text.strip())
        if not m:
            level = "error" if name == "RuntimeError" else "info"
            return SolverMessage(name, level, text.strip())
        loc = SourceLocation(m["file"], int(m["line"]), int(m["col"]))
        return SolverMessage(name, m["level"], m["text"].strip(), loc)

    def __str__(self) -> str:
        where = f"{self.location}: " if self.location else ""
        return f"{where}{self.level}: {self.text}"


@dataclass(frozen=True)
class SolveResult:
    """The outcome of one solve call (a value, also when unsatisfiable)."""

    status: str  # "sat", "unsat" or "unknown" (interrupted / limits)
    symbols: tuple[clingo.Symbol, ...] = ()  # shown atoms of the last model found
    cost: tuple[int, ...] = ()  # optimisation cost of that model (empty if none)
    models: int = 0  # how many models the search reported
    solve_s: float = 0.0
    stats: dict[str, float] = field(default_factory=dict)  # clingo's summary times (Session.solve(times=True))

    @property
    def satisfiable(self) -> bool:
        return self.status == "sat"

    def atoms(self) -> list[str]:
        """The shown atoms in clingo's text form, sorted."""
        return sorted(str(s) for s in self.symbols)


def parse_fact(text: str) -> clingo.Symbol:
    """Parse one ground atom (``"pose(obj_cup,1,2,3,0,0,0)"``, a trailing dot allowed).

    :raises FactError: with the text and clingo's reason when it is not a ground term.
    """
    t = text.strip()
    if t.endswith("."):
        t = t[:-1].rstrip()
    if not t:
        raise FactError("empty fact")
    try:
        sym = clingo.parse_term(t)
    except (RuntimeError, ValueError) as exc:
        raise FactError(f"not a ground atom: {text!r} ({str(exc).strip() or 'parse error'})") from exc
    if sym.type is not clingo.SymbolType.Function or sym.name == "":
        raise FactError(f"not an atom (a name with optional arguments): {text!r}")
    return sym


def _to_symbol(value: Any) -> clingo.Symbol:
    if isinstance(value, clingo.Symbol):
        return value
    if isinstance(value, bool):
        raise TypeError("booleans are not program arguments")
    if isinstance(value, int):
        return clingo.Number(value)
    if isinstance(value, str):
        return parse_fact(value) if value[:1].isalpha() else clingo.parse_term(value)
    raise TypeError(f"cannot pass {value!r} to clingo")


class Session:
    """One clingo Control with good errors and timings.

    :param files: rule files, loaded in order with ``Control.load``
    :param args: clingo command-line arguments (e.g. ``["--warn=none"]``, ``["0"]`` for all models)
    """

    def __init__(self, files: Sequence[Path | str] = (), args: Sequence[str] = ()) -> None:
        self.files = [Path(f) for f in files]
        self.messages: list[SolverMessage] = []
        self.timings: dict[str, float] = {"load_s": 0.0, "ground_s": 0.0, "solve_s": 0.0}
        self.calls: list[tuple[str, float]] = []  # (what, seconds) of every ground/solve call
        self._ctl = clingo.Control(list(args), logger=self._log, message_limit=100)
        t0 = time.perf_counter()
        for path in self.files:
            if not path.is_file():
                raise RuleError(f"{path}: rule file not found")
            self._call(self._ctl.load, str(path))
        self.timings["load_s"] = time.perf_counter() - t0

    # -- messages -------------------------------------------------------------------------
    def _log(self, code: clingo.MessageCode, text: str) -> None:
        self.messages.append(SolverMessage.parse(code, text))

    @property
    def errors(self) -> list[SolverMessage]:
        return [m for m in self.messages if m.level == "error"]

    @property
    def warnings(self) -> list[SolverMessage]:
        """Warnings and infos with a location (``AtomUndefined`` catches predicate typos)."""
        return [m for m in self.messages if m.level != "error" and m.location is not None]

    def _call(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        before = len(self.messages)
        try:
            return fn(*args, **kwargs)
        except RuntimeError as exc:  # "parsing failed", "grounding stopped because of errors"
            new = [m for m in self.messages[before:] if m.level == "error"] or self.messages[before:]
            text = "\n".join(str(m) for m in new) or str(exc)
            raise RuleError(text, new) from exc

    # -- building the program ---------------------------------------------------------------
    def load(self, path: Path | str) -> None:
        """Load one more rule file."""
        p = Path(path)
        if not p.is_file():
            raise RuleError(f"{p}: rule file not found")
        self.files.append(p)
        self._call(self._ctl.load, str(p))

    def add(self, program: str, part: str = "base", params: Sequence[str] = ()) -> None:
        """Add program text to a part (messages then say ``<block>:line:col``)."""
        self._call(self._ctl.add, part, list(params), program)

    def add_statements(self, statements: Sequence[ast.AST], files: Sequence[Path | str] = ()) -> None:
        """Add pre-parsed statements (:func:`parse_files`): no parsing per session, locations kept.

        :param files: the files the statements came from (named in errors)
        """
        self.files.extend(Path(f) for f in files)
        t0 = time.perf_counter()

        def build() -> None:
            with ast.ProgramBuilder(self._ctl) as b:
                for st in statements:
                    b.add(st)

        self._call(build)
        self.timings["load_s"] += time.perf_counter() - t0

    def add_facts(self, facts: Iterable[FactLike], part: str = "base") -> int:
        """Add ground facts (strings in clingo text form or symbols) to ``part``; returns how many.

        Each string is checked first so a malformed one is reported by itself (:class:`FactError`).
        The facts go in as program text so the grounder knows they are facts and simplifies.
        """
        lines = []
        for f in facts:
            sym = f if isinstance(f, clingo.Symbol) else parse_fact(f)
            lines.append(f"{sym}.")
        if lines:
            self._call(self._ctl.add, part, [], "\n".join(lines))
        return len(lines)

    def ground(self, parts: Sequence[tuple[str, Sequence[Any]]] = (("base", ()),)) -> float:
        """Ground the named parts (arguments as symbols, ints or term strings); returns seconds."""
        plist = [(name, [_to_symbol(a) for a in args]) for name, args in parts]
        t0 = time.perf_counter()
        self._call(self._ctl.ground, plist)
        dt = time.perf_counter() - t0
        self.timings["ground_s"] += dt
        self.calls.append(("ground " + ",".join(n for n, _ in plist), dt))
        return dt

    # -- externals --------------------------------------------------------------------------
    def assign_external(self, atom: FactLike, value: bool | None) -> None:
        """Set an ``#external`` atom true, false, or (None) free."""
        sym = atom if isinstance(atom, clingo.Symbol) else parse_fact(atom)
        self._ctl.assign_external(sym, clingo.TruthValue.Free if value is None else value)

    def release_external(self, atom: FactLike) -> None:
        """Make an ``#external`` atom permanently false."""
        sym = atom if isinstance(atom, clingo.Symbol) else parse_fact(atom)
        self._ctl.release_external(sym)

    # -- solving ----------------------------------------------------------------------------
    def solve(self, assumptions: Sequence[tuple[FactLike, bool]] = (), shown: bool = True, times: bool = False) -> SolveResult:
        """Solve; the last model's atoms are copied inside the callback (a Model dies after it).

        :param assumptions: (atom, truth) pairs that must hold in a model
        :param shown: copy the ``#show``-n atoms (True) or all atoms (False)
        :param times: copy clingo's summary times into ``SolveResult.stats`` (clingo builds its whole
            statistics tree for that: ~0.5 ms, as much as a knowledge inference's solving)
        """
        last: dict[str, Any] = {"symbols": (), "cost": (), "n": 0}

        def on_model(m: clingo.Model) -> None:
            last["symbols"] = tuple(m.symbols(shown=True) if shown else m.symbols(atoms=True))
            last["cost"] = tuple(m.cost)
            last["n"] += 1

        lits = [(a if isinstance(a, clingo.Symbol) else parse_fact(a), bool(v)) for a, v in assumptions]
        t0 = time.perf_counter()
        res = self._call(self._ctl.solve, assumptions=lits, on_model=on_model)
        dt = time.perf_counter() - t0
        self.timings["solve_s"] += dt
        self.calls.append(("solve", dt))
        status = "sat" if res.satisfiable else "unsat" if res.unsatisfiable else "unknown"
        stats: dict[str, float] = {}
        if times:
            summary = self._ctl.statistics.get("summary", {}) if self._ctl.statistics else {}
            summary_times = summary.get("times", {}) if isinstance(summary, dict) else {}
            stats = {k: float(v) for k, v in summary_times.items() if isinstance(v, (int, float))}
        return SolveResult(status, last["symbols"], last["cost"], last["n"], dt, stats)

    def solve_or_raise(self, assumptions: Sequence[tuple[FactLike, bool]] = (), shown: bool = True,
                       times: bool = False) -> SolveResult:
        """Solve and raise :class:`RuleError` naming the rule files unless a model exists."""
        res = self.solve(assumptions, shown, times)
        if res.status != "sat":
            names = ", ".join(str(f) for f in self.files) or "(no files)"
            why = "unsatisfiable" if res.status == "unsat" else "undecided (search interrupted)"
            raise RuleError(f"the program of {names} is {why}: some constraint of the rules rejects every answer")
        return res

    @property
    def control(self) -> clingo.Control:
        """The wrapped Control, for what this class does not offer (use sparingly)."""
        return self._ctl


def parse_files(files: Sequence[Path | str]) -> list[ast.AST]:
    """Parse rule files once into statements for :meth:`Session.add_statements`.

    :raises RuleError: a missing file, or syntax errors as ``file:line:col: error: message``
    """
    messages: list[SolverMessage] = []
    stmts: list[ast.AST] = []
    for f in files:
        if not Path(f).is_file():
            raise RuleError(f"{f}: rule file not found")
    try:
        ast.parse_files([str(f) for f in files], stmts.append,
                        logger=lambda code, text: messages.append(SolverMessage.parse(code, text)))
    except RuntimeError as exc:
        errors = [m for m in messages if m.level == "error"] or messages
        raise RuleError("\n".join(str(m) for m in errors) or str(exc), errors) from exc
    return stmts


def parse_program(text: str) -> list[ast.AST]:
    """Parse program text (e.g. generated facts) into statements; errors say ``<string>:line:col``."""
    messages: list[SolverMessage] = []
    stmts: list[ast.AST] = []
    try:
        ast.parse_string(text, stmts.append, logger=lambda code, t: messages.append(SolverMessage.parse(code, t)))
    except RuntimeError as exc:
        raise RuleError("\n".join(str(m) for m in messages) or str(exc), messages) from exc
    return stmts


def check_rule_files(files: Sequence[Path | str], facts: Iterable[FactLike] = ()) -> list[SolverMessage]:
    """Load and ground ``files`` on ``facts``; return the warnings (raise RuleError on errors)."""
    s = Session(files)
    s.add_facts(facts)
    s.ground()
    return s.warnings
