"""Knowledge reasoning: Table 1's goals and constraints for the eight case files, states from
percepts, goal failure, constraint binding, `why`, and edits of copied rule folders."""

from __future__ import annotations

import re
import shutil
import tomllib
from pathlib import Path

import pytest

from stamp.reasoner.errors import CommandError, FactError, GoalError, RuleError
from stamp.reasoner.knowledge import KnowledgeManager, explain, read_facts
from stamp.reasoner.paths import rules_dir

HERE = Path(__file__).parent
FIXTURES = HERE / "fixtures" / "percepts"
CASES = sorted((HERE / "scenarios").glob("case[1-8]_*.toml"))


def percepts(name: str) -> list[str]:
    return read_facts(FIXTURES / f"{name}.lp")


def acted_out(facts: list[str], context: list[str]) -> list[str]:
    """The fixture world with a stated extended hand acted out (as rules/situation.lp has the simulator
    do): that hand is seen 0.45 m in front of its shoulder (the fixture's person faces +y)."""
    out = list(facts)
    for c in context:
        m = re.fullmatch(r"extendedHand\((\w+),(\w+)\)", c.replace(" ", ""))
        if not m:
            continue
        person, side = m.groups()
        shoulder = next(f for f in facts if f.startswith(f"person_shoulder({person},{side},"))
        x, y, z = (int(v) for v in shoulder[:-1].split(",")[2:])
        out = [f for f in out if not f.startswith(f"person_hand({person},{side},")]
        out.append(f"person_hand({person},{side},{x},{y + 450},{z - 100})")
    return out


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()


def copied_rules(tmp_path: Path) -> Path:
    dst = tmp_path / "rules"
    shutil.copytree(rules_dir(), dst)
    return dst


def test_inference_rules_ground_without_warnings() -> None:
    from stamp.reasoner.solver import Session

    s = Session([rules_dir() / n for n in ("states.lp", "goals.lp", "social.lp")])
    s.ground()
    assert [str(w) for w in s.warnings] == []  # every input is #defined: no predicate typos


def test_eight_case_files() -> None:
    assert [tomllib.loads(p.read_text())["case"] for p in CASES] == list(range(1, 9))


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_case_goal_and_constraints(km: KnowledgeManager, path: Path) -> None:
    case = tomllib.loads(path.read_text(encoding="utf-8"))
    inf = km.infer(case["command"], case["scene"], acted_out(percepts(case["scene"]), case["context"]), case["context"])
    assert sorted(inf.goal) == sorted(case["expect"]["goal"])
    assert sorted(inf.constraints) == sorted(case["expect"]["constraints"])


def test_second_inference_does_not_reload(km: KnowledgeManager) -> None:
    km.infer("Give me a juice", "drinks_table", percepts("drinks_table"))
    loaded = km.scene("drinks_table")
    inf = km.infer("Give me a coffee", "drinks_table", percepts("drinks_table"))
    assert km.scene("drinks_table") is loaded
    assert inf.timings["knowledge_reasoning"] < loaded.kb.load_s * 10  # sanity: no ontology load inside
    assert "suitable(obj_coffee,obj_mug)" in inf.suitable


def test_states_from_percepts(km: KnowledgeManager) -> None:
    s = set(km.infer_states("drinks_table", percepts("drinks_table")).states)
    assert {"openedHand(left_hand)", "emptyHand(right_hand)", "inCont(obj_coffee,obj_coffee)",
            "on(obj_glass,obj_table)", "inWorkspace(obj_coffee,right_hand)"} <= s
    grasped = percepts("drinks_table") + ["contact(right_hand,f1,obj_coffee)", "contact(right_hand,f2,obj_coffee)",
                                          "gripper(right_hand,30)"]
    grasped.remove("gripper(right_hand,85)")
    s = set(km.infer_states("drinks_table", grasped).states)
    assert "graspedBy(right_hand,obj_coffee)" in s and "emptyHand(right_hand)" not in s
    assert "openedHand(right_hand)" not in s


def test_poured_drink_is_in_some_cup(km: KnowledgeManager) -> None:
    p = [f for f in percepts("drinks_table") if not f.startswith("particles(obj_coffee")]
    p += ["particles(obj_coffee,obj_mug,40)", "particles(obj_coffee,obj_coffee,20)"]
    s = set(km.infer_states("drinks_table", p).states)
    assert {"inContGeneric(obj_mug,obj_coffee)", "inContGeneric(obj_cup,obj_coffee)"} <= s


def test_obstruct_only_once_the_door_is_open(km: KnowledgeManager) -> None:
    closed = set(km.infer_states("kitchen_fridge", percepts("kitchen_fridge")).states)
    assert {"closed(obj_fridge)", "in(obj_milk,obj_fridge)", "in(obj_juice,obj_fridge)"} <= closed
    assert not any(s.startswith("obstruct(") for s in closed)
    opened = set(km.infer_states("kitchen_fridge", percepts("kitchen_fridge_open")).states)
    assert {"opened(obj_fridge)", "obstruct(obj_juice,obj_milk)", "inWorkspace(obj_juice,right_hand)"} <= opened
    assert "obstruct(obj_milk,obj_juice)" not in opened and "reachable(obj_milk)" not in opened
    # A simulator may report poses behind the closed door: still no obstruct, and not visible.
    inside = [f for f in percepts("kitchen_fridge_open") if f.startswith(("pose(obj_juice", "pose(obj_milk", "rpose(obj_juice",
                                                                          "rpose(obj_milk", "aabb(obj_juice", "aabb(obj_milk"))]
    seen_closed = set(km.infer_states("kitchen_fridge", percepts("kitchen_fridge") + inside).states)
    assert "in(obj_milk,obj_fridge)" in seen_closed and "visible(obj_milk)" not in seen_closed
    assert not any(s.startswith("obstruct(") for s in seen_closed)


def test_extended_hand_seen_in_percepts(km: KnowledgeManager) -> None:
    p = [f for f in percepts("cup_table") if not f.startswith("person_hand(obj_human,right")]
    p.append("person_hand(obj_human,right,480,-350,1250)")  # held out toward the table
    inf = km.infer("Give me a cup", "cup_table", p)
    assert "handExtended(obj_human,right)" in inf.states
    assert inf.constraints == ("constraint(transfer_object,goal_position,person_hand)",)


def test_an_extended_hand_found_out_of_reach_gets_the_object_held_out_instead(km: KnowledgeManager) -> None:
    # the executive found no stance from which to hand over into the held-out hand (across the table): the
    # rules drop the into-the-hand delivery for this command, and the object is offered where the person
    # can reach; a failure of another kind, or at another place, changes nothing
    p = [f for f in percepts("cup_table") if not f.startswith("person_hand(obj_human,right")]
    p.append("person_hand(obj_human,right,480,-350,1250)")
    into = "constraint(transfer_object,goal_position,person_hand)"
    failed = "failed(1,motion,approach_base(obj_human),deliver_object(right_hand,obj_cup,obj_human))"
    out = km.infer("Give me a cup", "cup_table", p, feedback=[failed, "motion_failure(1,no_stance,obj_cup)"])
    assert into not in out.constraints and "handExtended(obj_human,right)" in out.states
    assert out.context == ()  # what failed is no situation the user stated
    plan = ["deliver_object(right_hand,obj_cup,obj_human)"]
    assert not any("goal_position" in str(b) for b in km.constraints_for_plan(out, plan))
    assert into in km.infer("Give me a cup", "cup_table", p, feedback=[failed, "motion_failure(1,blocked,obj_cup)"]).constraints
    other = "failed(1,motion,approach_base(obj_table),hold_object(right_hand,obj_cup,obj_table))"
    assert into in km.infer("Give me a cup", "cup_table", p, feedback=[other, "motion_failure(1,no_stance,obj_cup)"]).constraints


def test_perception_wins_over_a_stated_hand(km: KnowledgeManager) -> None:
    # Said to be held out, seen hanging down (the person withdrew it): no extended-hand delivery.
    inf = km.infer("Give me a cup", "cup_table", percepts("cup_table"), ["extendedHand(obj_human,right)"])
    assert "handExtended(obj_human,right)" not in inf.states
    assert "constraint(transfer_object,goal_position,person_hand)" not in inf.constraints
    # Said and not seen at all (no person percepts): what was said counts.
    unseen = [f for f in percepts("cup_table") if not f.startswith("person_hand(obj_human,right,")]
    inf = km.infer("Give me a cup", "cup_table", unseen, ["extendedHand(obj_human,right)"])
    assert "handExtended(obj_human,right)" in inf.states


def test_same_command_other_situation(km: KnowledgeManager) -> None:
    # Respect and an extended hand together: both arms, into the hand.
    context = ["respectful(obj_human)", "extendedHand(obj_human,left)"]
    inf = km.infer("Give me a cup", "cup_table", acted_out(percepts("cup_table"), context), context)
    assert set(inf.constraints) == {"constraint(transfer_object,robot_group,dual_arm)",
                                   "constraint(transfer_object,goal_position,person_hand)"}


def test_choice_suitable_first_then_nearest(km: KnowledgeManager) -> None:
    p = percepts("drinks_table")

    def dist(cup: str) -> float:
        x, y = (int(v) for v in next(f for f in p if f.startswith(f"rpose({cup},"))[:-1].split(",")[1:3])
        return (x * x + y * y) ** 0.5

    near, far = sorted(("obj_mug", "obj_glass"), key=dist)
    assert km.infer("Give me a cup", "drinks_table", p).goal == (f"graspedBy(obj_human,{near})",)  # the nearer cup
    full = p + [f"particles(obj_coffee,{near},50)"]  # the nearer cup holds coffee: the empty one suits better
    assert km.infer("Give me a cup", "drinks_table", full).goal == (f"graspedBy(obj_human,{far})",)


def test_context_typo_is_warned(km: KnowledgeManager) -> None:
    inf = km.infer("Give me a cup", "cup_table", percepts("cup_table"), ["respectfull(obj_human)", "social_off"])
    assert inf.warnings == ("context fact 'respectfull(obj_human)': no rule reads 'respectfull', so it changes nothing",)
    assert inf.constraints == ()


def test_request_matching_nothing_is_a_goal_error(km: KnowledgeManager) -> None:
    with pytest.raises(GoalError, match="nothing in scene 'drinks_table' is a tea") as err:
        km.infer("Give me a tea", "drinks_table", percepts("drinks_table"))
    assert err.value.exit_status == 1
    with pytest.raises(GoalError, match="the (fridge|refrigerator) in scene 'kitchen_fridge' cannot be carried"):
        km.infer("Bring me the fridge", "kitchen_fridge", percepts("kitchen_fridge"))
    with pytest.raises(GoalError, match="is a cup"):
        km.infer("Give me a cup", "kitchen_fridge", percepts("kitchen_fridge"))


def test_bad_inputs(km: KnowledgeManager) -> None:
    with pytest.raises(CommandError, match="unknown word 'unicorn'"):
        km.infer("Give me a unicorn", "cup_table", [])
    with pytest.raises(CommandError, match="empty command"):
        km.infer("", "cup_table", [])
    with pytest.raises(FactError, match=r"context fact 'extendedHand\(obj_human,'"):
        km.infer("Give me a cup", "cup_table", [], ["extendedHand(obj_human,"])
    with pytest.raises(FactError, match="percept"):
        km.infer("Give me a cup", "cup_table", ["pose(obj_cup,1,2"])


def test_constraints_bound_to_plan_steps(km: KnowledgeManager) -> None:
    inf = km.infer("Give me a cup", "cup_table", percepts("cup_table"))
    cup = inf.targets[0].split(",")[1].rstrip(")")
    plan = [f"hold_object(right_hand,{cup})", "hold_object(left_hand,obj_table)", f"occurs(deliver_object(right_hand,{cup},obj_human),2)",
            f"transfer_object(right_hand,{cup},obj_human)"]
    bound = km.constraints_for_plan(inf, plan)
    assert [(b.step, b.atom()) for b in bound] == [
        (0, "constraint(hold_object,affordance,wrap)"), (3, "constraint(transfer_object,affordance,grasp)")]


def test_why_glass(km: KnowledgeManager) -> None:
    inf = km.infer("I'd like some juice", "drinks_table", percepts("drinks_table"))
    text = explain(km, "constraint(pour_object,target_object,obj_glass)", inf).format()
    assert "social.lp:" in text and "pour_target(obj_juice,obj_glass)" in text and "Hot into a mug, cold into a glass" in text
    text = km.explain("suitable(obj_juice,obj_glass)", inf).format()
    assert "suits(cold_drink,glass)  [ontology]" in text and "request" not in text.splitlines()[0]
    assert "given fact (ontology)" in explain(km, "isa(obj_glass,glass)", inf).format()
    assert "does not hold" in explain(km, "obstruct(obj_juice,obj_milk)", inf).format()


def test_rule_edit_changes_the_answer(tmp_path: Path) -> None:
    rules = copied_rules(tmp_path)
    social = rules / "social.lp"
    # A researcher decides cold drinks are served in the mug too.
    social.write_text(social.read_text() + "\nsuitable(D, obj_mug) :- goal(inContGeneric(_, D)), isa(D, cold_drink).\n")
    km = KnowledgeManager(rules_dir=rules)
    inf = km.infer("Give me a juice", "drinks_table", percepts("drinks_table"))
    assert "suitable(obj_juice,obj_mug)" in inf.suitable


def test_syntax_error_unsat_and_missing_file(tmp_path: Path) -> None:
    rules = copied_rules(tmp_path)
    goals = rules / "goals.lp"
    original = goals.read_text()
    goals.write_text(original + "\ngoal(oops :- .\n")
    line = len((original + "\n").splitlines()) + 1
    with pytest.raises(RuleError, match=rf"goals\.lp:{line}:\d+: error: syntax error"):
        KnowledgeManager(rules_dir=rules)
    goals.write_text(original + "\n:- goal(graspedBy(_, _)).\n")
    with pytest.raises(RuleError, match="unsatisfiable") as err:
        KnowledgeManager(rules_dir=rules).infer("Give me a cup", "cup_table", percepts("cup_table"))
    assert "goals.lp" in str(err.value) and "social.lp" in str(err.value)
    (rules / "social.lp").unlink()
    with pytest.raises(RuleError, match=r"missing in .*: social\.lp"):
        KnowledgeManager(rules_dir=rules)


@pytest.mark.parametrize("scene", ["cup_table", "drinks_table", "kitchen_fridge"])
def test_start_fixtures_follow_the_scene_layout(km: KnowledgeManager, scene: str) -> None:
    # The hand-written percepts must stay where the scene file puts things (within 5 cm).
    facts = set(km.ontology_facts(scene))
    for f in percepts(scene):
        if not f.startswith("pose("):
            continue
        name, x, y = f[len("pose("):].split(",")[:3]
        want = [a for a in facts if a.startswith((f"posX({name},", f"posY({name},"))]
        assert len(want) == 2, f"{name} has no pose in {scene}.ttl"
        wx = int(next(a for a in want if a.startswith("posX")).split(",")[1].rstrip(")"))
        wy = int(next(a for a in want if a.startswith("posY")).split(",")[1].rstrip(")"))
        assert abs(int(x) - wx) <= 50 and abs(int(y) - wy) <= 50, f"{name}: fixture ({x},{y}) vs scene ({wx},{wy})"


def test_person_holds_what_is_in_hand(km: KnowledgeManager) -> None:
    # The tray in the person's hand, the milk on the tray: the person holds both (case 8's goal).
    p = [f for f in percepts("kitchen_fridge") if not f.startswith(("pose(obj_tray", "rpose(obj_tray", "aabb(obj_tray"))]
    p += ["aabb(obj_tray,-1050,250,1000,-750,650,1025)", "aabb(obj_milk,-935,415,1025,-865,485,1220)",
          "person_hand(obj_human,front,-900,620,1010)"]
    s = set(km.infer_states("kitchen_fridge", p).states)
    assert {"graspedBy(obj_human,obj_tray)", "belowOf(obj_tray,obj_milk)", "graspedBy(obj_human,obj_milk)"} <= s
    # A cup standing on the table next to a hand is not held.
    near = percepts("cup_table") + ["person_hand(obj_human,front,480,-290,790)"]
    assert not any(x.startswith("graspedBy(obj_human") for x in km.infer_states("cup_table", near).states)


def test_an_object_let_go_is_held_by_the_hand_under_it(km: KnowledgeManager) -> None:
    # Handed over at the height of the person's shoulder, the cup's handle rests on the raised forearm
    # and the palm stays 80 mm under the cup's bounds: no gripper holds it and it stands on nothing,
    # so the hand under it holds it.
    lifted = [f for f in percepts("cup_table") if not f.startswith(("pose(obj_cup", "rpose(obj_cup", "aabb(obj_cup", "abox(obj_cup"))]
    lifted += ["pose(obj_cup,620,-440,1070,0,0,-9000)", "rpose(obj_cup,620,-440,1070,-9000)", "aabb(obj_cup,580,-510,1070,660,-400,1170)"]
    palm = ["person_hand(obj_human,right,640,-450,990)"]

    def held(extra: list[str]) -> bool:
        return "graspedBy(obj_human,obj_cup)" in km.infer_states("cup_table", lifted + extra).states

    assert held(palm)
    assert held(palm + ["contact(right_hand,f2,obj_cup)"])  # one open finger still touching it carries nothing
    # ... but while both fingers still hold it, the robot carries it and that hand is not yet holding it
    assert not held(palm + ["contact(right_hand,f1,obj_cup)", "contact(right_hand,f2,obj_cup)"])
    assert not held(["person_hand(obj_human,right,640,-450,940)"])  # a palm 130 mm under it holds nothing
    # What stands in a container (on a shelf of the open fridge) is not in a hand 100 mm under it.
    shelf = [f for f in percepts("kitchen_fridge") if not f.startswith(("door(obj_fridge", "person_hand"))]
    shelf += ["door(obj_fridge,9000)", "pose(obj_milk,2330,1130,850,0,0,0)", "aabb(obj_milk,2295,1095,850,2365,1165,1050)",
              "person_hand(obj_human,right,2330,1130,750)"]
    assert "graspedBy(obj_human,obj_milk)" not in km.infer_states("kitchen_fridge", shelf).states
    # A cup standing on the table is not held by a hand 80 mm under its bounds' edge.
    assert "graspedBy(obj_human,obj_cup)" not in km.infer_states(
        "cup_table", percepts("cup_table") + ["person_hand(obj_human,right,480,-350,750)"]).states


def test_a_carried_tray_is_not_in_the_carton_on_it(km: KnowledgeManager) -> None:
    # Carried a little tilted, the tray's bounds reach up to the carton's bottom and the tray's
    # centre falls within the carton's bounds: the carton still stands on the tray, and nothing is
    # "in" a packaging (it holds its drink, not things).
    p = [f for f in percepts("kitchen_fridge") if not f.startswith(("pose(obj_tray", "rpose(obj_tray", "aabb(obj_tray",
                                                                     "pose(obj_milk", "rpose(obj_milk", "aabb(obj_milk"))]
    p += ["aabb(obj_tray,-1050,250,1000,-750,650,1045)", "aabb(obj_milk,-935,415,1020,-865,485,1220)"]
    s = set(km.infer_states("kitchen_fridge", p).states)
    assert "belowOf(obj_tray,obj_milk)" in s
    assert not any(a.startswith("in(obj_tray,") for a in s)
