"""Geometric failures as facts (issue 12): what a behavior says about a motion it found none for reaches
the task planner as facts, and rules -- not Python -- decide what follows: relocate what was in the way,
stand elsewhere (and not again where it failed), re-plan for what an action revealed without a retry."""

from __future__ import annotations

from test_recovery import HOLD, REACH, SEEN, mug
from test_system import FakePlanner, FakeWorld
from test_task import problem

from stamp.planner.decompose import decompose
from stamp.planner.system import PrimitiveAction, failure_facts, motion_failure_facts
from stamp.planner.task import plan


def _reach_blocked(n: int, blockers: tuple[str, ...], stance=(0.0, 0.0, 0.0)) -> list[str]:
    a = PrimitiveAction("approach_arm", ("right_hand", "obj_mug", "obj_table"), "ApproachToObject", (), compound=HOLD)
    return [*motion_failure_facts(n, {"kind": "blocked", "subject": "obj_mug", "blockers": blockers, "stance": stance}),
            *failure_facts(n, "motion", a, "goal in collision", SEEN)]


def test_a_motion_failure_becomes_facts_of_its_kind_blockers_and_stance() -> None:
    facts = motion_failure_facts(2, {"kind": "blocked", "subject": "obj_milk", "blockers": ["obj_juice", "obj_fridge"],
                                     "stance": [1.62, 1.44, 0.0]})
    assert facts == ["motion_failure(2,blocked,obj_milk)", "blocked_by(2,obj_juice)", "blocked_by(2,obj_fridge)",
                     "failed_stance(2,1620,1440)"]
    # nothing to say, or words that are no ASP constants: no facts (never a syntax error in the planner)
    assert motion_failure_facts(1, {}) == []
    assert motion_failure_facts(1, {"kind": "blocked", "subject": "", "blockers": ["Not A Name"]}) == [
        "motion_failure(1,blocked,none)"]


def test_a_movable_thing_in_the_way_of_a_grasp_is_relocated_first() -> None:
    # the rules read the blockers: obj_glass (movable, on the table) was in the way of the mug's grasp
    init, goal, facts = problem("drinks_coffee")
    base = plan(init, goal, facts)
    assert base.plan is not None and not any(a.startswith("relocate_obstacle") for a in base.plan.as_strings())
    grasp = PrimitiveAction("approach_arm", ("right_hand", "obj_coffee", "obj_table"), "ApproachToObject", (),
                            compound="hold_object(right_hand,obj_coffee,obj_table)")
    fb = [*motion_failure_facts(1, {"kind": "blocked", "subject": "obj_coffee", "blockers": ["obj_juice"]}),
          *failure_facts(1, "motion", grasp, "goal in collision")]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None, r.messages
    steps = r.plan.as_strings()
    moves = [i for i, a in enumerate(steps) if a.startswith("relocate_obstacle(") and ",obj_juice,obj_coffee," in a]
    holds = [i for i, a in enumerate(steps) if a.startswith("hold_object(") and ",obj_coffee," in a]
    assert moves and holds and moves[0] < holds[0], steps  # the juice is moved out of the way before the grasp
    prims = [str(p) for p in decompose(r.plan)]
    assert any(p.startswith("approach_arm(") and ",obj_coffee," in p for p in prims)


def test_a_thing_relocated_since_is_no_longer_in_the_way() -> None:
    init, goal, facts = problem("drinks_coffee")
    grasp = PrimitiveAction("approach_arm", ("right_hand", "obj_coffee", "obj_table"), "ApproachToObject", (),
                            compound="hold_object(right_hand,obj_coffee,obj_table)")
    fb = [*motion_failure_facts(1, {"kind": "blocked", "subject": "obj_coffee", "blockers": ["obj_juice"]}),
          *failure_facts(1, "motion", grasp, "goal in collision"),
          "done(2,1,relocate_obstacle(left_hand,obj_juice,obj_coffee,obj_table))"]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None and not any(a.startswith("relocate_obstacle") for a in r.plan.as_strings())


def test_blocked_by_something_fixed_after_driving_there_drives_again_and_avoids_that_stance() -> None:
    fb = ["done(1,1,approach_base(obj_table))", *_reach_blocked(1, ("obj_table",), (0.12, -0.2, 0.0))]
    compound, prims = mug(fb)
    assert HOLD in compound
    assert prims.index("approach_base(obj_table)") < prims.index(REACH)  # drives there again ...
    init, goal, facts = problem("cup_table")
    r = plan(init, goal, [*facts, *fb])
    steps = decompose(r.plan)  # type: ignore[arg-type]
    drive = next(p for p in steps if p.name == "approach_base")
    assert ("avoid_stance", "s(120,-200)") in drive.constraints  # ... but not to where it failed


OPEN = PrimitiveAction("open_door", ("right_hand", "obj_box"), "OpenDoor", (), add=("opened(obj_box)",), compound="open_container")
TAKE = PrimitiveAction("approach_arm", ("right_hand", "obj_cup"), "ApproachToObject", (), pre=("emptyHand(right_hand)",),
                       pre_not=("obstruct(obj_lid,obj_cup)",), add=("graspedBy(right_hand,obj_cup)",), compound="hold_object")
MOVE = PrimitiveAction("relocate_obstacle", ("right_hand", "obj_lid", "obj_cup"), "RelocateObstacle", (),
                       delete=("obstruct(obj_lid,obj_cup)",), compound="relocate_obstacle")


class RevealingPlanner(FakePlanner):
    """Plans to open the box and take the cup; once the open box shows the lid in front of the cup, moves it first."""

    def decode(self, beliefs, plan, bound):
        if "obstruct(obj_lid,obj_cup)" in beliefs.states:
            return [MOVE, TAKE]
        return [OPEN, TAKE]


class RevealingWorld(FakeWorld):
    pass


def test_a_plan_revised_for_what_an_action_revealed_spends_no_retry() -> None:
    from test_system import FakeRobot

    class Robot(FakeRobot):
        def execute(self, action, motion):
            out = super().execute(action, motion)
            if action.name == "open_door":
                self.world.atoms.add("obstruct(obj_lid,obj_cup)")  # what the open door shows
            return out

    from test_system import FakeKnowledge
    from stamp.planner.system import SystemManager

    world = RevealingWorld(atoms={"emptyHand(right_hand)"})
    sm = SystemManager(FakeKnowledge(world, goal=("graspedBy(right_hand,obj_cup)",)), RevealingPlanner(), Robot(world),
                       observable=frozenset({"emptyHand", "graspedBy", "obstruct", "opened"}), max_retries=0)
    rec = sm.run()
    assert rec.success, rec.failure
    assert rec.retries == 0 and rec.revisions == 1  # re-planned once, for new knowledge: no retry spent
    assert "TaskRetry" in [t.state for t in rec.transitions]
    assert any(f.startswith("seen_when(1,obstruct(obj_lid,obj_cup))") for f in rec.feedback) and "revised(1)" in rec.feedback
    assert rec.executed == ["open_door(right_hand,obj_box)", "relocate_obstacle(right_hand,obj_lid,obj_cup)",
                            "approach_arm(right_hand,obj_cup)"]


def test_a_relocation_blocked_by_what_it_frees_stands_elsewhere_and_moves_nothing_else_first() -> None:
    # moving the juice aside met the milk behind it (the object the move was to free): the milk is not
    # "in the juice's way" to be relocated first -- the failure counts against the stance
    init, goal, facts = problem("kitchen_fridge_replan")
    move = PrimitiveAction("relocate_obstacle", ("right_hand", "obj_juice", "obj_milk", "obj_fridge"), "RelocateObstacle", (),
                           compound="relocate_obstacle(right_hand,obj_juice,obj_milk,obj_fridge)")
    fb = ["done(1,1,approach_base(obj_fridge))",
          *motion_failure_facts(1, {"kind": "blocked", "subject": "obj_juice", "blockers": ["obj_milk"], "stance": [1.69, 1.64, 0.0]}),
          *failure_facts(1, "motion", move, "goal in collision")]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None, r.messages
    steps = r.plan.as_strings()
    assert not any(a.startswith("relocate_obstacle(") and ",obj_milk,obj_juice," in a for a in steps), steps
    prims = decompose(r.plan)
    drive = next(p for p in prims if p.name in ("approach_base", "move_base"))
    move_at = next(i for i, p in enumerate(prims) if p.name == "relocate_obstacle")
    assert prims.index(drive) < move_at  # drives to the fridge again before moving the juice ...
    assert ("avoid_stance", "s(1690,1640)") in drive.constraints  # ... but not to where it failed


def test_a_hand_that_found_no_stance_for_an_object_hands_it_to_the_other_hand() -> None:
    # the milk stands on the robot's left: the left hand takes it -- until no base pose by the fridge lets
    # the left hand reach it (no_stance about the milk, failed_hand left_hand); then the right hand does
    init, goal, facts = problem("kitchen_fridge_replan")
    init = [*init, "sideOf(obj_milk,left_hand)"]
    first = plan(init, goal, facts)
    assert first.plan is not None and "takeout_object(left_hand,obj_milk,obj_fridge)" in first.plan.as_strings()
    drive = PrimitiveAction("approach_base", ("obj_fridge",), "MoveBase", (),
                            compound="takeout_object(left_hand,obj_milk,obj_fridge)")
    fb = [*motion_failure_facts(1, {"kind": "no_stance", "subject": "obj_milk", "hand": "left_hand"}),
          *failure_facts(1, "motion", drive, "no stance from which approach_arm is feasible")]
    assert "failed_hand(1,left_hand)" in fb
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None, r.messages
    steps = r.plan.as_strings()
    assert "takeout_object(right_hand,obj_milk,obj_fridge)" in steps, steps
    # a failure of another kind (the stance was wrong, not the hand) keeps the hand on the milk's side
    fb = [*motion_failure_facts(1, {"kind": "unreachable", "subject": "obj_milk", "hand": "left_hand"}),
          *failure_facts(1, "motion", drive, "no IK solution")]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None and "takeout_object(left_hand,obj_milk,obj_fridge)" in r.plan.as_strings()


def test_a_stance_is_ruled_out_only_for_the_hand_that_failed_there() -> None:
    # after driving to the fridge, the left hand's grasp of the milk met the fridge from (1.725, 1.28): the
    # next base move stays off that stance when the left hand takes the milk, not when the right hand does
    # (the milk beyond the left hand's reach may be in the right hand's from there)
    init, goal, facts = problem("kitchen_fridge_replan")
    grasp = PrimitiveAction("approach_arm", ("left_hand", "obj_milk", "obj_fridge"), "ApproachToObject", (),
                            compound="takeout_object(left_hand,obj_milk,obj_fridge)")
    fb = ["done(1,1,approach_base(obj_fridge))",
          *motion_failure_facts(1, {"kind": "blocked", "subject": "obj_milk", "blockers": ["obj_fridge"], "hand": "left_hand",
                                    "stance": [1.725, 1.28, 0.0]}),
          *failure_facts(1, "motion", grasp, "goal in collision")]
    avoided = {}
    for side in ("left_hand", "right_hand"):  # the milk on that hand's side: that hand takes it
        r = plan([*init, f"sideOf(obj_milk,{side})"], goal, [*facts, *fb])
        assert r.plan is not None, r.messages
        assert f"takeout_object({side},obj_milk,obj_fridge)" in r.plan.as_strings()
        drive = next(p for p in decompose(r.plan) if p.name in ("approach_base", "move_base") and p.args == ("obj_fridge",))
        avoided[side] = ("avoid_stance", "s(1725,1280)") in drive.constraints
    assert avoided == {"left_hand": True, "right_hand": False}
    # a failure that names no hand rules the stance out for both
    fb = [f for f in fb if not f.startswith("failed_hand(")]
    r = plan([*init, "sideOf(obj_milk,right_hand)"], goal, [*facts, *fb])
    drive = next(p for p in decompose(r.plan) if p.name in ("approach_base", "move_base") and p.args == ("obj_fridge",))
    assert ("avoid_stance", "s(1725,1280)") in drive.constraints


def test_a_put_up_that_found_no_way_where_the_base_stands_drives_again_and_stands_elsewhere() -> None:
    # at the table with the milk in the right hand, setting it on the tray met the table from (0.302, -1.232):
    # the next plan drives to the table again (off that stance) before the put-up, not the same put-up twice
    init, goal, facts = problem("kitchen_fridge_tray")
    init = [f for f in init if f not in ("in(obj_milk,obj_fridge)", "emptyHand(right_hand)", "closed(obj_fridge)")]
    init += ["graspedBy(right_hand,obj_milk)", "inWorkspace(obj_tray,right_hand)", "opened(obj_fridge)"]
    put = PrimitiveAction("putup_object", ("right_hand", "obj_milk", "obj_tray", "obj_table"), "PlaceObject", (),
                          compound="stackup_object(right_hand,obj_milk,obj_tray,obj_table)")
    before = plan(init, goal, facts)
    assert before.plan is not None and before.plan.as_strings()[0].startswith("stackup_object("), before.plan.as_strings()
    fb = ["done(1,1,move_base(obj_table))",
          *motion_failure_facts(1, {"kind": "blocked", "subject": "obj_milk", "blockers": ["obj_table"], "hand": "right_hand",
                                    "stance": [0.302, -1.232, 0.0]}),
          *failure_facts(1, "motion", put, "goal in collision")]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None, r.messages
    prims = decompose(r.plan)
    names = [p.name for p in prims]
    assert names.index("move_base") < names.index("putup_object"), names  # drives there again first ...
    drive = prims[names.index("move_base")]
    assert drive.args == ("obj_table",) and ("avoid_stance", "s(302,-1232)") in drive.constraints  # ... elsewhere


def test_a_thing_moved_aside_that_is_still_in_the_way_is_moved_again_from_another_stance() -> None:
    # the juice was set aside to free the milk; then the milk's grasp from there met the fridge and grazed
    # the juice (most grasps out of reach): the next plan moves the juice again, and drives to the fridge
    # again first, off that stance -- moving it again from there had left the milk out of reach
    init, goal, facts = problem("kitchen_fridge_replan")
    init = [f for f in init if not f.startswith("obstruct(obj_juice,")]  # set aside: out of the milk's lane
    grasp = PrimitiveAction("approach_arm", ("right_hand", "obj_milk", "obj_fridge"), "ApproachToObject", (),
                            compound="takeout_object(right_hand,obj_milk,obj_fridge)")
    failure = {"kind": "blocked", "subject": "obj_milk", "blockers": ["obj_fridge", "obj_juice"], "hand": "right_hand",
               "stance": [1.675, 1.61, -0.524]}
    fb = ["done(1,1,move_base(obj_fridge))", "done(1,2,relocate_obstacle(right_hand,obj_juice,obj_milk,obj_fridge))",
          *motion_failure_facts(1, failure), *failure_facts(1, "motion", grasp, "goal in collision")]
    r = plan(init, goal, [*facts, *fb])
    assert r.plan is not None, r.messages
    prims = decompose(r.plan)
    names = [p.name for p in prims]
    moves = [i for i, n in enumerate(names) if n == "relocate_obstacle"]
    drives = [i for i, n in enumerate(names) if n in ("approach_base", "move_base") and prims[i].args == ("obj_fridge",)]
    assert moves and drives and drives[0] < moves[0], names  # the juice is moved again, after a drive there
    assert ("avoid_stance", "s(1675,1610)") in prims[drives[0]].constraints
    # not so before any relocation: the juice in the way is moved from where the base stands
    r = plan(init, goal, [*facts, *(f for f in fb if "relocate_obstacle" not in f)])
    assert r.plan is not None, r.messages
    steps = r.plan.as_strings()
    assert steps[0].startswith("relocate_obstacle(") and ",obj_juice,obj_milk," in steps[0], steps
