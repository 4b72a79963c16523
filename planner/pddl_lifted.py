"""The lifted export: ``actions.lp`` as an ADL domain, for editors and ADL planners (Fast Downward).

Every plannable action keeps its parameters.  Each ``pre``/``npre``/``add``/``del`` rule of the
library becomes a precondition or effect: the rule's other body literals are conditions
(``imply`` / ``when``), its variables that are no parameters are quantified (``forall``), as the
rule holds for each of their values.  Body predicates are static (types, ``at``, ``together``,
``init(F)`` as ``init_F``): their extension, read from the grounded library, goes into the
problem's ``:init``.  ``derived/2,3`` become ``:derived`` axioms; a fluent that is both an effect
and a derived state (``graspedBy``) is read through ``d_<name>`` in preconditions and the goal.
``maybe/1`` literals only prune instances and are dropped.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Sequence

import clingo
from clingo import ast

from stamp.planner.actions import ACTIONS_FILE, PLANNING_FILE, load_schemas, rule_file, session
from stamp.planner.pddl import ident

_KEYWORDS = {"and", "or", "not", "imply", "forall", "exists", "when", "="}


class _Rule:
    """Translate one rule's terms, naming its variables (anonymous ones get fresh names)."""

    def __init__(self, derived_names: set[str]) -> None:
        self.var: dict[str, str] = {}
        self.fresh = 0
        self.statics: set[str] = set()
        self.consts: set[str] = set()
        self.derived_names = derived_names

    def term(self, t: ast.AST, local: list[str] | None = None) -> str:
        if t.ast_type == ast.ASTType.Variable:
            if t.name == "_":
                self.fresh += 1
                v = f"?u{self.fresh}"
                if local is not None:
                    local.append(v)
                return v
            return self.var.setdefault(t.name, "?" + t.name.lower())
        if t.ast_type == ast.ASTType.SymbolicTerm:
            self.consts.add(ident(str(t.symbol)))
            return ident(str(t.symbol))
        if t.ast_type == ast.ASTType.Function and not t.arguments:
            self.consts.add(ident(t.name))
            return ident(t.name)
        raise ValueError(f"{t.location.begin.filename}:{t.location.begin.line}: {t}: not a PDDL term")

    def atom(self, t: ast.AST, read: bool, local: list[str] | None = None, prefix: str = "") -> str:
        """A fluent or static atom; ``read`` = in a condition (derived names read through d_)."""
        if t.ast_type == ast.ASTType.Function and t.name == "init" and len(t.arguments) == 1:
            inner = t.arguments[0]
            self.statics.add("init_" + inner.name)
            return self.atom(inner, False, local, "init_")
        if t.ast_type != ast.ASTType.Function:
            raise ValueError(f"{t}: not a PDDL atom")
        name = prefix + t.name
        if read and not prefix and ident(name) in self.derived_names:
            name = "d_" + name
        return "(" + " ".join([ident(name), *(self.term(a, local) for a in t.arguments)]) + ")"

    def literal(self, lit: ast.AST) -> str | None:
        a = lit.atom
        if a.ast_type == ast.ASTType.Comparison:
            (g,) = a.guards
            eq = f"(= {self.term(a.term)} {self.term(g.term)})"
            if g.comparison == ast.ComparisonOperator.Equal:
                return eq
            if g.comparison == ast.ComparisonOperator.NotEqual:
                return f"(not {eq})"
            raise ValueError(f"{a}: only = and != compare in the library")
        t = a.symbol
        if t.ast_type == ast.ASTType.Function and t.name == "maybe":
            return None
        if t.ast_type == ast.ASTType.Function and t.name != "init":
            self.statics.add(t.name)
        local: list[str] = []
        text = self.atom(t, True, local)
        if lit.sign == ast.Sign.Negation:
            return f"(not (exists ({' '.join(local)}) {text}))" if local else f"(not {text})"
        return f"(exists ({' '.join(local)}) {text})" if local else text


def _vars(text: str) -> list[str]:
    return list(dict.fromkeys(re.findall(r"\?[A-Za-z0-9_]+", text)))


def _conj(items: Sequence[str]) -> str:
    return items[0] if len(items) == 1 else "(and " + " ".join(items) + ")"


def _name(lit: ast.AST) -> str:
    a = lit.atom
    return a.symbol.name if a.ast_type == ast.ASTType.SymbolicAtom and a.symbol.ast_type == ast.ASTType.Function else ""


def _bindings(
    shape: ast.AST, rest: list[ast.AST], init_facts: dict[str, list[tuple[str, ...]]], added: set[str]
) -> list[tuple[dict[str, str], list[ast.AST]]]:
    """Ways to write one rule: as is, or -- when a free variable is bound by ``init(F)`` for a
    fluent no action adds -- once per initial F with the variable fixed to its constant and the
    ``init`` literal dropped (F cannot hold unless it held initially).  This keeps quantified
    negative preconditions (``no obstacle in front of O``) out of the domain: Fast Downward's
    relaxation heuristics treat such axioms as dead ends."""
    params = {a.name for a in shape.atom.guards[0].term.arguments if a.ast_type == ast.ASTType.Variable}
    for b in rest:
        t = b.atom.symbol if b.atom.ast_type == ast.ASTType.SymbolicAtom else None
        if t is None or t.ast_type != ast.ASTType.Function or t.name != "init" or b.sign != ast.Sign.NoSign:
            continue
        g = t.arguments[0]
        free = [i for i, a in enumerate(g.arguments) if a.ast_type == ast.ASTType.Variable and a.name not in params]
        if g.ast_type != ast.ASTType.Function or g.name in added or not free:
            continue
        keep = [x for x in rest if x is not b]
        out, seen = [], set()
        for tup in init_facts.get(g.name, []):
            if len(tup) != len(g.arguments):
                continue
            binding = {g.arguments[i].name: ident(tup[i]) for i in free}
            key = tuple(sorted(binding.items()))
            if key not in seen:
                seen.add(key)
                out.append((binding, keep))
        return out
    return [({}, rest)]


def lifted_domain(
    rules: str | Path | None = None, name: str = "stamp", init: Sequence[str] = ()
) -> tuple[str, set[str], set[str]]:
    """The ADL domain of ``actions.lp``; also the predicate names it declares and the derived names.

    :param init: the problem's initial states (``init(F)`` conditions of never-added fluents are
        written out over them; without them such a rule is dropped, as if nothing held initially)
    """
    schemas = load_schemas(rules)
    stms: list[ast.AST] = []
    ast.parse_files([str(rule_file(ACTIONS_FILE, rules))], stms.append, logger=lambda _c, _m: None)
    rules_ = [s for s in stms if s.ast_type == ast.ASTType.Rule and s.head.ast_type == ast.ASTType.Literal
              and s.head.atom.ast_type == ast.ASTType.SymbolicAtom and s.head.atom.symbol.ast_type == ast.ASTType.Function]
    added = {s.head.atom.symbol.arguments[1].name for s in rules_ if s.head.atom.symbol.name == "add"
             and len(s.head.atom.symbol.arguments) == 2 and s.head.atom.symbol.arguments[1].ast_type == ast.ASTType.Function}
    consts: set[str] = set()
    init_facts: dict[str, list[tuple[str, ...]]] = {}
    for a in init:
        sym = clingo.parse_term(a)
        init_facts.setdefault(sym.name, []).append(tuple(str(x) for x in sym.arguments))
    derived_names = {ident(s.head.atom.symbol.arguments[0].name) for s in rules_ if s.head.atom.symbol.name == "derived"}
    statics: set[str] = set()
    acts = {n: {"params": [], "app": [], "pre": [], "eff": []} for n, sc in schemas.items() if sc.plannable}
    axioms = [f"(:derived (d_{d} ?a ?b) ({d} ?a ?b))" for d in sorted(derived_names)]
    for stm in rules_:
        head, body = stm.head.atom.symbol, list(stm.body)
        r = _Rule(derived_names)
        if head.name == "action" and len(head.arguments) == 2:
            inst, nm = head.arguments
            n = str(nm.symbol) if nm.ast_type == ast.ASTType.SymbolicTerm else getattr(nm, "name", "")
            if n not in acts or any(_name(b) == "expand" for b in body):
                continue
            acts[n]["params"] = [r.term(a) for a in inst.arguments]
            conds = [c for c in (r.literal(b) for b in body) if c]
            acts[n]["app"].append(_conj(conds) if conds else "(and)")
        elif head.name in ("pre", "npre", "add", "del") and len(head.arguments) == 2:
            owner = [b for b in body if _name(b) == "action"]
            shape = [b for b in body if b.atom.ast_type == ast.ASTType.Comparison]
            if not owner or not shape:
                continue
            n = str(owner[0].atom.symbol.arguments[1])
            if n not in acts:
                continue
            rest = [b for b in body if b is not owner[0] and b is not shape[0]]
            for binding, keep in _bindings(shape[0], rest, init_facts, added):
                r = _Rule(derived_names)
                r.var.update(binding)
                params = [r.term(a) for a in shape[0].atom.guards[0].term.arguments]
                conds = [c for c in (r.literal(b) for b in keep) if c]
                fl = r.atom(head.arguments[1], head.name in ("pre", "npre"))
                item = fl if head.name in ("pre", "add") else f"(not {fl})"
                if conds:
                    item = f"({'imply' if head.name in ('pre', 'npre') else 'when'} {_conj(conds)} {item})"
                free = [v for v in _vars(item) if v not in params and not v.startswith("?u")]
                item = f"(forall ({' '.join(free)}) {item})" if free else item
                acts[n]["pre" if head.name in ("pre", "npre") else "eff"].append(item)
                statics |= r.statics
                consts |= r.consts | set(binding.values())
        elif head.name == "derived" and len(head.arguments) in (2, 3):
            args, eqs = [], []
            for i, a in enumerate(head.arguments[0].arguments):
                if a.ast_type == ast.ASTType.Variable:
                    args.append(r.term(a))
                else:  # axiom heads take variables: a constant becomes an equality
                    args.append(f"?h{i}")
                    eqs.append(f"(= ?h{i} {r.term(a)})")
            conds = eqs + [r.atom(g, True) for g in head.arguments[1:]] + [c for c in (r.literal(b) for b in body) if c]
            inner = _conj(conds)
            free = [v for v in _vars(inner) if v not in args and not v.startswith("?u")]
            body_text = f"(exists ({' '.join(free)}) {inner})" if free else inner
            axioms.append(f"(:derived (d_{ident(head.arguments[0].name)} {' '.join(args)}) {body_text})")
        statics |= r.statics
        consts |= r.consts
    lines = []
    for n, p in acts.items():
        app = p["app"][0] if len(p["app"]) == 1 else "(or " + " ".join(p["app"]) + ")"
        lines += [f"  (:action {n}", f"    :parameters ({' '.join(p['params'])})",
                  f"    :precondition (and {app} {' '.join(p['pre'])})", f"    :effect (and {' '.join(p['eff'])}))"]
    text = "\n".join(["  " + a for a in axioms] + lines)
    preds: dict[str, int] = {}
    for m in re.finditer(r"\(([A-Za-z][\w-]*)((?:\s+[?\w-]+)*)\)", text):
        if m[1] not in _KEYWORDS:
            preds[m[1]] = len(m[2].split())
    head = [f"(define (domain {name})", "  (:requirements :adl :derived-predicates)"]
    if consts:
        head.append("  (:constants " + " ".join(sorted(consts)) + ")")
    head.append("  (:predicates")
    head += [f"    ({p} {' '.join(f'?x{i}' for i in range(k))})" for p, k in sorted(preds.items())]
    head += ["  )"]
    return "\n".join(head) + "\n" + text + "\n)\n", set(preds) | {"__const__" + c for c in consts}, derived_names


def _fact(sym: clingo.Symbol, prefix: str = "") -> str:
    if sym.name == "init" and len(sym.arguments) == 1:
        return _fact(sym.arguments[0], "init_")
    return "(" + " ".join([ident(prefix + sym.name), *(ident(str(a)) for a in sym.arguments)]) + ")"


def lifted_problem(
    init: Sequence[str], goal: Sequence[str], facts: Sequence[str], statics: Iterable[str], derived_names: set[str],
    rules: str | Path | None = None, name: str = "stamp",
) -> str:
    """The problem: objects, the initial fluents plus the static facts, the goal (read through d_)."""
    from stamp.planner.actions import add_problem

    files = [rule_file(ACTIONS_FILE, rules), rule_file(PLANNING_FILE, rules)]
    s = session(files, args=["--warn=none"])
    add_problem(s, files, init, goal, facts)
    s.ground()
    syms = s.solve_or_raise(shown=False).symbols
    declared = {p for p in statics if not p.startswith("__const__")}  # nothing else may appear in :init
    constants = {p[len("__const__"):] for p in statics if p.startswith("__const__")}
    atoms: list[str] = []
    for sym in syms:
        if sym.name == "initially" and len(sym.arguments) == 1:
            atoms.append(_fact(sym.arguments[0]))
        elif sym.name == "init" and len(sym.arguments) == 1:
            atoms.append(_fact(sym))
        elif sym.name != "initially" and sym.type is clingo.SymbolType.Function:
            atoms.append(_fact(sym))
    atoms = sorted({a for a in atoms if a.strip("()").split()[0] in declared})
    objects = sorted(({tok for a in atoms for tok in a.strip("()").split()[1:]} |
                      {tok for g in goal for tok in _fact(clingo.parse_term(g)).strip("()").split()[1:]}) - constants)
    goals = []
    for g in goal:
        sym = clingo.parse_term(g)
        goals.append(_fact(clingo.Function(("d_" if ident(sym.name) in derived_names else "") + sym.name, sym.arguments)))
    return "\n".join([
        f"(define (problem {name}-problem) (:domain {name})",
        "  (:objects " + " ".join(objects) + ")",
        "  (:init " + " ".join(atoms) + ")",
        "  (:goal (and " + " ".join(goals) + ")))",
    ]) + "\n"


def write_lifted(
    out_dir: str | Path, init: Sequence[str], goal: Sequence[str], facts: Sequence[str] = (),
    rules: str | Path | None = None,
) -> tuple[Path, Path]:
    """Write the lifted ``domain.pddl`` and its ``problem.pddl`` into ``out_dir``."""
    domain, preds, derived = lifted_domain(rules, init=init)
    problem = lifted_problem(init, goal, facts, preds, derived, rules)
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    (d / "domain.pddl").write_text(domain)
    (d / "problem.pddl").write_text(problem)
    return d / "domain.pddl", d / "problem.pddl"
