"""stamp's knowledge manager: ontology (owlready2 + rdflib), ASP inference (clingo), commands, shell.

Public entry points: :class:`stamp.reasoner.solver.Session` (clingo runner) and
:class:`stamp.reasoner.knowledge.KnowledgeManager` (commands -> states, goal, social constraints).
``KnowledgeManager`` is imported lazily so that ``from stamp.reasoner.solver import Session`` does not
pay for owlready2.
"""

from __future__ import annotations

from typing import Any

from stamp.reasoner.errors import RuleError, StampError
from stamp.reasoner.solver import Session, SolveResult, SolverMessage

__all__ = ["Session", "SolveResult", "SolverMessage", "RuleError", "StampError", "KnowledgeManager"]


def __getattr__(name: str) -> Any:
    if name == "KnowledgeManager":
        from stamp.reasoner.knowledge import KnowledgeManager

        return KnowledgeManager
    raise AttributeError(name)
