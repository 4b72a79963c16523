"""Generated kitchens for the planning benchmark and tests: many objects, chains of obstacles.

A kitchen has a closed fridge, a table and counters; ``objects`` things (drinks, cups, boxes)
stand on the furniture or in the fridge; the milk is in the fridge behind a chain of ``depth``
obstacles (``obstruct(o1,obj_milk)``, ``obstruct(o2,o1)``, ...).  The request is the milk.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

_KINDS = (("cup", "mug"), ("cup", "glass"), ("drink", "juice"), ("drink", "water"), ("packaging", "juice_box"))


@dataclass(frozen=True)
class Problem:
    """One planning problem: states, goal atoms and static facts (isa/2)."""

    name: str
    init: tuple[str, ...]
    goal: tuple[str, ...]
    facts: tuple[str, ...]


def kitchen(objects: int, depth: int, seed: int = 0, tray: bool = False) -> Problem:
    """A kitchen with ``objects`` things and a ``depth``-long obstacle chain in front of the milk.

    :param objects: how many movable things besides the milk (at least ``depth``)
    :param depth: obstacles in a chain in front of the milk
    :param seed: the random placement of the other things
    :param tray: formal serving: the milk must come on the tray
    """
    rng = random.Random(seed)
    places = ["obj_fridge", "obj_table", *(f"obj_counter{i}" for i in range(max(1, objects // 40)))]
    facts = [
        "isa(left_hand,robot_hand)", "isa(right_hand,robot_hand)", "isa(obj_human,person)",
        "isa(obj_fridge,furniture)", "isa(obj_fridge,refrigerator)", "isa(obj_milk,drink)", "isa(obj_milk,milk)",
        "isa(obj_tray,tray)",
    ]
    facts += [f"isa({p},furniture)" for p in places[1:]]
    init = [
        "emptyHand(left_hand)", "emptyHand(right_hand)", "openedHand(left_hand)", "openedHand(right_hand)",
        "closed(obj_fridge)", "in(obj_milk,obj_fridge)", "on(obj_tray,obj_table)",
    ]
    chain = [f"obj_ob{i}" for i in range(1, depth + 1)]
    prev = "obj_milk"
    for o in chain:
        init += [f"in({o},obj_fridge)", f"obstruct({o},{prev})"]
        facts += [f"isa({o},drink)", f"isa({o},juice)"]
        prev = o
    for i in range(max(0, objects - depth)):
        o = f"obj_thing{i}"
        cls, sub = rng.choice(_KINDS)
        facts += [f"isa({o},{cls})", f"isa({o},{sub})"]
        where = rng.choice(places)
        init.append(f"in({o},{where})" if where == "obj_fridge" else f"on({o},{where})")
    goal = ["graspedBy(obj_human,obj_milk)"] + (["belowOf(obj_tray,obj_milk)"] if tray else [])
    return Problem(f"kitchen_{objects}_{depth}", tuple(init), tuple(goal), tuple(facts))
