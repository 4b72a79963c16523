"""Queries for researchers: SPARQL over the ontology, ASP atom patterns over an inferred model.

Both report a malformed query with its position (:class:`QueryError`) so a shell can go on.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Sequence

import clingo
from clingo import ast

from stamp.reasoner.errors import QueryError, RuleError
from stamp.reasoner.kb import KB, PREFIXES
from stamp.reasoner.solver import Session

_ANS = "__stamp_answer"


@dataclass(frozen=True)
class Table:
    """A query answer: column names and rows of strings."""

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def format(self) -> str:
        """A plain text table (``yes``/``no`` for a query without variables)."""
        if not self.columns:
            return "yes" if self.rows else "no"
        if not self.rows:
            return "(no answers)"
        widths = [max(len(c), *(len(r[i]) for r in self.rows)) for i, c in enumerate(self.columns)]
        line = "  ".join(c.ljust(w) for c, w in zip(self.columns, widths)).rstrip()
        sep = "  ".join("-" * w for w in widths)
        body = ["  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in self.rows]
        return "\n".join([line, sep, *body])


def _shorten(term: Any) -> str:
    s = str(term)
    for name, ns in PREFIXES.items():
        if s.startswith(ns):
            return f"{name}:{s[len(ns):]}"
    return s


def prefix_header() -> str:
    """The predefined prefixes as SPARQL ``PREFIX`` lines (for display)."""
    return "\n".join(f"PREFIX {k}: <{v}>" for k, v in PREFIXES.items())


def sparql(kb: KB, text: str) -> Table:
    """Run a SPARQL query with the project's prefixes predefined.

    :raises QueryError: a syntax error, with line and column in the query text
    """
    from rdflib.plugins.sparql import prepareQuery

    try:
        q = prepareQuery(text, initNs=PREFIXES)
    except Exception as exc:  # pyparsing.ParseException carries lineno/col
        line, col = getattr(exc, "lineno", None), getattr(exc, "col", None)
        where = f"line {line}, column {col}" if line is not None else "somewhere"
        msg = getattr(exc, "msg", None) or str(exc).splitlines()[0]
        raise QueryError(f"SPARQL syntax error at {where}: {msg}") from exc
    try:
        result = kb.sparql_graph.query(q)
    except Exception as exc:  # evaluation errors (unknown function, type errors)
        raise QueryError(f"SPARQL query failed: {exc}") from exc
    if result.type == "ASK":
        return Table((), ((),) if result.askAnswer else ())
    cols = tuple(str(v) for v in (result.vars or ()))
    rows = sorted(tuple("" if v is None else _shorten(v) for v in row) for row in result)
    return Table(cols, tuple(rows))


class _Variables(ast.Transformer):
    def __init__(self) -> None:
        self.names: list[str] = []

    def visit_Variable(self, node: ast.AST) -> ast.AST:  # noqa: N802 (clingo's visitor name)
        if node.name != "_" and node.name not in self.names:
            self.names.append(node.name)
        return node


def parse_pattern(query: str) -> tuple[str, list[str]]:
    """Check an ASP query (``"graspedBy(H,O)"``, or literals separated by commas).

    :returns: the rule that collects the answers, and the query's variables in order
    :raises QueryError: a syntax error, with its column in the query
    """
    q = query.strip().rstrip(".")
    if not q:
        raise QueryError("empty query: give an atom such as graspedBy(H,O)")
    prefix = f"{_ANS} :- "
    messages: list[str] = []
    stmts: list[ast.AST] = []

    def log(_code: clingo.MessageCode, text: str) -> None:
        messages.append(text)

    try:
        ast.parse_string(prefix + q + ".", stmts.append, logger=log)
    except RuntimeError:
        text = messages[0] if messages else "syntax error"
        m = re.match(r"<string>:\d+:(\d+)(?:-\d+)?:\s*(?:error:\s*)?(.*)", text.strip(), re.DOTALL)
        if m:
            col = max(1, int(m[1]) - len(prefix))
            raise QueryError(f"query {q!r}, column {col}: {m[2].strip()}") from None
        raise QueryError(f"query {q!r}: {text.strip()}") from None
    finder = _Variables()
    for st in stmts:
        finder(st)
    head = f"{_ANS}({','.join(finder.names)})" if finder.names else _ANS
    return f"{head} :- {q}.", finder.names


def ask(model: Sequence[str], query: str) -> Table:
    """Answer an ASP query over the atoms of a model (each variable a column, rows sorted)."""
    rule, names = parse_pattern(query)
    s = Session()
    s.add_facts(model)
    try:
        s.add(rule + f"\n#show {_ANS}/{len(names)}.")
        s.ground()
    except RuleError as exc:  # e.g. an unsafe variable under negation
        raise QueryError(f"query {query.strip()!r}: {exc}") from exc
    res = s.solve()
    rows = []
    for sym in res.symbols:
        if sym.name == _ANS:
            rows.append(tuple(str(a) for a in sym.arguments))
    return Table(tuple(names), tuple(sorted(set(rows))))
