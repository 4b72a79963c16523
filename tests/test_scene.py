"""stamp.reasoner.scene: the knowledge base's scenes as the simulator's scene dicts."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import rdflib

from stamp.reasoner.errors import KBError
from stamp.reasoner.kb import STAMP, scene_names
from stamp.reasoner.paths import kb_dir
from stamp.reasoner.scene import load_scene_graph, scene_description
from stamp.sim.types import SceneSpec

SCENES = ("cup_table", "drinks_table", "kitchen_fridge")


def _desc(scene: str, graph: rdflib.Graph | None = None) -> dict:
    return scene_description(graph if graph is not None else load_scene_graph(kb_dir(), scene), scene)


def test_every_scene_file_is_described() -> None:
    assert set(SCENES) <= set(scene_names(kb_dir()))


@pytest.mark.parametrize("scene", SCENES)
def test_scene_becomes_a_spec_with_geometry(scene: str) -> None:
    spec = SceneSpec.from_dict(_desc(scene))
    assert spec.bodies, scene
    for body in spec.bodies:
        assert body.parts, body.name
        assert "object" in body.classes or "person" in body.classes, body.classes
    assert spec.robot.base == (0.0, 0.0, 0.0)


def test_classes_are_closed_under_subclass_of() -> None:
    mug = SceneSpec.from_dict(_desc("cup_table")).body("obj_cup")
    assert {"mug", "cup", "container", "object"} <= set(mug.classes)


def test_class_level_geometry_reaches_the_individual() -> None:
    mug = SceneSpec.from_dict(_desc("cup_table")).body("obj_cup")
    assert mug.mass == pytest.approx(0.3)
    kinds = {a.kind for a in mug.affordances}
    assert kinds == {"contain", "wrap", "grasp"}
    body = next(p for p in mug.parts if p.kind == "hollow_cylinder")
    assert body.radius == pytest.approx(0.042) and body.wall > 0
    assert mug.pose.rpy[2] == pytest.approx(math.radians(-45.0))  # degrees in the ontology, radians here


def test_individual_values_override_class_values() -> None:
    g = load_scene_graph(kb_dir(), "cup_table")
    g.add((STAMP.obj_cup, STAMP.massKg, rdflib.Literal(0.9)))
    g.add((STAMP.obj_cup, STAMP.friction, rdflib.Literal(0.4)))
    mug = SceneSpec.from_dict(_desc("cup_table", g)).body("obj_cup")
    assert (mug.mass, mug.friction) == (pytest.approx(0.9), pytest.approx(0.4))


def test_drinks_liquids_and_fridge_situation() -> None:
    drinks = SceneSpec.from_dict(_desc("drinks_table"))
    coffee = drinks.body("obj_coffee")
    assert coffee.liquid == "obj_coffee" and coffee.liquid_particles > 0
    assert "liquid_rgba" in coffee.extra
    assert drinks.body("obj_mug").liquid is None
    kitchen = SceneSpec.from_dict(_desc("kitchen_fridge"))
    assert kitchen.body("obj_milk").located_in == "obj_fridge"
    fridge = kitchen.body("obj_fridge")
    assert fridge.door_angle == 0.0
    door = next(p for p in fridge.parts if p.joint is not None and any(p.joint.axis))
    assert door.joint.upper == pytest.approx(math.radians(120.0))
    handle = next(a for a in fridge.affordances if a.kind == "door_handle")
    assert handle.part == door.name  # the handle moves with the door


def test_person_arms_have_sides_and_joints() -> None:
    person = SceneSpec.from_dict(_desc("cup_table")).body("obj_human")
    arms = [p for p in person.parts if p.side and p.joint is not None and any(p.joint.axis)]
    hands = [p for p in person.parts if p.side and p.joint is not None and not any(p.joint.axis)]
    assert {p.side for p in arms} == {"left", "right"} == {p.side for p in hands}


def test_individual_with_pose_but_no_shape_is_an_error(tmp_path: Path) -> None:
    g = load_scene_graph(kb_dir(), "cup_table")
    g.add((STAMP.obj_ghost, rdflib.RDF.type, STAMP.Object))
    g.add((STAMP.obj_ghost, STAMP.posX, rdflib.Literal(1.0)))
    with pytest.raises(KBError, match="obj_ghost.*no shape parts"):
        _desc("cup_table", g)


def test_unknown_scene_names_the_known_ones() -> None:
    with pytest.raises(KBError, match="cup_table"):
        load_scene_graph(kb_dir(), "no_such_scene")
