"""Measured social quality of an executed primitive (the ``metrics`` of ``stamp run``'s JSON).

Measurements only: how far the handle points from the person, how far the handed object is from
the person's hand, how much of a drink reached the cup and how much was spilled.  What *should*
happen is decided by the rules; these numbers let the scenario files check that it did.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence


def _horizontal_angle(a: Sequence[float], b: Sequence[float]) -> float:
    """Angle (deg) between two vectors projected on the floor."""
    na, nb = math.hypot(a[0], a[1]), math.hypot(b[0], b[1])
    if na < 1e-9 or nb < 1e-9:
        return float("nan")
    c = (a[0] * b[0] + a[1] * b[1]) / (na * nb)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def _people(world: Any) -> list[str]:
    return [n for n, b in world.bodies.items() if "person" in b.spec.classes]


def _person_hands(world: Any, person: str) -> list[tuple[float, ...]]:
    hands = []
    for f in world.perceive().where("person_hand"):
        if f.args[0] == person:
            hands.append(tuple(v / 1000.0 for v in f.args[2:5]))  # type: ignore[operator]
    return hands


def transfer_metrics(world: Any, obj: str, person: str) -> dict[str, float]:
    """Handle angle to the person (if the object has a grasp affordance) and distance to the nearest hand."""
    out: dict[str, float] = {}
    pos, _ = world.body_pose(obj)
    ppos, _ = world.body_pose(person)
    spec = world.bodies[obj].spec
    handle = next((a for a in spec.affordances if a.kind == "grasp"), None)
    if handle is not None:
        centre, _, _ = world.affordance_world(obj, handle.name)
        out["handle_angle_deg"] = _horizontal_angle(
            [centre[0] - pos[0], centre[1] - pos[1]], [ppos[0] - pos[0], ppos[1] - pos[1]]
        )
    hands = _person_hands(world, person)
    if hands:
        # from the palm's surface to the object's bounds (0 = the object rests in the hand)
        lo, hi = world.client.getAABB(world.body_id(obj), -1)
        palm = max((p.radius for p in world.bodies[person].spec.parts if p.side and p.kind == "sphere"), default=0.0)
        out["distance_to_hand_m"] = max(0.0, min(
            math.dist(h, [min(max(c, a), b) for c, a, b in zip(h, lo, hi)]) for h in hands
        ) - palm)
    out["distance_to_person_m"] = math.hypot(ppos[0] - pos[0], ppos[1] - pos[1])
    return out


def pour_metrics(world: Any, target: str) -> dict[str, float]:
    """Fraction of each drink's particles inside ``target`` and spilled (the drink with the most in it).

    ``spill_fraction`` is every particle in no container; of those, ``table_drop_fraction`` rest on
    furniture (drops on the table) and ``off_table_spill_fraction`` went elsewhere (the floor, the robot).
    """
    best: dict[str, float] = {}
    for drink in getattr(world, "particles", {}):
        frac = world.liquid_fraction(drink, target)
        if not best or frac > best["poured_fraction"]:
            where = world.outside_fractions(drink)
            best = {"poured_fraction": frac, "spill_fraction": world.spill_fraction(drink),
                    "table_drop_fraction": where["on_furniture"], "off_table_spill_fraction": where["spilled_off"]}
    return best


def measure(world: Any, action: str, args: Sequence[str], message: Mapping[str, Any]) -> dict[str, float]:
    """The metrics that apply to the action just executed (none for most actions)."""
    if action == "transfer_object":
        carried = message.get("held_object") or (message.get("target_object") or {}).get("name")
        person = next((a for a in args if a in _people(world)), None) or next(iter(_people(world)), None)
        if carried and person and carried in world.bodies:
            return transfer_metrics(world, carried, person)
    if action == "pour_object":
        dest = (message.get("destination") or {}).get("name")
        if dest:
            return pour_metrics(world, dest)
    return {}
