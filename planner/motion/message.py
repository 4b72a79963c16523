"""The behavior message (the paper's Figure 6) and the function that builds it from a primitive step.

A message is plain, frozen data: the action, the robot group, the current and goal positions, the
target object with its 6D pose, box and affordances, the static and dynamic obstacles, and the
social constraints that changed any of these. It is built from a primitive action's name and
arguments, its inherited constraints and a :class:`WorldView` (what perception says, world frame),
never from the simulator itself, so the state machine can build, log and replay it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

from stamp.planner.motion.library import behavior_of
from stamp.sim.types import AffordanceMsg, ObjectMsg, Pose6D, Vec3, WorldView

__all__ = ["AffordanceMsg", "ObjectMsg", "Pose6D", "WorldView", "BehaviorMessage", "build_message", "parse_constraints"]

ROBOT_HANDS = ("left_hand", "right_hand")
HELD_OFF_CENTRE = 0.12  # m: an object held this far (horizontally) from its frame is held at its edge (a tray by a handle)
# robot groups a message may name: single arms, both arms, optionally with the waist, or the base
ROBOT_GROUPS = ("left_arm", "right_arm", "dual_arm", "left_arm_waist", "right_arm_waist", "dual_arm_waist", "base")


@dataclass(frozen=True)
class BehaviorMessage:
    """Input of one behavior module (paper Figure 6)."""

    action: str  # the primitive action, e.g. approach_arm
    behavior: str  # the behavior module, e.g. ApproachToObject
    robot_group: str  # one of ROBOT_GROUPS
    hand: str | None  # the acting hand (the first of both for dual_arm)
    current_position: Pose6D | None  # end-effector (or base) pose now
    goal_position: Pose6D | None  # where the motion should end (None: the behavior derives it)
    goal_name: str = ""  # what the goal is: a person, person_hand, person_reach (a held-out hand), an object, a place
    goal_object: str = ""  # the individual the goal belongs to (the person whose hand it is)
    target_object: ObjectMsg | None = None
    target_affordance: str = ""  # the affordance kind a constraint names (wrap, grasp, ...)
    destination: ObjectMsg | None = None  # a second object: container to pour/put into, support
    held_object: str = ""  # what the acting hand holds now
    static_objects: tuple[ObjectMsg, ...] = ()
    dynamic_objects: tuple[ObjectMsg, ...] = ()
    constraints: tuple[tuple[str, str], ...] = ()  # (key, value) applied to this message
    args: tuple[str, ...] = ()
    # driving to a person: where their hands go when held out (a handover follows); handing over to a held-out
    # hand: the points the receiving hand can reach along its arm's sweep, held out first
    person_reach: tuple[Vec3, ...] = ()
    # what the action library says the primitive makes true and false (observable atoms): what its motion must achieve
    effects_add: tuple[str, ...] = ()
    effects_del: tuple[str, ...] = ()
    # the messages of the primitives that follow it (up to the next base move): a base move looks ahead at them
    then: tuple["BehaviorMessage", ...] = ()
    # base stances (x, y) the rules say not to take again (an arm motion found no way from there)
    avoid_stances: tuple[tuple[float, float], ...] = ()
    # a handover to a person: each of the person's hands' sweep (held out first), whichever side takes it
    person_arcs: tuple[tuple[Vec3, ...], ...] = ()
    # motions of this primitive carried out before whose effect was not perceived (their details): draw others
    tried: tuple[Mapping[str, Any], ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """A JSON-friendly summary for traces."""
        def obj(o: ObjectMsg | None) -> Any:
            return None if o is None else {"name": o.name, "xyz": o.pose.xyz, "rpy": o.pose.rpy,
                                           "affordances": [a.name for a in o.affordances]}

        return {
            "action": self.action, "behavior": self.behavior, "robot_group": self.robot_group, "hand": self.hand,
            "current_position": None if self.current_position is None else self.current_position.xyz,
            "goal_position": None if self.goal_position is None else self.goal_position.xyz,
            "goal_name": self.goal_name, "goal_object": self.goal_object, "target_object": obj(self.target_object),
            "target_affordance": self.target_affordance, "destination": obj(self.destination),
            "held_object": self.held_object, "static_objects": [o.name for o in self.static_objects],
            "dynamic_objects": [o.name for o in self.dynamic_objects],
            "constraints": [list(c) for c in self.constraints], "args": list(self.args),
            "person_reach": [list(p) for p in self.person_reach],
            "effects_add": list(self.effects_add), "effects_del": list(self.effects_del),
            "then": [m.action for m in self.then],
        }


_CONSTRAINT = re.compile(r"^\s*constraint\(\s*(\w+)\s*,\s*(\w+)\s*,\s*(\w+)\s*\)\s*$")
_STANCE = re.compile(r"^s\((-?\d+),(-?\d+)\)$")


def parse_constraints(constraints: Sequence[tuple[str, str] | str]) -> tuple[tuple[str, str], ...]:
    """Accept ``(key, value)`` pairs or ``constraint(Action,Key,Value)`` atom strings."""
    out = []
    for c in constraints:
        if isinstance(c, str):
            m = _CONSTRAINT.match(c)
            if not m:
                raise ValueError(f"not a constraint atom: {c!r}")
            out.append((m.group(2), m.group(3)))
        else:
            out.append((str(c[0]), str(c[1])))
    return tuple(out)


def _group_for(hand: str | None, dual: bool) -> str:
    if dual:
        return "dual_arm"
    return "right_arm" if hand == "right_hand" else "left_arm"


def free_handle(obj: ObjectMsg, tool: Sequence[float]) -> Any:
    """The centre (numpy array) of ``obj``'s grasp part farthest from the tool, if the hand holds the object
    far from its frame (a tray by one of its handles): the part left for the person to take; else None."""
    import numpy as np

    handles = [np.asarray(a.pose.xyz) for a in obj.affordances if a.kind == "grasp"]
    if not handles or math.dist(tool[:2], obj.pose.xyz[:2]) <= HELD_OFF_CENTRE:
        return None
    far = max(handles, key=lambda h: math.dist(h, tool))
    return far if math.dist(far, tool) > 2 * HELD_OFF_CENTRE else None


def _nearer_side(world_view: WorldView, person: str, held: str = "", hand: str = "") -> str:
    """The side of ``person`` whose held-out hand point is nearer what the robot holds (its free handle, if
    held by another) -- else nearer the robot base."""
    bx, by = world_view.base[0], world_view.base[1]
    if held in world_view.objects:
        bx, by = world_view.objects[held].pose.xyz[:2]
        tool = world_view.tools.get(hand)
        free = free_handle(world_view.objects[held], tool.xyz) if tool is not None else None
        if free is not None:  # a tray held by one handle: the person takes the other
            bx, by = float(free[0]), float(free[1])
    sides = world_view.person_reach[person]
    return min(sorted(sides), key=lambda s: (sides[s][0] - bx) ** 2 + (sides[s][1] - by) ** 2)


def _nearer_reach(world_view: WorldView, person: str, held: str = "", hand: str = "") -> Vec3:
    """The held-out hand point of ``person`` on the side nearer what the robot holds (else the robot base)."""
    return tuple(world_view.person_reach[person][_nearer_side(world_view, person, held, hand)])  # type: ignore[return-value]


def build_message(
    primitive_name: str,
    args: Sequence[str],
    constraints: Sequence[tuple[str, str] | str],
    world_view: WorldView,
    behavior: str = "",
    effects: tuple[Sequence[str], Sequence[str]] = ((), ()),
) -> BehaviorMessage:
    """Fill a behavior message from a primitive step and perception, then apply its constraints.

    Arguments are read by what they name (a robot hand, a perceived object, a person), not by
    position: the first object is the target, a second one the destination. Constraints then
    override: ``affordance`` sets the part to use, ``robot_group`` the arms, ``goal_position``
    ``person_hand`` the goal (the person's extended hand; without it a transfer goes to the point
    the person's nearer hand reaches when held out), ``target_object`` the object acted on
    (the receiving container for pouring, the carried object for transfer).

    :param primitive_name: e.g. ``approach_arm``.
    :param args: its arguments as atoms' text (``left_hand``, ``obj_mug``, ``obj_human``).
    :param constraints: inherited ``(key, value)`` pairs (or ``constraint(A,K,V)`` strings).
    :param world_view: perception in the world frame.
    :param behavior: the behavior module (default: the one the project's action library names, ``behavior/2``).
    :param effects: the primitive's observable effects (atoms it adds, atoms it deletes).
    """
    cons = parse_constraints(constraints)
    objs = world_view.objects
    hand = next((a for a in args if a in ROBOT_HANDS), None)
    people = set(world_view.person_hands) | {a for a in args if a in world_view.extended}
    base_move = primitive_name in ("move_base", "approach_base")
    named = [a for a in args if a in objs and (base_move or a not in people)]  # the base may go to a person
    target = objs[named[0]] if named else None
    destination = objs[named[1]] if len(named) > 1 else None
    person = next((a for a in args if a in people), "")
    applied: list[tuple[str, str]] = []
    avoid: list[tuple[float, float]] = []
    affordance = ""
    dual = False
    goal_name = person
    goal: Any = None
    for key, value in cons:
        if key == "affordance":
            affordance = value
        elif key == "robot_group":
            dual = value.startswith("dual")
        elif key == "goal_position":
            goal_name = value
        elif key == "avoid_stance" and _STANCE.match(value.replace(" ", "")):
            m = _STANCE.match(value.replace(" ", ""))
            avoid.append((int(m.group(1)) / 1000.0, int(m.group(2)) / 1000.0))  # type: ignore[union-attr]
        elif key == "target_object" and value in objs:
            if primitive_name.startswith("pour"):  # pour into it; what is poured is what the hand holds
                destination = objs[value]
            else:
                target = objs[value]
        else:
            continue
        applied.append((key, value))
    if hand is None:
        hand = next((h for h, o in world_view.holding.items() if target is not None and o == target.name), None)
    if hand is None and not base_move:
        hand = "left_hand"
    held = world_view.holding.get(hand or "", "")
    if primitive_name.startswith("transfer") and held and target is not None and target.name != held:
        target = objs.get(held, target)  # what is carried is what the hand holds
    goal_object = person
    reach: tuple[Vec3, ...] = ()
    arcs: tuple[tuple[Vec3, ...], ...] = ()
    if goal_name == "person_hand":
        p = person or next(iter(world_view.extended), "")
        goal_object = p
        side = world_view.extended.get(p)
        if side and p in world_view.person_hands and side in world_view.person_hands[p]:
            goal = Pose6D(tuple(world_view.person_hands[p][side]))  # type: ignore[arg-type]
    elif primitive_name.startswith("transfer") and world_view.person_reach.get(person):
        goal_name, goal = "person_reach", Pose6D(_nearer_reach(world_view, person, held, hand or ""))  # where the nearer hand reaches
        reach = tuple(world_view.person_arc.get(person, {}).get(_nearer_side(world_view, person, held, hand or ""), ()))
        arcs = tuple(tuple(pts) for _, pts in sorted(world_view.person_arc.get(person, {}).items()))
    elif person and person in objs:
        goal = objs[person].pose
    elif primitive_name.startswith("transfer") and destination is not None:
        goal_name, goal = goal_name or destination.name, destination.pose  # carry it to that one
        goal_object = destination.name
    group = "base" if base_move else _group_for(hand, dual)
    if base_move and target is not None and goal_name != "person_hand":
        reach = tuple(tuple(p) for _, p in sorted(world_view.person_reach.get(target.name, {}).items()))  # type: ignore[misc]
    current = world_view.tools.get(hand or "") if group != "base" else Pose6D((world_view.base[0], world_view.base[1], 0.0), (0.0, 0.0, world_view.base[2]))
    acted = {o.name for o in (target, destination) if o is not None}
    static = tuple(o for n, o in sorted(objs.items()) if o.static and n not in acted)
    dynamic = tuple(o for n, o in sorted(objs.items()) if not o.static and n not in acted)
    return BehaviorMessage(
        action=primitive_name,
        behavior=behavior or behavior_of(primitive_name),
        robot_group=group,
        hand=hand,
        current_position=current,
        goal_position=goal,
        goal_name=goal_name,
        goal_object=goal_object,
        target_object=target,
        target_affordance=affordance,
        destination=destination,
        held_object=held,
        static_objects=static,
        dynamic_objects=dynamic,
        constraints=tuple(applied),
        args=tuple(args),
        person_reach=reach,
        effects_add=tuple(effects[0]),
        effects_del=tuple(effects[1]),
        avoid_stances=tuple(avoid),
        person_arcs=arcs,  # type: ignore[arg-type]
    )


def with_goal(msg: BehaviorMessage, goal: Pose6D, name: str = "") -> BehaviorMessage:
    """The same message with another goal position."""
    return replace(msg, goal_position=goal, goal_name=name or msg.goal_name)
