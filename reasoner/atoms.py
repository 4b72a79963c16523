"""The ASP predicates that cross into Python, named here once (rules/README.md), and typed views.

No clingo symbol leaves ``reasoner``: atoms travel as their clingo text form (``"goal(graspedBy(
obj_human,obj_cup))"``), and the few places that need structure use :func:`split_atom`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import clingo

# States (outputs of states.lp).
STATES = frozenset(
    {
        "openedHand", "emptyHand", "graspedBy", "inWorkspace", "reachable", "obstruct", "inCont",
        "inContGeneric", "belowOf", "in", "on", "opened", "closed", "ajar", "handExtended", "visible", "sideOf",
    }
)
GOAL = "goal"  # goal(State)
TARGET = "target"  # target(Class, Individual): what a request resolved to
UNMET = "unmet"  # unmet(Class, Reason): why a request found nothing
CONSTRAINT = "constraint"  # constraint(Action, Key, Value)
SUITABLE = "suitable"  # suitable(Drink, Cup)
BOUND = "bound"  # bound(Step, Action, Key, Value)
PLAN = "plan"  # plan(Step, Action, Object): input for binding constraints to a plan
REQUEST = "request"  # request(Kind, Class)
REQUEST_KIND = "request_kind"  # request_kind(Class, Kind): the thing asked for must also be a Kind ("a hot coffee")
REQUEST_PLACE = "request_place"  # request_place(Class, Property, PlaceClass): ... in / on a PlaceClass ("from the fridge")
COMMAND_FACTS = (REQUEST, REQUEST_KIND, REQUEST_PLACE)  # what a command adds to the rules' input


@dataclass(frozen=True)
class BoundConstraint:
    """A social constraint bound to one step of a compound plan (paper: GetConstraints)."""

    step: int  # index into the compound plan (0-based)
    action: str
    key: str
    value: str

    def atom(self) -> str:
        return f"constraint({self.action},{self.key},{self.value})"


def split_atom(text: str) -> tuple[str, list[str]]:
    """``"hold_object(right_hand,obj_cup)"`` -> ``("hold_object", ["right_hand", "obj_cup"])``."""
    sym = clingo.parse_term(text.strip().rstrip("."))
    if sym.type is not clingo.SymbolType.Function:
        return str(sym), []
    return sym.name, [str(a) for a in sym.arguments]


def classify(symbols: Iterable[clingo.Symbol]) -> dict[str, list[str]]:
    """Sort shown symbols into states, goal, constraints, suitable, targets, unmet, bound (each sorted)."""
    out: dict[str, list[str]] = {k: [] for k in ("states", "goal", "constraints", "suitable", "targets", "unmet", "bound", "other")}
    for s in symbols:
        name = s.name if s.type is clingo.SymbolType.Function else ""
        if name == GOAL and len(s.arguments) == 1:
            out["goal"].append(str(s.arguments[0]))
        elif name == CONSTRAINT:
            out["constraints"].append(str(s))
        elif name == SUITABLE:
            out["suitable"].append(str(s))
        elif name == TARGET:
            out["targets"].append(str(s))
        elif name == UNMET:
            out["unmet"].append(str(s))
        elif name == BOUND:
            out["bound"].append(str(s))
        elif name:  # whatever else the rules show is a state: a new state needs no Python (STATES lists the known ones)
            out["states"].append(str(s))
        else:
            out["other"].append(str(s))
    return {k: sorted(v) for k, v in out.items()}


def plan_facts(compound_plan: Sequence[str]) -> list[str]:
    """``plan(Step, Action, Object)`` facts of a compound plan (one per constant argument).

    Each element is an action atom (``"hold_object(right_hand,obj_cup)"``) or an
    ``occurs(Action, T)`` atom of the planner; the step is the element's index.
    """
    facts: list[str] = []
    for i, text in enumerate(compound_plan):
        sym = clingo.parse_term(text.strip().rstrip("."))
        if sym.type is clingo.SymbolType.Function and sym.name == "occurs" and len(sym.arguments) == 2:
            sym = sym.arguments[0]
        if sym.type is not clingo.SymbolType.Function:
            continue
        args = [a for a in sym.arguments if a.type is clingo.SymbolType.Function and not a.arguments]
        if not args:
            facts.append(f"plan({i},{sym.name},none)")
        facts.extend(f"plan({i},{sym.name},{a})" for a in args)
    return facts


def bound_constraints(atoms: Iterable[str]) -> list[BoundConstraint]:
    """``bound(Step, Action, Key, Value)`` atoms as :class:`BoundConstraint`, in step order."""
    out = []
    for text in atoms:
        _, args = split_atom(text)
        out.append(BoundConstraint(int(args[0]), args[1], args[2], args[3]))
    return sorted(out, key=lambda b: (b.step, b.action, b.key, b.value))
