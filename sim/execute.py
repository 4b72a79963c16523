"""Trajectory execution and grasping: position control with physics stepping, honest contacts.

``follow`` interpolates a :class:`JointTrajectory` at the physics rate and sends position targets
(with the segment's velocity as feed-forward) to the joints' motors, which respect the URDF's effort
and velocity limits; the motion succeeds only if the joints really arrive (an arm blocked by the
table stops there and the result says so). ``close_hand`` closes the fingers until they stop; a
fixed constraint steadies the object only when *both* fingers touch the same object, so a bad grasp
fails visibly; ``open_hand`` removes it (and makes it again, failing, when both fingers stay jammed on the
object: it did not come off, so the hand still holds it).
"""

from __future__ import annotations

import bisect

from stamp.sim import bullet
from stamp.sim.errors import SimError
from stamp.sim.handle import SimWorld
from stamp.sim.robot import FINGER_CLOSED, FINGER_OPEN
from stamp.sim.types import FINGER_JOINTS, TOOL_LINKS, ExecResult, JointTrajectory


ANGLE_TOL = 0.03  # rad: a revolute joint counts as arrived
LINEAR_TOL = 0.01  # m: a prismatic joint (base, finger) counts as arrived
SETTLE_MAX_S = 1.0  # extra time after the trajectory's end for the motors to catch up
GRIP_FORCE = 40.0  # N per finger
GRASP_MAX_FORCE = 80.0  # N: the constraint that steadies a two-finger grasp
STALL_STEPS = 72  # physics steps (0.3 s) before an opening finger that stopped short of its target counts as stopped
JAMMED_M = 0.005  # an opening finger still this far from open after its motion is jammed
TOUCH_M = 0.002  # a finger pad this close to an object touches it


def follow(world: SimWorld, traj: JointTrajectory) -> ExecResult:
    """Drive the robot along ``traj``; ok if every joint ends within tolerance of the last waypoint."""
    robot = world.robot
    unknown = [n for n in traj.joint_names if n not in robot.limits]
    if unknown:
        raise SimError(f"trajectory names joints the robot does not have: {', '.join(unknown)}")
    if not traj.positions:
        return ExecResult(True, 0.0, "empty trajectory")
    if len(traj.times) != len(traj.positions):
        raise SimError("trajectory has different numbers of times and positions")
    start = world.sim_time
    dt = world.client.getPhysicsEngineParameters()["fixedTimeStep"]
    times, pos = traj.times, traj.positions
    t = 0.0
    while t < traj.duration:
        k = max(0, min(bisect.bisect_right(times, t) - 1, len(times) - 2))
        t0, t1 = times[k], times[k + 1]
        a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        target = [p0 + a * (p1 - p0) for p0, p1 in zip(pos[k], pos[k + 1])]
        vel = [0.0 if t1 <= t0 else (p1 - p0) / (t1 - t0) for p0, p1 in zip(pos[k], pos[k + 1])]
        robot.command(traj.joint_names, target, vel)
        world.step()
        t += dt
    final = pos[-1]
    robot.command(traj.joint_names, final)
    waited = 0.0
    while waited < SETTLE_MAX_S:
        if not _off(world, traj.joint_names, final):
            break
        world.step()
        waited += dt
    off = _off(world, traj.joint_names, final)
    elapsed = world.sim_time - start
    if off:
        worst = ", ".join(f"{n} off by {e:.3f}" for n, e in off[:3])
        return ExecResult(False, elapsed, f"did not reach the trajectory's end: {worst}")
    return ExecResult(True, elapsed, "")


def _off(world: SimWorld, names: tuple[str, ...], target: tuple[float, ...]) -> list[tuple[str, float]]:
    robot = world.robot
    now = robot.joint_positions(names)
    out = []
    for n, q, g in zip(names, now, target):
        tol = LINEAR_TOL if n.startswith("base_x") or n.startswith("base_y") or "finger" in n else ANGLE_TOL
        if abs(q - g) > tol:
            out.append((n, abs(q - g)))
    return sorted(out, key=lambda e: -e[1])


def _move_fingers(world: SimWorld, hand: str, target: float, max_s: float) -> float:
    """Drive both fingers toward ``target`` until they stop moving; returns the simulated time used."""
    robot = world.robot
    names = FINGER_JOINTS[hand]
    for n in names:
        robot.c.setJointMotorControl2(robot.id, robot.joint_index[n], bullet.POSITION_CONTROL, targetPosition=target,
                                      force=GRIP_FORCE, maxVelocity=robot.max_velocity[n], positionGain=0.3, velocityGain=1.0)
    start = world.sim_time
    steps = 0
    patience = STALL_STEPS if target == FINGER_OPEN else 12
    while world.sim_time - start < max_s:
        world.step()
        steps += 1
        if steps > 12 and steps % 6 == 0:
            states = [robot.c.getJointState(robot.id, robot.joint_index[n]) for n in names]
            # a finger stopped short counts as stopped only after a while: opening, it may first have to
            # come unstuck from what it squeezed (a handle the person now holds)
            if all(abs(s[0] - target) < 5e-4 or (abs(s[1]) < 2e-3 and steps > patience) for s in states):
                break
    return world.sim_time - start


def touched(world: SimWorld, hand: str) -> tuple[set[str], set[str]]:
    """Scene objects each finger (f1, f2) of a hand touches now (within TOUCH_M of its pad).

    A small distance rather than the solver's contact points: those flicker from step to step
    while a held object is carried, and a touch sensor would not.
    """
    out: list[set[str]] = []
    for link in world.robot.finger_links(hand):
        names = set()
        for name, b in world.bodies.items():
            if world.client.getClosestPoints(world.robot_id, b.id, TOUCH_M, linkIndexA=link):
                names.add(name)
        out.append(names)
    return out[0], out[1]


def close_hand(world: SimWorld, hand: str) -> ExecResult:
    """Close a gripper; attach the object both fingers touch (if any)."""
    if world.held_by(hand):
        return ExecResult(True, 0.0, f"already holding {world.held_by(hand)}")
    used = _move_fingers(world, hand, FINGER_CLOSED, 1.5)
    f1, f2 = touched(world, hand)
    both = sorted(f1 & f2)
    if both:
        attach(world, hand, both[0], touched_link(world, hand, both[0]))
        return ExecResult(True, used, f"holding {both[0]}")
    if f1 or f2:
        return ExecResult(True, used, f"only one finger touches {sorted(f1 | f2)[0]}: no grasp")
    return ExecResult(True, used, "closed on nothing")


def open_hand(world: SimWorld, hand: str) -> ExecResult:
    """Open a gripper fully; releases what it held. Fails, still holding it, when both fingers stop short of
    open on it."""
    release(world, hand)
    used = _move_fingers(world, hand, FINGER_OPEN, 1.0)
    robot = world.robot
    idx = [robot.joint_index[n] for n in FINGER_JOINTS[hand]]
    others = {obj for key, (obj, _) in world.grasps.items() if key not in TOOL_LINKS}  # held by a person
    f1, f2 = touched(world, hand)
    jammed = [q for q in (robot.c.getJointState(robot.id, j)[0] for j in idx) if q < FINGER_OPEN - JAMMED_M]
    if (f1 | f2) & others and jammed:
        # the contact solver can keep fingers squeezed on a handle another hand now holds firmly;
        # opening moves them away from it, so they are set open (a real gripper would just open)
        for j in idx:
            robot.c.resetJointState(robot.id, j, FINGER_OPEN)
        world.step()
    elif jammed and (f1 & f2):
        # both fingers still squeeze what they let go (a tilted carton's edge resting on a fingertip): it
        # did not come off, so the hand still holds it, and the failure says so
        obj = sorted(f1 & f2)[0]
        attach(world, hand, obj, touched_link(world, hand, obj))
        stuck = " and ".join(f"{q:.3f}" for q in jammed)
        return ExecResult(False, used, f"the fingers did not come off {obj} (stuck at {stuck} m of {FINGER_OPEN:.3f}): still holding it")
    return ExecResult(True, used, "")


def touched_link(world: SimWorld, hand: str, obj: str) -> int:
    """The link of ``obj`` the hand's fingers touch (a door's, for its handle; -1 for a one-piece body)."""
    links: dict[int, int] = {}
    body = world.body_id(obj)
    for finger in world.robot.finger_links(hand):
        for pt in world.client.getClosestPoints(world.robot_id, body, TOUCH_M, linkIndexA=finger):
            links[pt[4]] = links.get(pt[4], 0) + 1
    return max(sorted(links), key=lambda k: links[k]) if links else -1


def attach(world: SimWorld, hand: str, obj: str, link: int = -1) -> None:
    """Steady ``obj`` (its ``link``: a door by its handle) in the robot's ``hand`` with a fixed constraint
    at their current relative pose."""
    attach_to(world, hand, world.robot_id, world.robot.tool_link(hand), obj, link)


def attach_to(world: SimWorld, key: str, body: int, link: int, obj: str, obj_link: int = -1) -> None:
    """Fix ``obj`` (or its link ``obj_link``) to ``link`` of ``body`` (a robot tool, a person's hand) where
    it is now; ``world.grasps[key]``."""
    c = world.client
    if link == -1:
        lp, lq = c.getBasePositionAndOrientation(body)
    else:
        s = c.getLinkState(body, link, computeForwardKinematics=True)
        lp, lq = s[4], s[5]  # link frame (= the constraint's parent frame for links)
    oid = world.body_id(obj)
    if obj_link == -1:
        op, oq = c.getBasePositionAndOrientation(oid)  # constraint frames are inertial frames
    else:
        op, oq = c.getLinkState(oid, obj_link, computeForwardKinematics=True)[:2]  # the link's centre of mass frame
    rel_p, rel_q = bullet.multiply(*bullet.invert(lp, lq), op, oq)
    cid = c.createConstraint(body, link, oid, obj_link, bullet.JOINT_FIXED, (0, 0, 0), rel_p, (0, 0, 0), rel_q, (0, 0, 0, 1))
    c.changeConstraint(cid, maxForce=GRASP_MAX_FORCE)
    world.grasps[key] = (obj, cid)
    world.grasp_rel[key] = (rel_p, rel_q)
    world.grasp_parent[key] = (body, link)
    world.grasp_link[key] = obj_link


def release(world: SimWorld, hand: str) -> None:
    """Remove a hand's grasp constraint (the object then rests on the fingers or falls)."""
    g = world.grasps.pop(hand, None)
    world.grasp_rel.pop(hand, None)
    world.grasp_parent.pop(hand, None)
    world.grasp_link.pop(hand, None)
    if g is not None:
        world.client.removeConstraint(g[1])


def carry_held(world: SimWorld) -> None:
    """After teleporting joints, put each object the robot holds back at its pose relative to the hand."""
    for hand, (obj, _) in world.grasps.items():
        if hand not in TOOL_LINKS or world.grasp_link.get(hand, -1) != -1:
            continue  # held by a person, or a link of a fixed body (a door): the robot's joints do not carry it
        rel_p, rel_q = world.grasp_rel[hand]
        p, q = bullet.multiply(*world.tool_pose(hand), rel_p, rel_q)
        world.client.resetBasePositionAndOrientation(world.body_id(obj), p, q)
        world.client.resetBaseVelocity(world.body_id(obj), (0, 0, 0), (0, 0, 0))
