"""``why ATOM``: the rules (file:line, with their comments) and the facts that derive an atom.

Each rule of the inference files whose head has the atom's name and arity is copied into a
probe ``__stamp_why(K, Head, (PositiveBodyAtoms...)) :- Body.`` and solved with the same inputs
as the inference; the probes whose head equals the atom name the rule instances that fire and
the body atoms that made them fire.  Nothing is hard-coded about states, goals or constraints.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import clingo
from clingo import ast

from stamp.reasoner.errors import QueryError, RuleError
from stamp.reasoner.slicing import predicate_names
from stamp.reasoner.solver import parse_fact

_WHY = "__stamp_why"


@dataclass(frozen=True)
class RuleInfo:
    """One rule of a rule file with where it is and what its comment says."""

    file: str
    line: int
    name: str  # head predicate
    arity: int
    text: str  # the rule's source lines
    comment: str  # the comment lines just above it
    probe_head: str
    positives: tuple[str, ...]
    body: str
    uses: tuple[str, ...] = ()  # names of every predicate the body reads (positive, negated, conditions)


@dataclass(frozen=True)
class Reason:
    """One rule instance that derives the atom, with the body atoms and where each came from."""

    rule: RuleInfo
    because: tuple[tuple[str, str], ...]  # (atom, source: "ontology"/"percept"/"context"/"command"/"derived")
    deeper: tuple["Explanation", ...] = ()  # explanations of the derived body atoms (to the depth asked)


@dataclass(frozen=True)
class Explanation:
    atom: str
    source: str  # "derived", "ontology", "percept", "context", "command" or "not in the model"
    reasons: tuple[Reason, ...]

    def format(self, indent: int = 0, full_comment: bool = True) -> str:
        """Readable text: each rule's place and comment, then the facts it used, then deeper reasons."""
        pad = " " * indent
        if not self.reasons:
            if self.source == "not in the model":
                return f"{pad}{self.atom} does not hold (no rule derives it from the current facts)"
            return f"{pad}{self.atom} is a given fact ({self.source})"
        out = [f"{pad}{self.atom} holds because:"]
        for r in self.reasons:
            out.append(f"{pad}  {r.rule.file}:{r.rule.line}")
            comment = r.rule.comment.splitlines()
            out.extend(f"{pad}    {c}" for c in (comment if full_comment else comment[-1:]))
            out.extend(f"{pad}    | {t}" for t in r.rule.text.splitlines())
            for atom, src in r.because:
                out.append(f"{pad}      {atom}  [{src}]")
            for sub in r.deeper:
                out.append(sub.format(indent + 6, full_comment=False))
        return "\n".join(out)


class _NameAnonymous(ast.Transformer):
    """Give each ``_`` its own name so the probe may copy body atoms into its head."""

    def __init__(self) -> None:
        self.n = 0

    def visit_Variable(self, node: ast.AST) -> ast.AST:  # noqa: N802 (clingo's visitor name)
        if node.name == "_":
            self.n += 1
            return node.update(name=f"Anon__{self.n}")
        return node


def _comment_above(lines: list[str], line: int) -> str:
    """The nearest comment block above a rule, within its paragraph (up to the blank line above)."""
    out: list[str] = []
    i = line - 2
    while i >= 0 and lines[i].strip():
        if lines[i].lstrip().startswith("%"):
            out.append(lines[i].strip())
        elif out:  # the block ended: a rule line above the comment
            break
        i -= 1
    return "\n".join(reversed(out))


def _shown_path(path: Path) -> str:
    """The path relative to the working directory when it lies below it (shorter to read)."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def rules_of(files: Sequence[Path]) -> list[RuleInfo]:
    """Every normal rule (single atom head) of the files, with location and comment."""
    infos: list[RuleInfo] = []
    for path in files:
        stmts: list[ast.AST] = []
        try:
            ast.parse_files([str(path)], stmts.append, logger=lambda _c, _t: None)
        except RuntimeError as exc:
            raise RuleError(f"{path}: does not parse (run `stamp rules check`)") from exc
        lines = path.read_text(encoding="utf-8").splitlines()
        for st in stmts:
            if st.ast_type != ast.ASTType.Rule or st.head.ast_type != ast.ASTType.Literal:
                continue
            atom = st.head.atom
            if atom.ast_type != ast.ASTType.SymbolicAtom or not st.body:
                continue
            term = atom.symbol
            if term.ast_type != ast.ASTType.Function:
                continue
            # Name the `_` of positive literals only: under `not` they must stay anonymous (safety).
            namer = _NameAnonymous()
            st = st.update(body=[namer(lit) if lit.ast_type == ast.ASTType.Literal and lit.sign == ast.Sign.NoSign else lit
                                 for lit in st.body])
            positives = tuple(
                str(lit.atom.symbol)
                for lit in st.body
                if lit.ast_type == ast.ASTType.Literal and lit.sign == ast.Sign.NoSign
                and lit.atom.ast_type == ast.ASTType.SymbolicAtom
            )
            begin, end = st.location.begin.line, st.location.end.line
            uses = predicate_names(list(st.body))
            infos.append(
                RuleInfo(
                    _shown_path(path), begin, term.name, len(term.arguments), "\n".join(lines[begin - 1 : end]),
                    _comment_above(lines, begin), str(term), positives, ", ".join(str(b) for b in st.body),
                    tuple(sorted(uses)),
                )
            )
    return infos


def inputs_reached(rules: Sequence[RuleInfo], name: str, inputs: Sequence[str]) -> list[str]:
    """Which of ``inputs`` (predicate names) the predicate ``name`` depends on through the rules.

    Follows every body atom, negated ones too: ``goal/1`` depends on ``request/2`` through
    ``target/2`` and ``candidate/2``.  Used to say that an atom needs a command to hold.
    """
    heads: dict[str, set[str]] = {}
    for r in rules:
        heads.setdefault(r.name, set()).update(r.uses)
    seen, todo = {name}, [name]
    while todo:
        for used in heads.get(todo.pop(), ()):
            if used not in seen:
                seen.add(used)
                todo.append(used)
    return [i for i in inputs if i in seen]


def probe_program(rules: Sequence[RuleInfo]) -> str:
    """One probe rule per rule: ``__stamp_why(K, Head, (PositiveBody...)) :- Body.``"""
    lines = []
    for k, r in enumerate(rules):
        body_terms = "(" + ",".join(r.positives) + ("," if len(r.positives) == 1 else "") + ")" if r.positives else "()"
        lines.append(f"{_WHY}({k},{r.probe_head},{body_terms}) :- {r.body}.")
    return "\n".join(lines) + f"\n#show {_WHY}/3.\n"


def explain_from_model(atom: str, model_atoms: set[str], rules: list[RuleInfo], probes: Sequence[clingo.Symbol],
                       sources: dict[str, str], depth: int = 1) -> Explanation:
    """Assemble an explanation from solved probe atoms, following derived body atoms ``depth`` levels."""
    index: dict[str, list[tuple[RuleInfo, tuple[str, ...]]]] = {}
    for sym in probes:
        if sym.name == _WHY and len(sym.arguments) == 3:
            index.setdefault(str(sym.arguments[1]), []).append(
                (rules[sym.arguments[0].number], tuple(str(b) for b in sym.arguments[2].arguments)))

    def build(target: str, level: int, seen: frozenset[str]) -> Explanation:
        found = {(r.file, r.line, body): (r, body) for r, body in index.get(target, [])}
        reasons = []
        for key in sorted(found):
            rule, body = found[key]
            because = tuple((b, sources.get(b, "derived")) for b in body)
            deeper: tuple[Explanation, ...] = ()
            if level < depth:
                deeper = tuple(build(b, level + 1, seen | {target}) for b, src in because
                               if src == "derived" and b not in seen and b != target and b in index)
            reasons.append(Reason(rule, because, deeper))
        if target not in model_atoms:
            source = "not in the model"
        elif reasons:
            source = "derived"
        else:
            source = sources.get(target, "derived")
        return Explanation(target, source, tuple(reasons))

    return build(str(parse_fact(atom)), 1, frozenset())


def check_ground(atom: str) -> str:
    """The atom in clingo text form; a pattern with variables is refused with a hint."""
    try:
        return str(parse_fact(atom))
    except Exception as exc:
        raise QueryError(f"why needs a ground atom such as goal(graspedBy(obj_human,obj_cup)): {exc}") from exc
