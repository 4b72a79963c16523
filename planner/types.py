"""Plain data of the task planner: action steps, plans and planning results.

Atoms travel as their clingo text form (``hold_object(right_hand,obj_mug,obj_table)``); no
``clingo.Symbol`` leaves ``stamp.planner.task`` / ``stamp.planner.actions``.  The result of planning is a value
(:class:`PlanResult`), also when there is no plan: "proved impossible" and "a limit was hit" are
different statuses, as in unified-planning's ``PlanGenerationResultStatus``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Mapping


class PlanStatus(enum.Enum):
    """How a planning call ended."""

    SOLVED = "solved"  # a shortest plan was found
    UNSOLVABLE_PROVEN = "unsolvable_proven"  # no plan exists at any horizon (relaxed reachability proves it)
    UNSOLVABLE_INCOMPLETELY = "unsolvable_incompletely"  # no plan within the limits (horizon, time, memory)


@dataclass(frozen=True)
class Action:
    """One ground action: its name and arguments (constants in clingo text form)."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({','.join(self.args)})" if self.args else self.name

    @staticmethod
    def parse(text: str) -> "Action":
        """``"hold_object(right_hand,obj_mug,obj_table)"`` -> ``Action("hold_object", (...))``."""
        from stamp.planner.actions import split_atom  # late: actions imports clingo

        name, args = split_atom(text)
        return Action(name, args)


@dataclass(frozen=True)
class Step:
    """A planned compound (or plannable primitive) action at a 1-based position of the plan."""

    index: int
    action: Action

    def __str__(self) -> str:
        return f"{self.index}: {self.action}"


@dataclass(frozen=True)
class TaskPlan:
    """A sequence of planned actions over the initial states, reaching the goal atoms."""

    steps: tuple[Step, ...]
    init: tuple[str, ...] = ()  # the states it starts from
    goal: tuple[str, ...] = ()
    facts: tuple[str, ...] = ()  # the static facts it was planned with (isa/2, suitable/2, ...)

    @property
    def actions(self) -> tuple[Action, ...]:
        return tuple(s.action for s in self.steps)

    def __len__(self) -> int:
        return len(self.steps)

    def as_strings(self) -> list[str]:
        return [str(s.action) for s in self.steps]


@dataclass(frozen=True)
class PrimitiveStep:
    """One primitive action of the decoded plan, with the behavior module that plans its motion.

    ``compound`` is the planned action it came from (``step`` its 1-based index), ``path`` the
    chain of actions from that planned action down to this primitive, ``constraints`` the social
    constraints it inherited as ``(key, value)`` pairs.
    """

    name: str
    args: tuple[str, ...]
    behavior: str
    constraints: tuple[tuple[str, str], ...] = ()
    step: int = 0
    compound: str = ""
    path: tuple[str, ...] = ()
    # preconditions and effects over observable fluents (CheckPrecondition / CheckEffect)
    pre: tuple[str, ...] = ()
    npre: tuple[str, ...] = ()
    add: tuple[str, ...] = ()
    delete: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({','.join(self.args)})"

    def as_dict(self) -> dict[str, Any]:
        return {
            "action": str(self),
            "name": self.name,
            "args": list(self.args),
            "behavior": self.behavior,
            "constraints": [{"key": k, "value": v} for k, v in self.constraints],
            "step": self.step,
            "compound": self.compound,
            "pre": list(self.pre),
            "pre_not": list(self.npre),
            "add": list(self.add),
            "delete": list(self.delete),
        }


@dataclass(frozen=True)
class PlanResult:
    """What a planning call returned: status, the plan (if solved), messages and statistics."""

    status: PlanStatus
    plan: TaskPlan | None = None
    messages: tuple[str, ...] = ()
    stats: Mapping[str, float] = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def reason(self) -> str:
        """A one-line explanation (for TaskRetry / Standby)."""
        return "; ".join(self.messages) if self.messages else self.status.value
