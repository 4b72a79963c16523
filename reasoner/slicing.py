"""The part of the inference rules that the states depend on.

Between two plans the system manager checks each action's preconditions and effects against the
states alone; the goal and the social constraints it planned with stay as they were. The rules that
derive neither a state nor anything a state depends on (goals.lp and social.lp today) then only cost
grounding time. :func:`state_slice` keeps the statements a states-only inference needs, read off the
syntax trees: every rule whose head derives a predicate that a shown state depends on (through any
body, positive or negative, aggregate or condition), every integrity constraint, and every directive.
It is computed from the rule files, so a rule a user adds anywhere is in the slice when a state needs it.
"""

from __future__ import annotations

from typing import Sequence

from clingo import ast

from stamp.reasoner.atoms import BOUND, CONSTRAINT, GOAL, SUITABLE, TARGET, UNMET

NOT_STATES = frozenset({GOAL, CONSTRAINT, SUITABLE, TARGET, UNMET, BOUND})  # what a shown atom may be besides a state


class _Names(ast.Transformer):
    """The predicate names of the atoms in a piece of syntax tree."""

    def __init__(self) -> None:
        self.names: set[str] = set()

    def visit_SymbolicAtom(self, node: ast.AST) -> ast.AST:  # noqa: N802 (clingo's visitor naming)
        if node.symbol.ast_type == ast.ASTType.Function:
            self.names.add(node.symbol.name)
        return node.update(**self.visit_children(node))


def predicate_names(nodes: Sequence[ast.AST]) -> set[str]:
    """The predicate names of the atoms in ``nodes`` (syntax trees: heads, body literals, whole rules)."""
    v = _Names()
    for n in nodes:
        v(n)
    return v.names


def _shown(stmts: Sequence[ast.AST]) -> set[str] | None:
    """The predicates shown as states (None: a ``#show`` of a term, which this reading does not follow)."""
    out: set[str] = set()
    for st in stmts:
        if st.ast_type == ast.ASTType.ShowSignature:
            if st.name not in NOT_STATES:
                out.add(st.name)
        elif st.ast_type == ast.ASTType.ShowTerm:
            return None
    return out


def state_slice(stmts: Sequence[ast.AST]) -> list[ast.AST] | None:
    """The statements (of ``stmts``, in their order) a states-only inference needs; None when the rules
    cannot be sliced (a ``#show`` of a term, a ``#program`` other than base, or nothing shown as a state):
    the caller then uses them all."""
    shown = _shown(stmts)
    if not shown:
        return None
    rules: list[tuple[ast.AST, set[str], set[str]]] = []
    for st in stmts:
        if st.ast_type == ast.ASTType.Program and st.name != "base":
            return None
        if st.ast_type == ast.ASTType.Rule:
            rules.append((st, predicate_names([st.head]), predicate_names(list(st.body))))
    needed = set(shown)
    grew = True
    while grew:  # the predicates the shown states depend on, to a fixpoint
        grew = False
        for _, heads, body in rules:
            if heads & needed and not (body | heads) <= needed:
                needed |= body | heads  # (a head's conditions too: what a choice ranges over)
                grew = True
    keep = {id(st) for st, heads, _ in rules if not heads or heads & needed}  # (no head: a constraint)
    return [st for st in stmts if st.ast_type != ast.ASTType.Rule or id(st) in keep]
