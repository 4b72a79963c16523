"""`stamp kb check` and `stamp rules check`: consistency and the project's own conventions."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import rdflib
from rdflib.namespace import RDF

from stamp.reasoner.errors import KBError, RuleError
from stamp.reasoner.facts import class_constant, class_local, individual_constant, translate
from stamp.reasoner.kb import STAMP, check_consistency, load_kb, parse_files, scene_names
from stamp.reasoner.solver import Session, SolverMessage

REQUIRED_RULES = ("states.lp", "goals.lp", "social.lp")
POSE_KEYS = ("posX", "posY", "posZ")


@dataclass
class Report:
    """What a check found: problems make it fail, notes are for information."""

    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def format(self) -> str:
        lines = [f"ok: {n}" for n in self.notes] + [f"problem: {p}" for p in self.problems]
        lines.append("all checks passed" if self.ok else f"{len(self.problems)} problem(s)")
        return "\n".join(lines)


def _scene_subjects(path: Path) -> set[str]:
    g = rdflib.Graph()
    g.parse(str(path), format="turtle")
    return {str(s)[len(STAMP) :] for s in g.subjects() if isinstance(s, rdflib.URIRef) and s.startswith(STAMP)}


def check_kb(kb_dir: Path, scenes: list[str] | None = None, reasoner: bool = True) -> Report:
    """Check the ontology folder: it loads, is consistent (HermiT), and follows kb/README.md.

    :param scenes: the scenes to check (default: all of ``kb/scenes``)
    :param reasoner: run HermiT (needs Java; skipped with a note when missing)
    """
    rep = Report()
    names = scene_names(kb_dir) if scenes is None else scenes
    if not names:
        rep.notes.append(f"no scenes in {kb_dir / 'scenes'}: checking the core ontology alone")
    try:
        tbox = parse_files([kb_dir / "stamp.ttl"])
    except KBError as exc:
        rep.problems.append(str(exc))
        return rep
    for c in tbox.subjects(RDF.type, rdflib.OWL.Class):
        if isinstance(c, rdflib.URIRef) and c.startswith(STAMP):
            local = str(c)[len(STAMP) :]
            if class_local(class_constant(local)) != local:
                rep.problems.append(f"class {local}: its ASP name {class_constant(local)} does not map back (use CamelCase)")
    for scene in names or [None]:
        label = scene or "(core)"
        try:
            kb = load_kb(kb_dir, scene)
        except KBError as exc:
            rep.problems.append(str(exc))
            continue
        rep.notes.append(f"{label}: {len(kb.graph)} triples from {', '.join(p.name for p in kb.files)} loaded in {kb.load_s:.2f} s")
        if reasoner:
            consistent, msg = check_consistency(kb)
            (rep.notes if consistent else rep.problems).append(f"{label}: {msg}")
        rep.problems.extend(f"{label}: {u}" for u in undeclared_terms(kb.graph))
        tr = translate(kb.graph)
        facts = set(tr.facts)
        for fact in tr.facts:
            if fact.startswith("hasAffordance("):
                aff = fact[len("hasAffordance(") : -1].split(",", 1)[1]
                if not any(f.startswith(f"box({aff},") for f in tr.by_subject.get(aff, ())):
                    rep.problems.append(f"{label}: affordance {aff} has no box (boxX.. boxSizeZ)")
                if not any(f.startswith(f"isa({aff},") and f.endswith("_affordance)") for f in tr.by_subject.get(aff, ())):
                    rep.problems.append(f"{label}: affordance {aff} has no class under stamp:Affordance")
        if scene is None:
            continue
        for local in sorted(_scene_subjects(kb_dir / "scenes" / f"{scene}.ttl")):
            ic = individual_constant(local)
            if ic.startswith('"'):
                rep.problems.append(f"{scene}: individual {local!r} is no ASP constant (start with a lower-case letter)")
            about = tr.by_subject.get(ic, ())
            if not any(f.startswith(f"isa({ic},") for f in about):
                rep.problems.append(f"{scene}: {local} has no class")
                continue
            physical = f"isa({ic},object)" in facts or f"isa({ic},person)" in facts
            if physical:
                missing = [k for k in POSE_KEYS if not any(f.startswith(f"{k}({ic},") for f in about)]
                if missing:
                    rep.problems.append(f"{scene}: {local} has no pose ({', '.join(missing)} missing)")
    return rep


def undeclared_terms(g: rdflib.Graph) -> list[str]:
    """stamp: properties and classes used but never declared (typos the translation would hide)."""
    props = {p for kind in (rdflib.OWL.ObjectProperty, rdflib.OWL.DatatypeProperty, rdflib.OWL.AnnotationProperty)
             for p in g.subjects(RDF.type, kind)}
    classes = set(g.subjects(RDF.type, rdflib.OWL.Class))
    out = set()
    for s_, p, o in g:
        if isinstance(p, rdflib.URIRef) and p.startswith(STAMP) and p not in props:
            out.add(f"property stamp:{str(p)[len(STAMP):]} is used but not declared")
        if p == RDF.type and isinstance(o, rdflib.URIRef) and o.startswith(STAMP) and o not in classes:
            out.add(f"class stamp:{str(o)[len(STAMP):]} is used but not declared")
    return sorted(out)


def check_rules(rules_dir: Path) -> tuple[Report, list[SolverMessage]]:
    """Load and ground every ``*.lp`` of a rule folder on no facts; report errors and warnings.

    :returns: the report and the located warnings (``AtomUndefined`` catches predicate typos)
    """
    rep = Report()
    if not rules_dir.is_dir():
        rep.problems.append(f"{rules_dir}: no such rule folder")
        return rep, []
    for name in REQUIRED_RULES:
        if not (rules_dir / name).is_file():
            rep.problems.append(f"{rules_dir / name}: rule file missing")
    files = sorted(rules_dir.glob("*.lp"))
    warnings: list[SolverMessage] = []
    for path in files:
        head = path.read_text(encoding="utf-8").lstrip()
        if not head.startswith("%"):
            rep.problems.append(f"{path}: no header comment (inputs and outputs)")
    try:
        s = Session(files)
        # Ground every part the files declare (#program step(t) with t = 1), not just base.
        parts = sorted(_program_parts(files))
        s.ground([(name, [1] * arity) for name, arity in parts])
        warnings = s.warnings
        rep.notes.append(
            f"{len(files)} rule files load and ground ({', '.join(f'{n}/{a}' for n, a in parts)}): {', '.join(p.name for p in files)}"
        )
    except RuleError as exc:
        rep.problems.append(str(exc))
    return rep, warnings


def _program_parts(files: list[Path]) -> set[tuple[str, int]]:
    from clingo import ast

    parts = {("base", 0)}

    def note(st: ast.AST) -> None:
        if st.ast_type == ast.ASTType.Program:
            parts.add((st.name, len(st.parameters)))

    ast.parse_files([str(f) for f in files], note, logger=lambda _c, _t: None)
    return parts
