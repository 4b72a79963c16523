"""stamp.sim.perception: percept facts of the built scenes, and the states the reasoner infers from them."""

from __future__ import annotations

import functools
import math

import pytest

from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim.types import Percepts, SceneSpec
from stamp.sim.world import World

pytestmark = pytest.mark.sim

# Arities of rules/README.md's percept vocabulary.
ARITY = {"pose": 7, "rpose": 5, "lpos": 5, "aabb": 7, "abox": 8, "base": 3, "gripper": 2, "contact": 3, "hand": 4,
         "shoulder": 4, "door": 2, "person_hand": 5, "person_shoulder": 5, "person_reach": 5,
         "particles": 3}


@functools.lru_cache(maxsize=None)
def percepts(scene: str, noise: float = 0.0, seed: int | None = None) -> Percepts:
    spec = SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(), scene), scene))
    with World(spec, seed=0) as world:
        return world.perceive(noise, seed)


def one(p: Percepts, name: str, *prefix: object) -> tuple:
    rows = [f.args for f in p.where(name) if f.args[: len(prefix)] == prefix]
    assert len(rows) == 1, (name, prefix, rows)
    return rows[0]


@functools.lru_cache(maxsize=None)
def states(scene: str) -> frozenset[str]:
    km_mod = pytest.importorskip("stamp.reasoner.knowledge")
    km = km_mod.KnowledgeManager(kb_dir=kb_dir())
    return frozenset(km.infer_states(scene, [str(f) for f in percepts(scene).facts]).states)


@pytest.mark.parametrize("scene", ["cup_table", "drinks_table", "kitchen_fridge"])
def test_facts_use_the_documented_vocabulary_in_integers(scene: str) -> None:
    p = percepts(scene)
    for f in p.facts:
        assert f.name in ARITY and len(f.args) == ARITY[f.name], f
        assert all(isinstance(a, (int, str)) for a in p.facts[0].args)
    assert one(p, "base") == (0, 0, 0)
    for hand in ("left_hand", "right_hand"):
        assert one(p, "gripper", hand)[1] >= 90  # open (mm)
        assert not [f for f in p.where("contact") if f.args[0] == hand]


def test_cup_stands_on_the_table_within_reach() -> None:
    p = percepts("cup_table")
    _, x, y, z, *_ = one(p, "pose", "obj_cup")
    assert (x, y, z) == (pytest.approx(480, abs=3), pytest.approx(-200, abs=3), pytest.approx(730, abs=3))
    table_top = one(p, "aabb", "obj_table")[6]
    assert one(p, "aabb", "obj_cup")[3] == pytest.approx(table_top, abs=3)
    wrap = one(p, "abox", "obj_cup", "aff_mug_wrap")
    assert wrap[2] < x < wrap[5] and wrap[3] < y < wrap[6]
    shoulder = one(p, "shoulder", "right_hand")[1:]
    assert math.dist(shoulder, (x, y, z + 50)) < 580  # inside the arm's reach (mm)


def test_person_hands_hang_down_and_are_not_held_out() -> None:
    p = percepts("cup_table")
    for side in ("left", "right"):
        hand = one(p, "person_hand", "obj_human", side)[2:]
        shoulder = one(p, "person_shoulder", "obj_human", side)[2:]
        assert math.hypot(hand[0] - shoulder[0], hand[1] - shoulder[1]) < 50
        assert shoulder[2] - hand[2] > 450


def test_juice_stands_in_front_of_the_milk_in_the_closed_fridge() -> None:
    p = percepts("kitchen_fridge")
    juice, milk = one(p, "rpose", "obj_juice"), one(p, "rpose", "obj_milk")
    fridge_front = one(p, "aabb", "obj_fridge")[1]
    assert fridge_front < juice[1] < milk[1]  # nearer the door, in the same lane
    assert abs(juice[2] - milk[2]) < 50 and abs(juice[3] - milk[3]) < 30
    assert one(p, "door", "obj_fridge")[1] == 0
    lo, hi = one(p, "aabb", "obj_fridge")[1:4], one(p, "aabb", "obj_fridge")[4:7]
    for obj in (juice, milk):
        assert all(a < b < c for a, b, c in zip(lo, obj[1:4], hi))


def test_particles_start_in_their_packages() -> None:
    p = percepts("drinks_table")
    coffee = {f.args[1]: f.args[2] for f in p.where("particles") if f.args[0] == "obj_coffee"}
    assert coffee == {"obj_coffee": 40, "spilled": 0}


def test_pose_noise_is_seeded() -> None:
    a, b, c = percepts("cup_table", 0.01, 1), percepts("cup_table", 0.01, 1), percepts("cup_table", 0.01, 2)
    assert a.facts == b.facts and a.facts != c.facts
    assert one(a, "base") == (0, 0, 0)  # the robot's own state is not noisy


def test_reasoner_infers_the_initial_states_of_the_cases() -> None:
    cup = states("cup_table")
    assert {"on(obj_cup,obj_table)", "inWorkspace(obj_cup,right_hand)"} <= cup
    for hand in ("left_hand", "right_hand"):
        assert {f"emptyHand({hand})", f"openedHand({hand})"} <= states("cup_table")
    assert not [s for s in cup if s.startswith("graspedBy") or s.startswith("handExtended")]
    kitchen = states("kitchen_fridge")
    assert {"closed(obj_fridge)", "in(obj_milk,obj_fridge)", "in(obj_juice,obj_fridge)"} <= kitchen
    drinks = states("drinks_table")
    assert {"on(obj_coffee,obj_table)", "on(obj_glass,obj_table)", "inCont(obj_coffee,obj_coffee)"} <= drinks


def test_scene_fact_extends_the_persons_hand() -> None:
    import rdflib

    from stamp.reasoner.kb import STAMP

    g = load_scene_graph(kb_dir(), "cup_table")
    g.add((STAMP.obj_human, STAMP.extendsHand, rdflib.Literal("right")))
    with World(SceneSpec.from_dict(scene_description(g, "cup_table"))) as world:
        p = world.perceive()
    hand = one(p, "person_hand", "obj_human", "right")[2:]
    shoulder = one(p, "person_shoulder", "obj_human", "right")[2:]
    assert math.hypot(hand[0] - shoulder[0], hand[1] - shoulder[1]) > 400  # held out toward the table
    assert hand[2] > shoulder[2] - 450
    km_mod = pytest.importorskip("stamp.reasoner.knowledge")
    inferred = km_mod.KnowledgeManager(kb_dir=kb_dir()).infer_states("cup_table", [str(f) for f in p.facts]).states
    assert "handExtended(obj_human,right)" in inferred
