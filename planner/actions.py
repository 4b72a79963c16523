"""Access to the action library (``rules/actions.lp``): what it declares, read through clingo.

Nothing about actions is written in Python: the schemas (kind, typed parameters, behavior
module, plannable or not) and the ground instances with their preconditions and effects are
atoms of the rule file, which this module grounds and copies into frozen dataclasses.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import clingo
from clingo import ast

from stamp.reasoner.errors import RuleError
from stamp.reasoner.paths import rules_dir as default_rules_dir
from stamp.reasoner.solver import Session, parse_program

ACTIONS_FILE = "actions.lp"
PLANNING_FILE = "planning.lp"
DECOMPOSE_FILE = "decompose.lp"


def split_atom(text: str) -> tuple[str, tuple[str, ...]]:
    """``"f(a,g(b))"`` -> ``("f", ("a", "g(b)"))``; arguments keep clingo's text form."""
    try:
        sym = clingo.parse_term(text.strip().rstrip("."))
    except (RuntimeError, ValueError) as exc:
        raise RuleError(f"not an atom: {text!r}") from exc
    if sym.type is not clingo.SymbolType.Function:
        raise RuleError(f"not an atom: {text!r}")
    return sym.name, tuple(str(a) for a in sym.arguments)


def rule_file(name: str, rules: str | Path | None = None) -> Path:
    """The path of one rule file of ``rules`` (default: the project's rules/)."""
    return default_rules_dir(rules) / name


_PARSED: dict[tuple[str, float], list[ast.AST]] = {}


def file_version(path: Path) -> tuple[str, float]:
    """A rule file's version for the caches that read it once: its path and modification time."""
    return (str(path), path.stat().st_mtime if path.is_file() else -1.0)


def parsed_statements(path: Path) -> list[ast.AST] | None:
    """The statements of one rule file, parsed once per process (by path and mtime); None if it does not parse.

    Comments are left out (a fifth of the statements, each one a call into clingo for nothing).
    Treat the list as read-only.
    """
    key = file_version(path)
    if key not in _PARSED:
        parsed: list[ast.AST] = []

        def keep(stm: ast.AST) -> None:  # comments are statements of the syntax tree too: no use here
            if stm.ast_type != ast.ASTType.Comment:
                parsed.append(stm)

        try:
            ast.parse_files([str(path)], keep, logger=lambda _c, _m: None)
        except RuntimeError:
            return None
        _PARSED[key] = parsed
    return _PARSED[key]


def session(files: Sequence[Path], args: Sequence[str] = ()) -> Session:
    """A :class:`Session` over ``files``, parsing each file once per process (:func:`parsed_statements`).

    Parsing the library costs more than grounding a small problem; the syntax trees keep their
    file locations, so messages still read ``rules/actions.lp:LINE:COL``.  A file that does not
    parse goes through ``Session`` itself, which reports clingo's message.
    """
    stms: list[ast.AST] = []
    for f in files:
        parsed = parsed_statements(f)
        if parsed is None:
            return Session(files, args)  # raises RuleError with file:line
        stms.extend(parsed)
    s = Session([], args)
    s.files = list(files)
    try:
        with ast.ProgramBuilder(s.control) as builder:
            for stm in stms:
                builder.add(stm)
    except RuntimeError:  # e.g. an unsafe variable: let Session report it with its location
        return Session(files, args)
    return s


_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_NAME = re.compile(r"(?<![A-Za-z0-9_'])_*[a-z][A-Za-z0-9_']*")
_NAMES: dict[tuple[str, ...], frozenset[str]] = {}


def predicate_names(files: Sequence[Path]) -> frozenset[str]:
    """Every lowercase name the (parsed, cached) ``files`` use: a superset of their predicate names.

    Read from the printed syntax trees (no comments; strings dropped), which is a regular
    expression over a few kilobytes instead of a Python walk over thousands of AST nodes (that
    walk cost 0.2-0.4 s a process).  Function and constant names come along; they only let a few
    facts through that no rule reads, which changes nothing.
    """
    key = tuple(file_version(f) for f in files)
    if key not in _NAMES:
        session(files)  # fills the parse cache (or raises RuleError)
        found: set[str] = set()
        for f in files:
            for stm in parsed_statements(f) or []:
                found.update(_NAME.findall(_STRING.sub("", str(stm))))
        _NAMES[key] = frozenset(found)
    return _NAMES[key]


def preload_library(rules: str | Path | None = None) -> None:
    """Parse the library with the planning and the decoding encodings, index their names, read its declarations.

    :raises RuleError: a file is missing or does not parse (``file:line:col``)
    """
    predicate_names([rule_file(ACTIONS_FILE, rules), rule_file(PLANNING_FILE, rules)])
    predicate_names([rule_file(ACTIONS_FILE, rules), rule_file(DECOMPOSE_FILE, rules)])
    declarations(rules)


def add_problem(s: Session, files: Sequence[Path], init: Sequence[str], goal: Sequence[str], facts: Sequence[str],
                reuse: bool = True) -> None:
    """Add ``init(F)``, ``goal(G)`` and those static facts whose predicate the rules mention.

    One program (parsing fact by fact costs more than planning a paper case); facts of
    predicates no rule reads (the ontology's labels, boxes, ...) are left out, as they change
    nothing.

    :param reuse: keep the parsed program for the sessions that come with the same facts again
        (:func:`_facts_program`); False for a few facts of one call only
    """
    wanted = predicate_names(files)
    lines = [f"init({a})." for a in init] + [f"goal({g})." for g in goal]
    for f in facts:
        f = f.strip().rstrip(".")
        if f.split("(", 1)[0].strip() in wanted:
            lines.append(f + ".")
    text = "\n".join(lines)
    program = _facts_program(tuple(lines)) if reuse else None
    if program is None:
        s.add(text)  # clingo parses program text itself (a RuleError says where)
        return
    s.add_statements(program)


_FACTS: dict[tuple[str, ...], list[ast.AST] | None] = {}


def _facts_program(lines: tuple[str, ...]) -> list[ast.AST] | None:
    """The parsed program of ``lines`` (ground facts) from the second time they come; None the first time.

    clingo parses program text in ~1 ms (a case's few hundred facts); parsing it into syntax trees
    through the Python API costs twice that, and adding the trees costs ~0.3 ms.  So the first call
    with these facts (in a run, nearly every call: the states change between the calls of a
    command) adds the text; a second call with the same facts (a re-plan in the same states, a
    bench that plans one problem many times) parses the trees once for the calls that follow.
    """
    if lines not in _FACTS:
        if len(_FACTS) >= 16:
            _FACTS.pop(next(iter(_FACTS)))
        _FACTS[lines] = None
        return None
    if _FACTS[lines] is None:
        try:
            _FACTS[lines] = parse_program("\n".join(lines))
        except RuleError:  # the session's own parse says where
            return None
    return _FACTS[lines]


@dataclass(frozen=True)
class Schema:
    """One action of the library as declared: name, kind, parameter types, behavior module."""

    name: str
    kind: str  # "compound" or "primitive"
    params: tuple[str, ...]  # parameter types, in order
    behavior: str = ""  # behavior module of a primitive ("" for compound actions)
    plannable: bool = False  # may the task planner choose it


@dataclass(frozen=True)
class GroundAction:
    """A ground action instance with its preconditions and effects (atoms in text form)."""

    atom: str
    name: str
    pre: tuple[str, ...] = ()
    npre: tuple[str, ...] = ()
    add: tuple[str, ...] = ()
    delete: tuple[str, ...] = ()


@dataclass(frozen=True)
class Library:
    """The library grounded over one problem: reachable instances, derived rules, initial state."""

    schemas: dict[str, Schema]
    actions: dict[str, GroundAction]  # reachable plannable instances, by atom text
    relevant: frozenset[str]  # the instances the planner considers (goal-relevant)
    derived: tuple[tuple[str, tuple[str, ...]], ...]  # (head, body fluents)
    initially: tuple[str, ...]
    goal: tuple[str, ...]
    tracked: frozenset[str] = field(default_factory=frozenset)


def _args(sym: clingo.Symbol) -> list[str]:
    return [str(a) for a in sym.arguments]


def _string(sym: clingo.Symbol) -> str:
    return sym.string if sym.type is clingo.SymbolType.String else str(sym)


def read_schemas(symbols: Iterable[clingo.Symbol]) -> dict[str, Schema]:
    """Collect ``schema/2``, ``param/3``, ``behavior/2``, ``plannable/1`` into :class:`Schema` s."""
    kinds: dict[str, str] = {}
    params: dict[str, dict[int, str]] = {}
    behaviors: dict[str, str] = {}
    plannable: set[str] = set()
    for s in symbols:
        if s.match("schema", 2):
            kinds[str(s.arguments[0])] = str(s.arguments[1])
        elif s.match("param", 3):
            params.setdefault(str(s.arguments[0]), {})[s.arguments[1].number] = str(s.arguments[2])
        elif s.match("behavior", 2):
            behaviors[str(s.arguments[0])] = _string(s.arguments[1])
        elif s.match("plannable", 1):
            plannable.add(str(s.arguments[0]))
    return {
        n: Schema(n, k, tuple(t for _, t in sorted(params.get(n, {}).items())), behaviors.get(n, ""), n in plannable)
        for n, k in sorted(kinds.items())
    }


def load_schemas(rules: str | Path | None = None) -> dict[str, Schema]:
    """The declared actions of ``actions.lp`` (no problem needed)."""
    return dict(declarations(rules)[0])


_DECLARED: dict[tuple[str, float], tuple[dict[str, Schema], frozenset[str]]] = {}


def declarations(rules: str | Path | None = None) -> tuple[dict[str, Schema], frozenset[str]]:
    """The library's declarations: its schemas and its ``observable/1`` fluent names.

    They are facts of ``actions.lp`` that no problem changes, so they are read once per version of
    the file (by path and mtime) instead of from every decomposition's answer (copying them out of
    each answer through clingo's Python API cost ~3 ms a DecodePlan).  Treat the result as read-only.
    """
    path = rule_file(ACTIONS_FILE, rules)
    key = file_version(path)
    if key not in _DECLARED:
        s = Session([path], args=["--warn=none"])
        s.ground()
        syms = s.solve_or_raise(shown=False).symbols
        observable = frozenset(str(x.arguments[0]) for x in syms if x.match("observable", 1))
        _DECLARED[key] = (read_schemas(syms), observable)
    return _DECLARED[key]


def ground_library(
    init: Sequence[str], goal: Sequence[str], facts: Sequence[str] = (), rules: str | Path | None = None
) -> Library:
    """Ground the library with the planning encoding's base part over one problem.

    :param init: state atoms (``graspedBy(left_hand,obj_juice)``)
    :param goal: goal state atoms
    :param facts: static facts (``isa/2``, ``suitable/2``, context)
    :param rules: the rule folder (default: the project's rules/)
    """
    files = [rule_file(ACTIONS_FILE, rules), rule_file(PLANNING_FILE, rules)]
    s = session(files, args=["--warn=none"])
    add_problem(s, files, init, goal, facts)
    s.ground()
    syms = s.solve_or_raise(shown=False).symbols
    pre: dict[str, list[str]] = {}
    npre: dict[str, list[str]] = {}
    add: dict[str, list[str]] = {}
    dele: dict[str, list[str]] = {}
    names: dict[str, str] = {}
    reach: set[str] = set()
    use: set[str] = set()
    derived: list[tuple[str, tuple[str, ...]]] = []
    initially: list[str] = []
    tracked: set[str] = set()
    table = {"pre": pre, "npre": npre, "add": add, "del": dele}
    for sym in syms:
        if sym.name in table and len(sym.arguments) == 2:
            a, f = _args(sym)
            table[sym.name].setdefault(a, []).append(f)
        elif sym.match("action", 2):
            names[str(sym.arguments[0])] = str(sym.arguments[1])
        elif sym.match("reach", 1):
            reach.add(str(sym.arguments[0]))
        elif sym.match("use", 1):
            use.add(str(sym.arguments[0]))
        elif sym.name == "derived" and len(sym.arguments) in (2, 3):
            a = _args(sym)
            derived.append((a[0], tuple(a[1:])))
        elif sym.match("initially", 1):
            initially.append(str(sym.arguments[0]))
        elif sym.match("track", 1):
            tracked.add(str(sym.arguments[0]))
    actions = {
        a: GroundAction(
            a, names[a], tuple(sorted(pre.get(a, []))), tuple(sorted(npre.get(a, []))),
            tuple(sorted(add.get(a, []))), tuple(sorted(dele.get(a, []))),
        )
        for a in sorted(reach)
    }
    return Library(
        read_schemas(syms), actions, frozenset(use), tuple(sorted(derived)), tuple(sorted(initially)),
        tuple(goal), frozenset(tracked),
    )
