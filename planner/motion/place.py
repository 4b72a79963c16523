"""PlaceObject (putup/putin) and RelocateObstacle: put the held object down on a surface, checked whole.

Places come from the placement sampler over the free area of the surface
(:func:`stamp.planner.motion.samplers.placements`). A place is taken only when the whole put-down is
free: the carry above it, the straight way down, the hand's retreat once it lets go. A relocation
is a pick (:func:`stamp.planner.motion.approach.approach_to_object`) times such a place, and the place
must also end what the relocation is for: with the object there, the rules no longer infer the
``obstruct`` the action deletes (asked of the knowledge manager through the planning context) and
the blocked object's own grasp is free -- where the plan picks it next from here, its whole pick by
the hand the plan gives it, with the skill the pick is for (a pour into the object just moved).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable, Iterator

import numpy as np

from stamp.planner.motion.approach import grasp_in_reach, pick_feasible
from stamp.planner.motion.context import Ctx
from stamp.planner.motion.followup import before_drive, pours_of
from stamp.planner.motion.geometry import matrix_from_quat, quat_from_matrix, rot_z
from stamp.planner.motion.message import AffordanceMsg, BehaviorMessage, ObjectMsg
from stamp.planner.motion.ompl_backend import PlanOptions
from stamp.planner.motion.results import (BLOCKED, GOAL_COLLISION, NO_IK, NO_PLACE, NOT_HELD, MotionResult, Recorder, Step)
from stamp.planner.motion.samplers import Placement, placements
from stamp.planner.motion.skills import (ARM_SPEED, SLOW, SUPPORT_GAP_M, arm_joints, cartesian_path, centre,
                                   check_segments, held_as_now, ik_solutions, moved_object, lift_path, over_surface, plan_path, retreat, timed)
from stamp.sim.types import WAIST_JOINTS

ABOVE_M = 0.06  # the object comes down onto its place from this high
LOW_ABOVE_M = 0.025  # ... or from this high where there is no room above it
DROP_M = 0.01  # ... and the place is judged with it this high over it
SETTLE_M = 0.003  # ... where a last straight way down is free, it is let go this high (falling the centimetre, it tipped against a finger)
MAX_PLACES = 40  # places tried per joint group
PLACE_BUDGET = 12000  # collision checks a put-down may spend
FREE_GRASPS = 8  # grasps of the object a relocation frees that are tried before a place is accepted
PICK_LOOK_BUDGET = 3000  # collision checks the look at the freed object's whole pick may spend per place
PICK_LOOK_GRASPS = 12  # ... the grasps it tries per joint group
PICK_LOOKS = 3  # places judged by that look; after as many failures the cheaper grasp check alone decides


def surface_under(msg: BehaviorMessage, obj: ObjectMsg) -> tuple[AffordanceMsg, str] | None:
    """The support box ``obj`` stands on (and its owner): a support affordance under its centre whose
    surface is near its bottom."""
    c = centre(obj)
    best = None
    for o in (*msg.static_objects, *msg.dynamic_objects, *((msg.destination,) if msg.destination else ())):
        if o.name == obj.name:
            continue
        for a in o.affordances:
            if a.kind != "support":
                continue
            top = a.pose.xyz[2] - a.size[2] / 2
            if abs(top - obj.box[0][2]) < SUPPORT_GAP_M and over_surface(a, c):
                if best is None or abs(top - obj.box[0][2]) < best[0]:
                    best = (abs(top - obj.box[0][2]), a, o.name)
    return None if best is None else (best[1], best[2])


def occupied_on(msg: BehaviorMessage, surface: AffordanceMsg, skip: set[str]) -> list[tuple[float, float, float, float]]:
    """xy boxes of the movable things standing on ``surface`` (``skip`` left out)."""
    top = surface.pose.xyz[2] - surface.size[2] / 2
    return [(o.box[0][0], o.box[0][1], o.box[1][0], o.box[1][1]) for o in msg.dynamic_objects
            if o.name not in skip and abs(o.box[0][2] - top) < 0.05 and over_surface(surface, centre(o))]


def footprint_half(obj: ObjectMsg) -> tuple[float, float]:
    """Half sizes of a footprint that holds the object turned any way about the vertical (its bounds' circle)."""
    r = 0.5 * max(obj.box[1][0] - obj.box[0][0], obj.box[1][1] - obj.box[0][1])
    return (r, r)


def _object_pose(obj: ObjectMsg, pl: Placement) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The object's frame at a place: turned about the vertical by the place's change of yaw."""
    from stamp.planner.motion.geometry import matrix_of

    r = rot_z(pl.yaw - obj.pose.rpy[2]) @ matrix_of(obj.pose)
    return (pl.xyz[0], pl.xyz[1], pl.xyz[2] + DROP_M), quat_from_matrix(r)


def tool_for_place(obj: ObjectMsg, tool: tuple, pl: Placement, lift: float = 0.0) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The tool pose that puts the held object at place ``pl`` (``lift`` above it)."""
    turn = rot_z(pl.yaw - obj.pose.rpy[2])
    off = turn @ (np.asarray(tool[0]) - np.asarray(obj.pose.xyz))
    p = np.array([pl.xyz[0], pl.xyz[1], pl.xyz[2] + DROP_M + lift]) + off
    return tuple(float(v) for v in p), quat_from_matrix(turn @ matrix_from_quat(tool[1]))


Accept = Callable[[Placement], str | None]  # None: the place will do; else why not


def put_down(ctx: Ctx, rec: Recorder, msg: BehaviorMessage, hand: str, obj: ObjectMsg, surface: AffordanceMsg,
             owner: str, near: np.ndarray, judge: Accept | None = None, frees: Accept | None = None,
             release: bool = True) -> MotionResult:
    """Lift the held ``obj``, carry it above a free place on ``surface``, lower it and (``release``)
    let go and back the hand off. Planned as the robot is now (the object in the hand).

    :param judge: what the place must mean (asked before the arm is: the symbols of the place).
    :param frees: what the place must leave free (asked once the put-down itself is free)."""
    names = arm_joints(hand)
    lifted = lift_path(ctx, rec, msg, hand, names, obj.name)
    if lifted is None:
        return rec.fail("cannot lift the object off its support", BLOCKED, obj.name, hand)
    q_up = lifted[-1]
    tool = ctx.tool_pose(hand)
    skip = {obj.name}
    cands: Iterator[Placement] = placements(surface, footprint_half(obj), (0.0, 0.0), obj.pose.rpy[2], occupied_on(msg, surface, skip),
                                             near, seed=rec.opts.seed)
    drawn: list[Placement] = []
    reason, kind = NO_IK, NO_PLACE
    for waist in (False, True):  # the waist adds the reach a far spot on the surface may need
        jn = arm_joints(hand, waist)
        start = (ctx.joint_positions(WAIST_JOINTS) if waist else ()) + tuple(q_up)
        valid = rec.watch(ctx.validity(jn, held=[obj.name]))
        touch = rec.watch(ctx.validity(jn, held=[obj.name], ignore=[owner]))
        reach = ctx.reach(hand) + (0.15 if waist else 0.0)
        shoulder = np.asarray(ctx.shoulder(hand))
        for i in range(MAX_PLACES):
            if rec.over_budget():
                break
            while len(drawn) <= i:
                nxt = next(cands, None)
                if nxt is None:
                    break
                drawn.append(nxt)
            if i >= len(drawn):
                break
            pl = drawn[i]
            above = tool_for_place(obj, tool, pl, ABOVE_M)
            if float(np.linalg.norm(np.asarray(above[0]) - shoulder)) > reach:
                rec.reject("place out of reach")
                continue
            rec.candidates += 1
            why = judge(pl) if judge is not None else None
            if why is not None:
                reason, kind = why, NO_PLACE
                rec.reject("place means the wrong thing")
                continue
            # from above the place, or (a shelf under a ceiling, a cabinet's side) from just above it
            tops = [tool_for_place(obj, tool, pl, h) for h in (ABOVE_M, LOW_ABOVE_M)]
            sols = [(top, q) for top in tops for q in ik_solutions(ctx, hand, top, seeds=[start], use_waist=waist, n=2)]
            if not sols:
                rec.reject("no IK above the place")
            for above, q_above in sols:
                down = cartesian_path(ctx, hand, jn, q_above, above, tool_for_place(obj, tool, pl), n=3, use_waist=waist)
                if down is None:
                    rec.reject("no straight way down")
                    continue
                with valid.preserved():
                    if not valid(q_above):
                        reason, kind = GOAL_COLLISION, BLOCKED
                        rec.reject(f"above the place in collision ({valid.last_hit})")
                        continue
                if not check_segments(touch, down):
                    reason, kind = GOAL_COLLISION, BLOCKED
                    rec.reject(f"the way down in collision ({touch.last_hit})")
                    continue
                back = None
                if release:  # once it lets go, the hand backs off it: from just over the place if it can, else from the drop's height
                    settle = cartesian_path(ctx, hand, jn, down[-1], tool_for_place(obj, tool, pl), tool_for_place(obj, tool, pl, SETTLE_M - DROP_M),
                                            n=2, use_waist=waist)
                    lows = ([[*down, *settle[1:]]] if settle is not None and check_segments(touch, settle) else []) + [down]
                    for low in lows:
                        with ctx.assume(jn, low[-1], {}):
                            back = retreat(ctx, hand, jn, low[-1])
                            free = rec.watch(ctx.validity(jn, ignore=[obj.name]))
                            if back is not None and check_segments(free, back[1:]):
                                down = low
                                break
                            back = None
                    if back is None:
                        reason, kind = GOAL_COLLISION, BLOCKED
                        rec.reject(f"the hand's retreat blocked ({free.last_hit})")
                        continue
                why = frees(pl) if frees is not None else None
                if why is not None:
                    reason, kind = why, NO_PLACE
                    rec.reject("place leaves the blocked object's grasp blocked")
                    break  # the place itself will not do, whatever the arm
                res = plan_path(ctx, rec, jn, valid, start, [q_above])
                if not res.ok:
                    reason = res.reason
                    rec.reject("no path above the place")
                    continue
                steps = [timed(ctx, names, lifted, slow=SLOW), timed(ctx, jn, res.path, slow=ARM_SPEED),
                         timed(ctx, jn, down, slow=SLOW)]
                if release:
                    steps += [Step("open_hand", hand=hand), timed(ctx, jn, back, slow=SLOW)]  # type: ignore[arg-type]
                return rec.done(steps, place=pl.xyz, joints=jn)
    return rec.fail(reason if reason in (NO_IK, GOAL_COLLISION) else f"no place for {obj.name}: {reason}", kind, obj.name, hand,
                    exclude=[owner])


def place_object(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Carry the held object above a free spot on the destination (its support box, or its container's
    floor), lower it straight down onto it and let go (putup/putin leave the hand empty)."""
    rec = Recorder("PlaceObject", opts, budget=PLACE_BUDGET)
    hand, held, obj, dest = msg.hand or "left_hand", msg.held_object, msg.target_object, msg.destination
    if not held or obj is None:
        return rec.fail(NOT_HELD, hand=hand)
    if dest is None:
        return rec.fail("no place to put it on", NO_PLACE, obj.name, hand)
    surface = surface_of(dest)
    if surface is None:
        return rec.fail(f"{dest.name} has no support or contain affordance", NO_PLACE, obj.name, hand)
    return put_down(ctx, rec, msg, hand, obj, surface, dest.name, np.asarray(surface.pose.xyz))


def surface_of(dest: ObjectMsg) -> AffordanceMsg | None:
    """Where things are put on or into ``dest``: its support box, else its contain box (whose bottom face
    is its floor)."""
    return dest.affordance("support") or dest.affordance("contain")


def place_in_reach(ctx: Ctx, msg: BehaviorMessage, hand: str, n: int = 4, waist: bool = True) -> bool:
    """Some of the first ``n`` places on the destination has an IK solution above it for the hand that
    holds the object (as it holds it now): the first part of a put-down, no path planned."""
    obj, dest = msg.target_object, msg.destination
    surface = surface_of(dest) if dest is not None else None
    if obj is None or surface is None:
        return True  # the behavior will report what is missing
    tool = ctx.tool_pose(hand)
    obj = held_as_now(ctx, msg, hand) or obj  # the object as it is held now, wherever the robot has gone since
    cands = placements(surface, footprint_half(obj), (0.0, 0.0), obj.pose.rpy[2], occupied_on(msg, surface, {obj.name}),
                       np.asarray(surface.pose.xyz))
    for k, pl in enumerate(cands):
        if k >= n:
            break
        above = tool_for_place(obj, tool, pl, ABOVE_M)
        if any(ctx.ik(hand, above[0], above[1], use_waist=w) is not None for w in ((False, True) if waist else (False,))):
            return True
    return False


def _judge(ctx: Ctx, msg: BehaviorMessage, obj: ObjectMsg) -> Accept:
    """What a relocation's place must mean: the states the action deletes are no longer inferred with
    the object there, and it stands in nothing's way (no ``obstruct`` of it that does not hold now)."""
    before = ctx.states_if({})

    def judge(pl: Placement) -> str | None:
        states = ctx.states_if({obj.name: _object_pose(obj, pl)})
        if states is None:  # no knowledge manager to ask: the geometry alone decides
            return None
        still = [a for a in msg.effects_del if a in states]
        if still:
            return f"{', '.join(still)} would still hold there"
        new = [a for a in states if a.startswith(f"obstruct({obj.name},") and (before is None or a not in before)]
        return f"it would be in the way there: {', '.join(sorted(new))}" if new else None

    return judge


OUT_OF_SCENE = ((0.0, 0.0, -50.0), (0.0, 0.0, 0.0, 1.0))  # where an object stands when judged as gone


def _frees(ctx: Ctx, msg: BehaviorMessage, obj: ObjectMsg, blocked: ObjectMsg | None, hand: str, rec: Recorder) -> Accept:
    """What a relocation's place must leave free: the blocked object's own grasp -- where the arm reaches it
    from here at all with the object gone (else only what the place means says, the base stands elsewhere
    for the grasp). Where the plan picks it next from here for a pour that also follows from here, by the
    hand the plan gives it, the whole pick with that pour must pass with the object at the place: the grasp
    check cannot judge whether a grasp leaves the pour's tilt free. A pick that only carries the object away
    is judged by the grasp check (the look would shift those places for nothing it can see)."""
    pick = next_pick(msg, blocked.name) if blocked is not None else None
    if pick is not None and not pour_follows(pick, blocked.name):  # type: ignore[union-attr]
        pick = None
    taker = pick.hand if pick is not None and pick.hand else hand
    judged: list[bool] = []
    looked: list[Placement] = []  # places the whole pick failed from

    def frees(pl: Placement) -> str | None:
        if blocked is None:
            return None
        if not judged:
            judged.append(_grasp_free(ctx, msg, blocked, taker, {obj.name: OUT_OF_SCENE}))
        if not judged[0]:
            return None
        pose = _object_pose(obj, pl)
        if not _grasp_free(ctx, msg, blocked, taker, {obj.name: pose}):
            return f"{blocked.name} could not be grasped with {obj.name} there"
        if pick is not None and len(looked) < PICK_LOOKS:
            look = Recorder("pick look-ahead", rec.opts, budget=PICK_LOOK_BUDGET)
            with ctx.moved({obj.name: pose}):
                ok = pick_feasible(ctx, with_object(pick, moved_object(obj, pose)), look, PICK_LOOK_GRASPS)
            rec.checks += look.spent()
            if not ok:
                looked.append(pl)
                return f"{blocked.name} could not be picked for what follows with {obj.name} there"
        return None

    return frees


def next_pick(msg: BehaviorMessage, name: str) -> BehaviorMessage | None:
    """The plan's grasp of ``name`` from where the base stands (before the next base move), with what
    follows it up to that move."""
    ahead = before_drive(msg)
    for k, m in enumerate(ahead):
        if m.behavior == "ApproachToObject" and m.target_object is not None and m.target_object.name == name:
            return replace(m, then=tuple(ahead[k + 1:]))
    return None


def pour_follows(pick: BehaviorMessage, name: str) -> bool:
    """Whether the plan pours ``name`` after the pick ``pick`` (with what follows it up to the next base move)."""
    return bool(pours_of(pick.then, name))


def with_object(m: BehaviorMessage, obj: ObjectMsg) -> BehaviorMessage:
    """``m`` (and what follows it) with ``obj`` perceived as given wherever the message names it."""
    def one(o: ObjectMsg | None) -> ObjectMsg | None:
        return obj if o is not None and o.name == obj.name else o

    return replace(m, target_object=one(m.target_object), destination=one(m.destination),
                   static_objects=tuple(one(o) for o in m.static_objects), dynamic_objects=tuple(one(o) for o in m.dynamic_objects),
                   then=tuple(with_object(n, obj) for n in m.then))


def _grasp_free(ctx: Ctx, msg: BehaviorMessage, obj: ObjectMsg, hand: str, moved: dict[str, Any]) -> bool:
    """Some of the first grasps of ``obj`` is free (pre-grasp and the straight way in) with ``moved`` there."""
    with ctx.moved(moved):
        return grasp_in_reach(ctx, msg, obj, hand, n=FREE_GRASPS)[0]


def relocate_obstacle(msg: BehaviorMessage, ctx: Ctx, opts: PlanOptions, baseline: bool = False) -> MotionResult:
    """Grasp the object in the way, set it down where it blocks nothing on the surface it stands on,
    release it and back away; the place is chosen with the object still in the hand, checked whole."""
    from stamp.planner.motion.approach import approach_to_object

    rec = Recorder("RelocateObstacle", opts, budget=PLACE_BUDGET)
    obj, hand = msg.target_object, msg.hand or "left_hand"
    if obj is None:
        return rec.fail("no object to relocate", hand=hand)
    under = surface_under(msg, obj)
    if under is None:
        return rec.fail(f"{obj.name} stands on no surface to set it down on", NO_PLACE, obj.name, hand)
    surface, owner = under
    judge, frees = _judge(ctx, msg, obj), _frees(ctx, msg, obj, msg.destination, hand, rec)
    # the grasp is the object's own (no destination of its own), with the blocked object still in the scene
    behind = (msg.destination,) if msg.destination is not None else ()
    grasp = approach_to_object(replace(msg, destination=None, dynamic_objects=(*msg.dynamic_objects, *behind)), ctx, opts, baseline)
    rec.absorb(grasp)
    if not grasp.ok:
        return replace(grasp, behavior="RelocateObstacle", planning_time=rec.done([]).planning_time)
    names = grasp.details["joints"]
    q_grasp = grasp.steps[-1].trajectory.positions[-1]  # type: ignore[union-attr]
    away = np.asarray(obj.pose.xyz) - (np.asarray(msg.destination.pose.xyz) if msg.destination else np.asarray(obj.pose.xyz))
    near = np.asarray(obj.pose.xyz) + (0.1 * away / max(float(np.linalg.norm(away)), 1e-9) if msg.destination else 0.0)
    with ctx.assume(names, q_grasp, {obj.name: hand}):
        put = put_down(ctx, rec, msg, hand, obj, surface, owner, near, judge, frees)
    if not put.ok:
        return put
    steps = [*grasp.steps, Step("close_hand", hand=hand), *put.steps]
    return rec.done(steps, place=put.details.get("place"), joints=put.details.get("joints"))
