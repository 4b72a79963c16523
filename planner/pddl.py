"""Export the library and one problem as PDDL (``domain.pddl``, ``problem.pddl``).

The export is of the library as grounded for the problem (the paper's domain generator also
writes a domain per task): every reachable plannable instance becomes a parameterless action
``name__arg1__arg2`` with its preconditions and effects, so that STRIPS planners without
negative preconditions, quantified effects or axioms (pyperplan) accept it:

* a negative precondition ``not F`` becomes ``(not_F ...)``, kept true in the initial state and
  by every effect on F (the usual compilation);
* a derived state (``derived/2,3`` of actions.lp) becomes an action ``derive__...`` that adds the
  head when its body holds; :func:`library_steps` drops those when comparing plan lengths.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Sequence

from stamp.planner.actions import GroundAction, Library, ground_library, split_atom

DERIVE = "derive"
_SAFE = re.compile(r"[^A-Za-z0-9_-]")


def ident(text: str) -> str:
    """A name as a PDDL identifier (the exports' one spelling of constants and predicates)."""
    return _SAFE.sub("_", text).lower()


def _lit(atom: str, negated: bool = False) -> str:
    name, args = split_atom(atom)
    pred = ("not_" if negated else "") + name
    return "(" + " ".join([ident(pred), *(ident(a) for a in args)]) + ")"


def action_name(atom: str) -> str:
    """``hold_object(right_hand,obj_mug,obj_table)`` -> ``hold_object__right_hand__obj_mug__obj_table``."""
    name, args = split_atom(atom)
    return "__".join([name, *(ident(a) for a in args)])


def _objects(lib: Library, atoms: Iterable[str]) -> list[str]:
    objs: set[str] = set()
    for a in atoms:
        objs.update(ident(x) for x in split_atom(a)[1])
    return sorted(objs)


def export(lib: Library, name: str = "stamp") -> tuple[str, str]:
    """The (domain, problem) PDDL texts of a grounded library (see the module docstring)."""
    actions = [lib.actions[a] for a in sorted(lib.actions)]
    negated = sorted({f for a in actions for f in a.npre})
    negset = set(negated)
    fluents: set[str] = set(lib.initially) | set(lib.goal)
    for a in actions:
        fluents.update(a.pre, a.npre, a.add, a.delete)
    for head, body in lib.derived:
        fluents.add(head)
        fluents.update(body)
    preds: dict[str, int] = {}
    for f in fluents:
        n, args = split_atom(f)
        preds[ident(n)] = len(args)
        if f in negset:
            preds[ident("not_" + n)] = len(args)
    consts = _objects(lib, fluents)
    out = [f"(define (domain {name})", "  (:requirements :strips :typing)", "  (:types thing)"]
    out.append("  (:constants " + " ".join(consts) + " - thing)")
    out.append("  (:predicates")
    for p, n in sorted(preds.items()):
        out.append("    (" + " ".join([p, *(f"?x{i} - thing" for i in range(n))]) + ")")
    out.append("  )")
    for a in actions:
        out.extend(_action(a, negset))
    for i, (head, body) in enumerate(lib.derived):
        out.extend(_action(GroundAction(f"{DERIVE}{i}({head})", DERIVE, body, (), (head,), ()), negset, f"{DERIVE}__{i}"))
    out.append(")")
    domain = "\n".join(out) + "\n"
    init = [_lit(f) for f in sorted(set(lib.initially))]
    init += [_lit(f, negated=True) for f in negated if f not in set(lib.initially)]
    problem = "\n".join(
        [
            f"(define (problem {name}-problem) (:domain {name})",
            "  (:init " + " ".join(init) + ")",
            "  (:goal (and " + " ".join(_lit(g) for g in lib.goal) + ")))",
        ]
    ) + "\n"
    return domain, problem


def _action(a: GroundAction, negset: set[str], pname: str | None = None) -> list[str]:
    pre = [_lit(f) for f in a.pre] + [_lit(f, negated=True) for f in a.npre]
    adds = set(a.add)
    eff = [_lit(f) for f in a.add]
    eff += [f"(not {_lit(f)})" for f in a.delete if f not in adds]
    eff += [f"(not {_lit(f, negated=True)})" for f in a.add if f in negset]
    eff += [_lit(f, negated=True) for f in a.delete if f in negset and f not in adds]
    return [
        f"  (:action {pname or action_name(a.atom)}",
        "    :parameters ()",
        "    :precondition (and " + " ".join(pre) + ")",
        "    :effect (and " + " ".join(eff) + "))",
    ]


def write(
    out_dir: str | Path, init: Sequence[str], goal: Sequence[str], facts: Sequence[str] = (),
    rules: str | Path | None = None,
) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` for one problem into ``out_dir``."""
    lib = ground_library(init, goal, facts, rules)
    domain, problem = export(lib)
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    (d / "domain.pddl").write_text(domain)
    (d / "problem.pddl").write_text(problem)
    return d / "domain.pddl", d / "problem.pddl"


def library_steps(plan: Sequence[str]) -> list[str]:
    """The steps of an external plan that are library actions (``derive__*`` steps dropped)."""
    return [s for s in plan if not s.strip("() ").lower().startswith(DERIVE + "__")]


def solve_with_pyperplan(domain: Path, problem: Path, search: str = "bfs") -> list[str] | None:
    """Solve with pyperplan in process (breadth-first search: shortest plans); None if unsolvable."""
    from pyperplan import planner as pp  # late: only tests and the bench need it

    import logging

    logging.disable(logging.CRITICAL)  # pyperplan logs every phase at INFO
    try:
        search_fn = pp.SEARCHES[search]
        heuristic = None if search in ("bfs", "ids") else pp.HEURISTICS["hff"]
        sol = pp.search_plan(str(domain), str(problem), search_fn, heuristic)
    finally:
        logging.disable(logging.NOTSET)
    return None if sol is None else [op.name for op in sol]


