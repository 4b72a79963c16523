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

from stamp.planner.actions import ACTIONS_FILE, DECOMPOSE_FILE, add_problem, declarations, rule_file, session, split_atom
from stamp.reasoner.solver import parse_program
from stamp.planner.types import PrimitiveStep, TaskPlan

_DEPTH_UNIT = (1000000, 10000, 100, 1)  # the position of a node at depth d is a multiple of unit d

# What this module reads from the answer (the rest of the model -- thousands of library atoms --
# is not copied out: reading every symbol through clingo's Python API cost ~50 ms a plan).  The
# library's declarations (schemas, observable fluents) are the same in every answer: they are read
# once per version of actions.lp (actions.declarations), not from here.  Parsed once per process.
_SHOW = """
#show prim/4.  #show pcon/4.  #show node/4.
#show pre(A, F)  : pre(A, F),  prim(_, _, A, _).
#show npre(A, F) : npre(A, F), prim(_, _, A, _).
#show add(A, F)  : add(A, F),  prim(_, _, A, _).
#show del(A, F)  : del(A, F),  prim(_, _, A, _).
"""
_SHOW_PROGRAM: list[ast.AST] = []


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
    s = session(files, args=["--warn=none"])
    # the states and facts as the planner added them (parsed once for both), then this call's own
    add_problem(s, files, plan.init, plan.goal, plan.facts)
    add_problem(s, files, (), (), [*(f"step({st.index},{st.action})" for st in plan.steps), *bound_constraints], reuse=False)
    if not _SHOW_PROGRAM:
        _SHOW_PROGRAM.extend(parse_program(_SHOW))
    s.add_statements(_SHOW_PROGRAM)
    s.ground()
    syms = s.solve_or_raise(shown=True).symbols
    schemas, observable = declarations(rules)
    prims: dict[tuple[int, int], tuple[str, str]] = {}
    cons: dict[tuple[int, int], list[tuple[str, str]]] = {}
    nodes: dict[int, list[tuple[int, int, str]]] = {}
    conds: dict[tuple[str, str], list[str]] = {}
    for sym in syms:
        if sym.name in ("pre", "npre", "add", "del") and len(sym.arguments) == 2:
            f = sym.arguments[1]
            if f.type is clingo.SymbolType.Function and f.name in observable:
                conds.setdefault((sym.name, str(sym.arguments[0])), []).append(str(f))
    for sym in syms:
        if sym.match("prim", 4):
            t, k = sym.arguments[0].number, sym.arguments[1].number
            prims[(t, k)] = (str(sym.arguments[2]), str(sym.arguments[3]))
        elif sym.match("pcon", 4):
            t, k = sym.arguments[0].number, sym.arguments[1].number
            cons.setdefault((t, k), []).append((str(sym.arguments[2]), str(sym.arguments[3])))
        elif sym.match("node", 4):
            nodes.setdefault(sym.arguments[3].number, []).append(
                (sym.arguments[0].number, sym.arguments[1].number, str(sym.arguments[2]))
            )
    out: list[PrimitiveStep] = []
    roots = {st.index: str(st.action) for st in plan.steps}
    for (t, k), (atom, name) in sorted(prims.items()):
        _, args = split_atom(atom)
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
