"""DecodePlan: primitive sequences (paper §3.2) and constraint inheritance (Figure 9)."""

from __future__ import annotations

from test_task import problem

from stamp.planner.decompose import decompose
from stamp.planner.task import plan


def prims(name: str, constraints: list[str] = []) -> list:
    init, goal, facts = problem(name)
    r = plan(init, goal, facts)
    assert r.plan is not None
    return decompose(r.plan, constraints)


def test_case1_primitive_sequence_as_in_the_paper() -> None:
    seq = [str(p) for p in prims("cup_table")]
    assert seq == ["open_hand(right_hand)", "approach_arm(right_hand,obj_mug,obj_table)", "close_hand(right_hand)", "transfer_object(right_hand,obj_mug,obj_human)"]


def test_case5_primitive_sequence_starts_as_in_the_paper_and_pours() -> None:
    seq = [str(p) for p in prims("drinks_coffee")]
    assert seq[:3] == ["open_hand(right_hand)", "approach_arm(right_hand,obj_coffee,obj_table)", "close_hand(right_hand)"]
    assert seq[3] == "pour_object(right_hand,obj_coffee,obj_mug,obj_table)"


def test_case7_contains_the_papers_sequence() -> None:
    names = [(p.name, p.args) for p in prims("kitchen_fridge")]
    # paper: move_base, open_door, approach_arm(milk), close_hand, move_base, transfer_object
    want = [("approach_base", ("obj_fridge",)), ("open_door", ("right_hand", "obj_fridge")),
            ("approach_arm", ("right_hand", "obj_milk", "obj_fridge")), ("close_hand", ("right_hand",)),
            ("approach_base", ("obj_human",)), ("transfer_object", ("right_hand", "obj_milk", "obj_human"))]
    it = iter(names)
    assert all(w in it for w in want), names
    # open_container drives to the fridge twice: to the handle, then (the door open) before the opening;
    # the takeout's approach_base is skipped (the robot stands there already)
    fridge = [i for i, (n, a) in enumerate(names) if n == "approach_base" and a == ("obj_fridge",)]
    opened = names.index(("open_door", ("right_hand", "obj_fridge")))
    assert len(fridge) == 2 and fridge[0] < opened < fridge[1], names
    assert names[fridge[1] + 1] == ("approach_arm", ("right_hand", "obj_milk", "obj_fridge")), names


def test_behaviors_come_from_the_library() -> None:
    ps = prims("kitchen_fridge_replan")
    assert {p.name: p.behavior for p in ps}["relocate_obstacle"] == "RelocateObstacle"
    assert all(p.behavior for p in ps)


def test_wrap_on_hold_object_passes_to_approach_arm_only() -> None:
    ps = prims("cup_table", ["constraint(hold_object,affordance,wrap)", "constraint(transfer_object,affordance,grasp)"])
    got = {p.name: p.constraints for p in ps}
    assert got["approach_arm"] == (("affordance", "wrap"),)
    assert got["close_hand"] == () and got["open_hand"] == ()
    assert got["transfer_object"] == (("affordance", "grasp"),)


def test_the_base_move_of_a_delivery_stands_for_where_its_handover_goes() -> None:
    # actions.lp's shares/3: the goal_position of deliver_object's transfer_object (an extended hand) is its
    # approach_base's too, and no other base move's (the one to the fridge)
    ps = prims("kitchen_fridge", ["constraint(transfer_object,goal_position,person_hand)"])
    got = {(p.name, p.args): p.constraints for p in ps}
    assert got[("approach_base", ("obj_human",))] == (("goal_position", "person_hand"),)
    assert got[("transfer_object", ("right_hand", "obj_milk", "obj_human"))] == (("goal_position", "person_hand"),)
    assert all(c == () for (n, a), c in got.items() if n == "approach_base" and a != ("obj_human",))


def test_constraints_flow_through_nested_compounds() -> None:
    ps = prims("kitchen_fridge", ["bound(2,takeout_object,affordance,wrap)"])
    arm = [p for p in ps if p.name == "approach_arm" and "obj_milk" in p.args][0]
    assert arm.constraints == (("affordance", "wrap"),)
    assert arm.path == ("takeout_object(right_hand,obj_milk,obj_fridge)", "hold_object(right_hand,obj_milk,obj_fridge)", "approach_arm(right_hand,obj_milk,obj_fridge)")
    door_arm = [p for p in ps if p.name == "approach_arm" and "obj_milk" not in p.args][0]
    assert door_arm.constraints == ()


def test_tray_serving_transfers_the_tray() -> None:
    ps = prims("kitchen_fridge_tray", ["constraint(transfer_object,target_object,obj_tray)"])
    t = [p for p in ps if p.name == "transfer_object"][0]
    assert t.args == ("right_hand", "obj_tray", "obj_human") and t.constraints == (("target_object", "obj_tray"),)
    assert "putup_object" in [p.name for p in ps]


def test_primitives_carry_observable_conditions_only() -> None:
    ps = prims("kitchen_fridge_replan")
    t = [p for p in ps if p.name == "transfer_object"][0]
    assert t.pre == ("graspedBy(right_hand,obj_milk)",) and t.add == ("graspedBy(obj_human,obj_milk)",)
    r = ps[0]
    assert r.name == "relocate_obstacle" and r.delete == ("obstruct(obj_juice,obj_milk)",)
    everything = [a for p in ps for a in (*p.pre, *p.npre, *p.add, *p.delete)]
    assert not any(a.startswith(("baseAt(", "armAt(")) for a in everything)


def test_reaching_into_the_fridge_checks_its_door_open_and_nothing_in_front() -> None:
    ps = {p.name + str(p.args): p for p in prims("kitchen_fridge")}
    reach = next(p for p in ps.values() if p.name == "approach_arm" and p.args[1] == "obj_milk")
    assert "opened(obj_fridge)" in reach.pre and "obstruct(obj_juice,obj_milk)" in reach.npre
    handle = next(p for p in ps.values() if p.name == "approach_arm" and p.args[1] == "obj_fridge")
    assert "opened(obj_fridge)" not in handle.pre  # the door's own handle is reached with the door shut


def test_away_from_the_open_fridge_the_robot_drives_there_and_relocates_with_the_free_hand() -> None:
    from test_task import problem as fixture

    from stamp.planner.task import plan as make_plan

    init, goal, facts = fixture("kitchen_fridge_replan")
    init = [f for f in init if not f.startswith("inWorkspace")]  # the robot is not at the fridge yet
    r = make_plan(init, goal, facts)
    assert r.plan is not None
    # not open_container on an open door; not "take the juice out, then relocate it with the other hand"
    assert r.plan.as_strings() == ["move_base(obj_fridge)", "relocate_obstacle(right_hand,obj_juice,obj_milk,obj_fridge)",
                                   "takeout_object(right_hand,obj_milk,obj_fridge)", "deliver_object(right_hand,obj_milk,obj_human)"]
