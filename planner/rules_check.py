"""Checks of an action file for ``stamp rules check``: each problem with its file:line.

clingo itself reports syntax errors and unbound (unsafe) parameters with their location; on
top of that this module walks the file's syntax tree (``clingo.ast``) and reports a
precondition or effect over an undeclared fluent (``fluent/2``) and a decomposition into an
action that has no ``schema/2``.
"""

from __future__ import annotations

from pathlib import Path

from clingo import ast

from stamp.planner.actions import ACTIONS_FILE, rule_file
from stamp.reasoner.errors import RuleError, SourceLocation
from stamp.reasoner.solver import Session

_FLUENT_HEADS = {"pre": 1, "npre": 1, "add": 1, "del": 1}


def _facts(path: Path) -> tuple[set[tuple[str, int]], set[str], dict[str, int]]:
    s = Session([path], args=["--warn=none"])
    s.ground()
    syms = s.solve_or_raise(shown=False).symbols
    fluents = {(str(x.arguments[0]), x.arguments[1].number) for x in syms if x.match("fluent", 2)}
    schemas = {str(x.arguments[0]) for x in syms if x.match("schema", 2)}
    arity: dict[str, int] = {}
    for x in syms:
        if x.match("param", 3):
            arity[str(x.arguments[0])] = arity.get(str(x.arguments[0]), 0) + 1
    return fluents, schemas, arity


def check_actions(path: str | Path | None = None) -> list[str]:
    """Problems of an action file as ``file:line:col: error: text`` lines (empty: none).

    :raises RuleError: when the file does not parse or ground (clingo's own file:line message)
    """
    p = Path(path) if path else rule_file(ACTIONS_FILE)
    fluents, schemas, arity = _facts(p)
    problems: list[str] = []

    def where(node: ast.AST) -> str:
        loc = node.location.begin
        return str(SourceLocation(loc.filename, loc.line, loc.column))

    def visit(stm: ast.AST) -> None:
        if stm.ast_type != ast.ASTType.Rule or stm.head.ast_type != ast.ASTType.Literal:
            return
        atom = stm.head.atom
        if atom.ast_type != ast.ASTType.SymbolicAtom:
            return
        term = atom.symbol
        if term.ast_type != ast.ASTType.Function:
            return
        args = list(term.arguments)
        if term.name in _FLUENT_HEADS and len(args) == 2 and args[1].ast_type == ast.ASTType.Function:
            f = args[1]
            if (f.name, len(f.arguments)) not in fluents:
                problems.append(f"{where(f)}: error: {term.name} of an unknown fluent {f.name}/{len(f.arguments)} (declare it with fluent/2)")
        if term.name == "action" and len(args) == 2 and args[0].ast_type == ast.ASTType.Function:
            inst, n = args[0], args[0].name
            if n not in schemas:
                problems.append(f"{where(inst)}: error: instances of {n}, which has no schema/2")
            elif arity.get(n, 0) != len(inst.arguments):
                problems.append(
                    f"{where(inst)}: error: {n} takes {len(inst.arguments)} arguments here but param/3 declares {arity.get(n, 0)}"
                )
        if term.name == "decompose" and len(args) == 3 and args[2].ast_type == ast.ASTType.Function:
            b = args[2]
            if b.name not in schemas:
                problems.append(f"{where(b)}: error: decomposes into {b.name}, which is no action (no schema/2)")

    try:
        ast.parse_files([str(p)], visit)
    except RuntimeError as exc:  # already reported by Session above; keep the message
        raise RuleError(f"{p}: does not parse") from exc
    return problems
