"""The ontology: it loads, is consistent, translates to ASP with one reversible naming, passes kb check."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
import rdflib

from stamp.reasoner.checks import check_kb
from stamp.reasoner.errors import KBError
from stamp.reasoner.facts import (
    class_constant, class_iri, class_local, individual_constant, individual_iri, individual_local, translate,
)
from stamp.reasoner.kb import STAMP, check_consistency, java_available, load_kb, parse_files, scene_names
from stamp.reasoner.paths import kb_dir

KB = kb_dir()
SCENES = ["cup_table", "drinks_table", "kitchen_fridge"]


@pytest.fixture(scope="module")
def drinks() -> object:
    return load_kb(KB, "drinks_table")


def copy_kb(tmp_path: Path) -> Path:
    dst = tmp_path / "kb"
    shutil.copytree(KB, dst)
    return dst


def test_three_scenes_exist() -> None:
    assert set(SCENES) <= set(scene_names(KB))


def test_core_classes_and_words() -> None:
    g = parse_files([KB / "stamp.ttl"])
    for name in ["Cup", "Mug", "Glass", "Tumbler", "HotDrink", "Coffee", "ColdDrink", "Juice", "Milk", "JuiceBox",
                 "MilkCarton", "CoffeePot", "Tray", "Refrigerator", "Person", "RobotHand", "GraspAffordance", "WrapAffordance"]:
        assert (STAMP[name], rdflib.RDF.type, rdflib.OWL.Class) in g, name
    assert (STAMP.HotDrink, STAMP.servedIn, STAMP.Mug) in g
    assert (STAMP.ColdDrink, STAMP.servedIn, STAMP.Glass) in g


@pytest.mark.skipif(not java_available(), reason="HermiT needs Java")
def test_consistent_and_inconsistency_detected(drinks: object, tmp_path: Path) -> None:
    ok, msg = check_consistency(drinks)  # type: ignore[arg-type]
    assert ok, msg
    kb = copy_kb(tmp_path)
    (kb / "scenes" / "broken.ttl").write_text(
        "@prefix stamp: <https://w3id.org/stamp/onto#> .\n@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "stamp:obj_odd a owl:NamedIndividual, stamp:Mug, stamp:Glass .\n",
        encoding="utf-8",
    )
    ok, msg = check_consistency(load_kb(kb, "broken"))
    assert not ok and "inconsistent" in msg


def test_naming_round_trips(drinks: object) -> None:
    g = parse_files([KB / "stamp.ttl"])
    for c in g.subjects(rdflib.RDF.type, rdflib.OWL.Class):
        if isinstance(c, rdflib.URIRef) and c.startswith(STAMP):
            local = str(c)[len(STAMP):]
            assert class_local(class_constant(local)) == local
    assert class_constant("HotDrink") == "hot_drink" and class_constant("DoorHandleAffordance") == "door_handle_affordance"
    for name in ["obj_mug", "left_hand", "Odd-Name"]:
        assert individual_local(individual_constant(name)) == name
    assert individual_constant("Odd-Name") == '"Odd-Name"'
    tr = translate(drinks.graph)  # type: ignore[attr-defined]
    for const, local in tr.classes.items():
        assert class_iri(const) == STAMP[local] and class_constant(local) == const
    for const, local in tr.individuals.items():
        assert individual_iri(const) == STAMP[local] and individual_constant(local) == const


@given(st.from_regex(r"[A-Z][a-z]{1,6}([A-Z][a-z0-9]{1,6}){0,3}", fullmatch=True))
def test_class_naming_round_trip_property(name: str) -> None:
    assert class_local(class_constant(name)) == name


def test_translation_closes_classes_and_scales_units(drinks: object) -> None:
    tr = translate(drinks.graph)  # type: ignore[attr-defined]
    facts = set(tr.facts)
    for f in ["isa(obj_coffee,coffee)", "isa(obj_coffee,hot_drink)", "isa(obj_coffee,drink)", "isa(obj_coffee,coffee_pot)",
              "isa(obj_mug,cup)", "subclass(mug,cup)", "subclass(coffee,drink)", "suits(hot_drink,mug)",
              "suits(cold_drink,glass)", "handover_role(grasp,offer)", "handover_role(wrap,hold)", "armReach(left_hand,550)",
              "affordance(obj_mug,grasp,aff_mug_handle)", "affordance(obj_mug,wrap,aff_mug_wrap)", 'label(mug,"mug")']:
        assert f in facts, f
    # metres -> mm, degrees -> cdeg, as the scene file says
    g = drinks.graph  # type: ignore[attr-defined]
    x = float(g.value(STAMP.obj_mug, STAMP.posX))
    yaw = float(g.value(STAMP.obj_coffee, STAMP.yaw))
    assert f"posX(obj_mug,{round(x * 1000)})" in facts
    assert f"yaw(obj_coffee,{round(yaw * 100)})" in facts
    assert any(f.startswith("box(aff_mug_handle,") for f in facts)
    assert "isa(obj_mug,hot_drink)" not in facts


def test_missing_scene_and_bad_turtle(tmp_path: Path) -> None:
    with pytest.raises(KBError, match="unknown scene 'nowhere'.*cup_table"):
        load_kb(KB, "nowhere")
    kb = copy_kb(tmp_path)
    (kb / "scenes" / "bad.ttl").write_text("@prefix stamp: <https://w3id.org/stamp/onto#> .\nstamp:x a stamp:Mug\n", encoding="utf-8")
    with pytest.raises(KBError, match=r"bad\.ttl"):
        load_kb(kb, "bad")


def test_kb_check_passes_on_the_kb() -> None:
    report = check_kb(KB, reasoner=False)
    assert report.ok, report.format()


def test_kb_check_finds_missing_box_and_pose(tmp_path: Path) -> None:
    kb = copy_kb(tmp_path)
    (kb / "scenes" / "sloppy.ttl").write_text(
        "@prefix stamp: <https://w3id.org/stamp/onto#> .\n@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "stamp:obj_thing a owl:NamedIndividual, stamp:Tumbler ; stamp:hasAffordance stamp:aff_nobox .\n"
        "stamp:aff_nobox a owl:NamedIndividual, stamp:WrapAffordance .\n"
        "stamp:obj_ghost stamp:posX 1.0 .\n"
        "stamp:obj_typo a owl:NamedIndividual, stamp:Mugg ; stamp:posx 1.0 .\n",
        encoding="utf-8",
    )
    report = check_kb(kb, ["sloppy"], reasoner=False)
    text = report.format()
    assert not report.ok
    assert "aff_nobox has no box" in text
    assert "obj_thing has no pose" in text
    assert "obj_ghost has no class" in text
    assert "class stamp:Mugg is used but not declared" in text and "property stamp:posx is used but not declared" in text
