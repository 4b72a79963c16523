"""The symbolic half of the state machine, written once: reasoning + task planning + GetConstraints + DecodePlan.

``plan_command`` is ``stamp plan`` (and a symbolic scenario): the knowledge manager's states, goal
and constraints for a command on given percepts, the task plan, the constraints bound to its steps
(GetConstraints) and its primitive sequence (DecodePlan). The runtime's ports
(:mod:`stamp.planner.app.runtime`) call the same three steps inside the state machine.
"""

from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from stamp.planner.decompose import decompose
from stamp.planner.task import Limits, TaskPlanner
from stamp.planner.types import PrimitiveStep, TaskPlan

PerceptSource = Callable[[str], Sequence[str]]


def planning_inputs(inf: Any, feedback: Sequence[str] = ()) -> tuple[list[str], list[str], list[str]]:
    """The task planner's (init, goal, facts) from an inference (and what failed earlier: ``failed/4``)."""
    facts = [*inf.facts, *inf.suitable, *inf.context, *feedback]
    return list(inf.states), list(inf.goal), facts


def get_constraints(km: Any, inf: Any, compound: Sequence[str]) -> list[str]:
    """GetConstraints: the inferred constraints bound to the plan's steps, as ``bound/4`` atoms."""
    return [f"bound({b.step + 1},{b.action},{b.key},{b.value})" for b in km.constraints_for_plan(inf, list(compound))]


def decode_plan(plan: TaskPlan, constraints: Sequence[str], bound: Sequence[str], rules: str | None = None) -> list[PrimitiveStep]:
    """DecodePlan: the compound plan's primitive sequence under its constraints and bound constraints."""
    return decompose(plan, [*constraints, *bound], rules)


def plan_command(
    command: str, scene: str, context: Sequence[str] = (), *, percepts: PerceptSource,
    kb: str | None = None, rules: str | None = None, limits: Limits = Limits(), km: Any = None,
) -> dict[str, Any]:
    """Reasoning + task planning + decomposition of one command; the DESIGN.md JSON object."""
    from stamp.reasoner.knowledge import KnowledgeManager

    km = km if km is not None else KnowledgeManager(kb, rules)
    t0 = time.perf_counter()
    inf = km.infer(command, scene, percepts(scene), list(context))
    t1 = time.perf_counter()
    init, goal, facts = planning_inputs(inf)
    result = TaskPlanner(rules, limits).plan(init, goal, facts)
    t2 = time.perf_counter()
    out: dict[str, Any] = {
        "command": command, "scene": scene, "context": list(inf.context), "requests": list(inf.requests),
        "ignored": list(inf.ignored), "goal": list(inf.goal),
        "states": list(inf.states), "constraints": list(inf.constraints), "status": result.status.value,
        "messages": list(result.messages), "compound_plan": [], "primitive_plan": [],
        "timings": {"knowledge_reasoning": inf.timings.get("knowledge_reasoning", t1 - t0), "task_planning": t2 - t1,
                    "ontology_load": inf.timings.get("ontology_load_s", 0.0)},
    }
    if result.plan is not None and result.plan.steps:
        compound = result.plan.as_strings()
        bound = get_constraints(km, inf, compound)
        out["compound_plan"] = compound
        out["bound_constraints"] = bound
        out["primitive_plan"] = [p.as_dict() for p in decode_plan(result.plan, inf.constraints, bound, rules)]
    return out
