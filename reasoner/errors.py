"""The error tree of stamp: every user-facing failure is a StampError with a readable message.

The CLI prints ``str(error)`` and exits 2 (bad input) unless ``--debug`` asks for the traceback.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence


@dataclass(frozen=True)
class SourceLocation:
    file: str
    line: int
    column: int = 0

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}" if self.column else f"{self.file}:{self.line}"


class StampError(Exception):
    """Base of every error stamp reports to its user (exit status 2 on the command line)."""

    exit_status = 2


class KBError(StampError):
    """The ontology or a scene file is missing, malformed or inconsistent."""


class RuleError(StampError):
    """A rule file does not parse or ground, or the program is unsatisfiable."""

    def __init__(self, message: str, messages: Sequence[object] = ()) -> None:
        super().__init__(message)
        self.messages = list(messages)


class CommandError(StampError):
    """A request the robot cannot understand (unknown words, empty command)."""


class ScenarioError(StampError):
    """A scenario file is malformed."""


class AssetError(StampError):
    """A model file (URDF, mesh) is missing or cannot be loaded."""


class QueryError(StampError):
    """A SPARQL or ASP query does not parse."""


class FactError(StampError):
    """A fact (percept, context or query atom) is not a well-formed ground atom."""


class GoalError(StampError):
    """Goal inference found nothing in the scene that matches the request (the robot goes to Standby).

    Exit status 1: the task failed with a reason, the input itself was well formed.
    """

    exit_status = 1
