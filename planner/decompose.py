"""DecodePlan: planned actions -> primitive actions with behaviors and inherited constraints.

The tree of each planned action, the skipping of primitives whose effects already hold and the
inheritance of social constraints are rules (``rules/decompose.lp`` over ``rules/actions.lp``);
this module hands them the plan and copies the answer into :class:`PrimitiveStep` s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import clingo
from clingo import ast

from stamp.planner.actions import (
    ACTIONS_FILE, DECOMPOSE_FILE, add_problem, declarations, file_version, parsed_statements, predicate_names, rule_file, session,
)
from stamp.planner.task import planning_session
from stamp.reasoner.errors import RuleError
from stamp.reasoner.solver import Session, parse_program
from stamp.planner.types import PrimitiveStep, TaskPlan

_DEPTH_UNIT = (1000000, 10000, 100, 1)  # the position of a node at depth d is a multiple of unit d

# What this module reads from the answer (the rest of the model -- thousands of library atoms --
# is not copied out: reading every symbol through clingo's Python API cost ~50 ms a plan).  The
# library's declarations (schemas, observable fluents) are the same in every answer: they are read
# once per version of actions.lp (actions.declarations), not from here.  Parsed once per process.
_SHOW = """
#program decode.
#show prim/4.  #show pcon/4.  #show node/4.
#show pre(A, F)  : pre(A, F),  prim(_, _, A, _).
#show npre(A, F) : npre(A, F), prim(_, _, A, _).
#show add(A, F)  : add(A, F),  prim(_, _, A, _).
#show del(A, F)  : del(A, F),  prim(_, _, A, _).
"""
_SHOW_PROGRAM: list[ast.AST] = []
_CONDITIONS = frozenset(("pre", "npre", "add", "del"))


def decompose(
    plan: TaskPlan, bound_constraints: Iterable[str] = (), rules: str | Path | None = None
) -> list[PrimitiveStep]:
    """Decompose ``plan`` into its primitive sequence.

    :param plan: the task plan (its ``init`` and ``facts`` are the states it was planned from)
    :param bound_constraints: ``constraint(Kind,Key,Value)`` atoms (every action of that kind) and/or
        ``bound(StepIndex,Key,Value)`` atoms (one planned step, 1-based)
    :param rules: the rule folder (default: the project's rules/)
    """
    if not plan.steps:
        return []
    files = [rule_file(ACTIONS_FILE, rules), rule_file(DECOMPOSE_FILE, rules)]
    own = [*(f"step({st.index},{st.action})" for st in plan.steps), *bound_constraints]
    if not _SHOW_PROGRAM:
        _SHOW_PROGRAM.extend(parse_program(_SHOW))
    live = planning_session(plan, files[0])
    syms = _decode_live(live, files, plan, own) if live is not None else None
    if syms is None:
        s = session(files, args=["--warn=none"])
        # the states and facts the plan was planned from, then this call's own
        add_problem(s, files, plan.init, plan.goal, plan.facts)
        add_problem(s, files, (), (), own, reuse=False)
        s.add_statements(_SHOW_PROGRAM)
        s.ground([("base", ()), ("decode", ())])
        syms = s.solve_or_raise(shown=True).symbols
    schemas, observable = declarations(rules)
    prims: dict[tuple[int, int], tuple[clingo.Symbol, str]] = {}
    cons: dict[tuple[int, int], list[tuple[str, str]]] = {}
    nodes: dict[int, list[tuple[int, int, str]]] = {}
    conds: dict[tuple[str, str], list[str]] = {}
    function = clingo.SymbolType.Function
    for sym in syms:  # each symbol's name and arguments read once (clingo's Python API is the cost here)
        name, a = sym.name, sym.arguments
        if name in _CONDITIONS and len(a) == 2:
            f = a[1]
            if f.type is function and f.name in observable:
                conds.setdefault((name, str(a[0])), []).append(str(f))
        elif name == "prim" and len(a) == 4:
            prims[(a[0].number, a[1].number)] = (a[2], str(a[3]))
        elif name == "pcon" and len(a) == 4:
            cons.setdefault((a[0].number, a[1].number), []).append((str(a[2]), str(a[3])))
        elif name == "node" and len(a) == 4:
            nodes.setdefault(a[3].number, []).append((a[0].number, a[1].number, str(a[2])))
    out: list[PrimitiveStep] = []
    roots = {st.index: str(st.action) for st in plan.steps}
    for (t, k), (sym, name) in sorted(prims.items()):
        atom, args = str(sym), tuple(str(x) for x in sym.arguments)
        out.append(
            PrimitiveStep(
                name=name,
                args=args,
                behavior=schemas[name].behavior if name in schemas else "",
                constraints=tuple(sorted(set(cons.get((t, k), [])))),
                step=t,
                compound=roots[t],
                path=_path(nodes.get(t, []), atom),
                pre=tuple(sorted(conds.get(("pre", atom), []))),
                npre=tuple(sorted(conds.get(("npre", atom), []))),
                add=tuple(sorted(conds.get(("add", atom), []))),
                delete=tuple(sorted(conds.get(("del", atom), []))),
            )
        )
    return out


_DECODE: dict[tuple[str, float], list[ast.AST]] = {}


def _decode_part(path: Path) -> list[ast.AST] | None:
    """``decompose.lp`` (parsed once per version of the file) with every part of it moved into ``decode``.

    On the planner's grounding the base part (``expand/1`` of the steps, ``maybe/1``) derives only
    what is there already: planning.lp expanded every plannable instance.  None if it does not parse.
    """
    parsed = parsed_statements(path)
    if parsed is None:
        return None
    key = file_version(path)
    if key not in _DECODE:
        if len(_DECODE) >= 8:
            _DECODE.pop(next(iter(_DECODE)))
        _DECODE[key] = [ast.Program(s.location, "decode", []) if s.ast_type == ast.ASTType.Program else s
                        for s in parsed]
    return _DECODE[key]


def _decode_live(s: Session, files: Sequence[Path], plan: TaskPlan, own: Sequence[str]) -> tuple[clingo.Symbol, ...] | None:
    """Decode on the grounding that planned the plan: only the part ``decode`` is grounded, with the
    plan's steps and constraints.  None when that grounding has not expanded the plan's steps (a
    planning.lp without its ``expand/1`` rule) or decoding there fails: the separate session then
    decodes (or reports why it cannot)."""
    atoms = s.control.symbolic_atoms
    for st in plan.steps:
        a = atoms[clingo.Function("expand", [clingo.parse_term(str(st.action))])]
        if a is None or not a.is_fact:
            return None
    wanted = predicate_names(files)
    lines = [f + "." for f in (a.strip().rstrip(".") for a in own) if f.split("(", 1)[0].strip() in wanted]
    part = _decode_part(files[1])
    if part is None:
        return None
    try:
        s.add_statements([*part, *_SHOW_PROGRAM], files=[files[1]])
        s.add("\n".join(lines), part="decode")
        s.ground([("decode", ())])
        return s.solve_or_raise(shown=True).symbols
    except RuleError:
        return None


def _path(nodes: Sequence[tuple[int, int, str]], leaf: str) -> tuple[str, ...]:
    """The chain of actions from the planned one down to ``leaf`` (positions are digit prefixes)."""
    leaves = [(p, d) for p, d, a in nodes if a == leaf]
    if not leaves:
        return ()
    pos, depth = leaves[0]
    chain = []
    for p, d, a in sorted(nodes, key=lambda n: n[1]):
        if d <= depth and pos - pos % _DEPTH_UNIT[d] == p:
            chain.append(a)
    return tuple(chain)
