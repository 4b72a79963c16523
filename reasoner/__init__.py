"""stamp's knowledge manager: ontology (owlready2 + rdflib), ASP inference (clingo), commands, shell.

Public entry points: :class:`reasoner.solver.Session` (clingo runner) and
:class:`reasoner.knowledge.KnowledgeManager` (commands -> states, goal, social constraints).
``KnowledgeManager`` is imported lazily so that ``from reasoner.solver import Session`` does not
pay for owlready2.
"""

from __future__ import annotations

from typing import Any

from reasoner.errors import RuleError, StampError
from reasoner.solver import Session, SolveResult, SolverMessage

__all__ = ["Session", "SolveResult", "SolverMessage", "RuleError", "StampError", "KnowledgeManager"]


def __getattr__(name: str) -> Any:
    if name == "KnowledgeManager":
        from reasoner.knowledge import KnowledgeManager

        return KnowledgeManager
    raise AttributeError(name)
