"""The OMPL core against a small PyBullet scene of its own: a KUKA iiwa beside a box wall."""

from __future__ import annotations

import math
import time

import pybullet
import pybullet_data
import pytest
from pybullet_utils.bullet_client import BulletClient

from stamp.planner.motion.ompl_backend import JointSpace, PlanOptions, plan_joints, plan_se2
from stamp.planner.motion.timing import time_parameterize
from stamp.sim.collision import make_body_validity_fn

JOINTS = tuple(f"lbr_iiwa_joint_{i}" for i in range(1, 8))
START = (-1.2, 0.6, 0.0, -1.0, 0.0, 0.8, 0.0)
GOAL = (1.2, 0.6, 0.0, -1.0, 0.0, 0.8, 0.0)


@pytest.fixture()
def scene():
    c = BulletClient(connection_mode=pybullet.DIRECT)
    c.setAdditionalSearchPath(pybullet_data.getDataPath())
    robot = c.loadURDF("kuka_iiwa/model.urdf", useFixedBase=True)
    wall = c.createMultiBody(0, c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.45]), basePosition=[0.6, 0.0, 0.45])
    yield c, robot, wall
    c.disconnect()


def _space(c, robot) -> JointSpace:
    lo, hi = [], []
    for j in range(7):
        info = c.getJointInfo(robot, j)
        lo.append(info[8])
        hi.append(info[9])
    return JointSpace(JOINTS, tuple(lo), tuple(hi))


def _dense_ok(valid, path, step=0.005) -> bool:
    for a, b in zip(path, path[1:]):
        n = max(1, int(math.dist(a, b) / step))
        for k in range(n + 1):
            if not valid(tuple(x + (y - x) * k / n for x, y in zip(a, b))):
                return False
    return True


def test_blocked_straight_line_needs_the_planner(scene):
    c, robot, wall = scene
    valid = make_body_validity_fn(c, robot, JOINTS, [wall])
    with valid.preserved():
        assert valid(START) and valid(GOAL)
        res = plan_joints(_space(c, robot), valid, START, [GOAL], PlanOptions(seed=3, time_limit=2.0))
        assert res.ok and res.status == "exact", res
        assert res.path[0] == START and res.path[-1] == GOAL
        assert _dense_ok(valid, res.path)
        assert res.checks > 10


def test_free_straight_line_is_taken_and_seeded_runs_repeat(scene):
    c, robot, wall = scene
    valid = make_body_validity_fn(c, robot, JOINTS, [wall])
    near = (-1.0, 0.5, 0.1, -1.1, 0.0, 0.8, 0.0)
    with valid.preserved():
        res = plan_joints(_space(c, robot), valid, START, [near], PlanOptions())
        assert res.status == "straight" and res.path == (START, near)
        no_try = PlanOptions(straight_first=False, seed=5)
        a = plan_joints(_space(c, robot), valid, START, [GOAL], no_try)
        b = plan_joints(_space(c, robot), valid, START, [GOAL], no_try)
        assert a.ok and a.path == b.path


def test_the_budget_is_checks_so_a_slow_machine_plans_the_same(scene):
    c, robot, wall = scene
    valid = make_body_validity_fn(c, robot, JOINTS, [wall])

    def slow(q):  # the same checks, each 1.2 ms slower: a (very) loaded machine
        t = time.perf_counter() + 1.2e-3
        while time.perf_counter() < t:
            pass
        return valid(q)

    opts = PlanOptions(straight_first=False, seed=7, time_limit=0.25)  # a budget of 1000 checks
    with valid.preserved():
        fast = plan_joints(_space(c, robot), valid, START, [GOAL], opts)
        loaded = plan_joints(_space(c, robot), slow, START, [GOAL], opts)
    assert fast.ok and loaded.ok
    assert fast.path == loaded.path and fast.checks == loaded.checks
    # no way round the wall in a narrow joint box: the check budget stops the search, not the
    # (long) time limit (a search stopped by time would have spent tens of thousands of checks)
    sp = _space(c, robot)
    tight = JointSpace(sp.names, (-1.3, 0.55, -0.05, -1.05, -0.05, 0.75, -0.05), (1.3, 0.65, 0.05, -0.95, 0.05, 0.85, 0.05))
    with valid.preserved():
        short = plan_joints(tight, valid, START, [GOAL], PlanOptions(seed=7, time_limit=10.0, max_checks=400))
    assert not short.ok and short.reason == "no path within the time limit"
    assert 400 <= short.checks < 1600


def test_goal_in_collision_and_no_path_are_reasons(scene):
    c, robot, wall = scene
    valid = make_body_validity_fn(c, robot, JOINTS, [wall])
    into_wall = (0.0, 0.9, 0.0, -0.6, 0.0, 0.5, 0.0)
    with valid.preserved():
        assert not valid(into_wall)
        res = plan_joints(_space(c, robot), valid, START, [into_wall], PlanOptions())
        assert not res.ok and res.reason == "goal in collision"
        # a joint box too narrow to go around the wall: the planner must give up at its limit
        sp = _space(c, robot)
        tight = JointSpace(sp.names, (-1.3, 0.55, -0.05, -1.05, -0.05, 0.75, -0.05), (1.3, 0.65, 0.05, -0.95, 0.05, 0.85, 0.05))
        res = plan_joints(tight, valid, START, [GOAL], PlanOptions(time_limit=0.2))
        assert not res.ok and res.reason == "no path within the time limit"


def test_held_body_moves_with_the_link_and_collides(scene):
    c, robot, wall = scene
    for j, v in zip(range(7), START):
        c.resetJointState(robot, j, v)
    ee = c.getLinkState(robot, 6)[4]
    held = c.createMultiBody(0.1, c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.04, 0.25, 0.04]), basePosition=[ee[0], ee[1], ee[2] - 0.1])
    plain = make_body_validity_fn(c, robot, JOINTS, [wall, held])
    carrying = make_body_validity_fn(c, robot, JOINTS, [wall, held], held=[(held, "lbr_iiwa_link_7")])
    with carrying.preserved():
        # a pose where the bare arm clears the wall but the long held bar reaches into it
        probe = (-0.22,) + START[1:]
        free_bare = make_body_validity_fn(c, robot, JOINTS, [wall])(probe)
        assert free_bare and not carrying(probe)
        assert math.dist(c.getBasePositionAndOrientation(held)[0], c.getLinkState(robot, 6)[4]) < 0.3
    assert plain.checks == 0
    assert math.dist(c.getBasePositionAndOrientation(held)[0], (ee[0], ee[1], ee[2] - 0.1)) < 1e-6


def test_time_parameterization_respects_limits_and_ends_on_the_path():
    path = [(0.0, 0.0), (1.0, 0.5), (1.0, -0.5)]
    traj = time_parameterize(("a", "b"), path, (1.0, 0.5), (2.0, 2.0), dt=0.01)
    assert traj.positions[0] == path[0] and traj.positions[-1] == path[-1]
    for (t0, p0), (t1, p1) in zip(zip(traj.times, traj.positions), zip(traj.times[1:], traj.positions[1:])):
        for i, vmax in enumerate((1.0, 0.5)):
            assert abs(p1[i] - p0[i]) / (t1 - t0) <= vmax * 1.01
    # the first segment is straight: b/a stays 0.5 along it
    for p in traj.positions[1:]:
        if p[0] < 0.99:
            assert abs(p[1] - 0.5 * p[0]) < 1e-6


def test_se2_rrtstar_goes_round_an_obstacle():
    def valid(q):
        x, y, _ = q
        return not (abs(x) < 0.3 and abs(y) < 1.0)

    res = plan_se2((-2, -2, 2, 2), valid, (-1.0, 0.0, 0.0), (1.0, 0.0, math.pi / 2), PlanOptions(planner="rrtstar", time_limit=0.3, max_checks=20000, seed=1))
    assert res.ok and res.status == "exact"
    assert _dense_ok(valid, res.path, step=0.01)
    assert res.path[-1][:2] == (1.0, 0.0)
    assert abs(math.remainder(res.path[-1][2] - math.pi / 2, 2 * math.pi)) < 1e-9


def test_a_grazed_body_may_be_touched_only_as_deep_as_it_allows(scene):
    c, robot, wall = scene
    for j, v in zip(range(7), START):
        c.resetJointState(robot, j, v)
    ee = c.getLinkState(robot, 6)[4]
    box = c.createMultiBody(0, c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.05]), basePosition=ee)

    def depth_at(dx: float) -> float:  # the box dx beside the last link: how far the arm reaches into it
        c.resetBasePositionAndOrientation(box, (ee[0] + dx, ee[1], ee[2]), (0, 0, 0, 1))
        pts = c.getClosestPoints(robot, box, 0.05)
        return -min(p[8] for p in pts) if pts else -0.05

    lo, hi = 0.0, 0.3  # the box slid out along x until the arm reaches 6 mm into it
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if depth_at(mid) > 0.006 else (lo, mid)
    depth = depth_at(hi)
    assert 0.004 < depth < 0.007
    plain = make_body_validity_fn(c, robot, JOINTS, [wall, box])
    brushed = make_body_validity_fn(c, robot, JOINTS, [wall, box], graze={box: depth + 0.002})
    pressed = make_body_validity_fn(c, robot, JOINTS, [wall, box], graze={box: depth - 0.002})
    with plain.preserved():
        assert not plain(START)
        assert brushed(START)
        assert not pressed(START) and pressed.last_hit == f"body{box}"


def test_a_body_kept_clear_of_is_kept_that_far_and_the_others_only_untouched(scene):
    c, robot, wall = scene
    for j, v in zip(range(7), START):
        c.resetJointState(robot, j, v)
    ee = c.getLinkState(robot, 6)[4]
    shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.05])
    box, near = c.createMultiBody(0, shape, basePosition=ee), c.createMultiBody(0, shape, basePosition=(2.0, 2.0, 0.05))

    def slide(body: int, sign: float, want: float) -> float:  # slid out along x until the arm is ``want`` from it
        def gap(dx: float) -> float:
            c.resetBasePositionAndOrientation(body, (ee[0] + sign * dx, ee[1], ee[2]), (0, 0, 0, 1))
            pts = c.getClosestPoints(robot, body, 0.2)
            return min(p[8] for p in pts) if pts else 0.2

        lo, hi = 0.0, 0.4
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if gap(mid) < want else (lo, mid)
        return gap(hi)

    c.resetBasePositionAndOrientation(wall, (3.0, -3.0, 0.45), (0, 0, 0, 1))  # out of the way
    gap = slide(box, 1.0, 0.006)
    assert 0.005 < gap < 0.007
    bodies = [wall, box, near]
    plain = make_body_validity_fn(c, robot, JOINTS, bodies)
    roomy = make_body_validity_fn(c, robot, JOINTS, bodies, clear={box: gap - 0.002})
    tight = make_body_validity_fn(c, robot, JOINTS, bodies, clear={box: gap + 0.002})
    with plain.preserved():
        assert plain(START) and roomy(START)
        assert not tight(START) and tight.last_hit == f"body{box}"  # found though the boxes do not overlap
        near_gap = slide(near, -1.0, 0.002)  # another body 2 mm off the arm: untouched, so free to all but...
        assert 0.001 < near_gap < 0.003
        assert plain(START) and roomy(START)
        assert not make_body_validity_fn(c, robot, JOINTS, bodies, clear={near: 0.004})(START)  # ... one that keeps clear of it


def test_a_start_a_hair_past_a_joint_limit_is_planned_from_and_one_far_past_is_said_to_be(scene):
    # the sim holds a joint against its limit a hair past it (right_j4 at 2.5 + 1e-5 after setting the juice
    # aside, case 8 wide seed 45): OMPL dropped such a start without a word and every query of the milk's
    # pick "timed out" after 3 checks
    c, robot, wall = scene
    valid = make_body_validity_fn(c, robot, JOINTS, [wall])
    sp = _space(c, robot)
    opts = PlanOptions(seed=3, time_limit=2.0, straight_first=False)
    hair = JointSpace(sp.names, (START[0] + 1e-5, *sp.lower[1:]), sp.upper)
    with valid.preserved():
        res = plan_joints(hair, valid, START, [GOAL], opts)
        assert res.ok and res.status == "exact", res
        assert res.path[0] == START and res.path[-1] == GOAL
        assert all(hair.lower[0] <= q[0] for q in res.path[1:])
        far = JointSpace(sp.names, (START[0] + 0.1, *sp.lower[1:]), sp.upper)
        off = plan_joints(far, valid, START, [GOAL], opts)
        assert not off.ok and off.status == "start_off_limits" and off.reason == "start outside the joint limits"


def test_the_base_map_says_what_each_box_test_says() -> None:
    """base_validity (the boxes laid out once, the turn taken once per pose) agrees with rect_hits_box pose by pose."""
    import random

    from stamp.planner.motion.floor import ARMS_CENTRE, ARMS_HALF, BASE_CLEARANCE, BASE_HALF, base_validity, rect_hits_box

    rng = random.Random(4)

    def box() -> tuple[float, float, float, float]:
        x, y = rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)
        return (x, y, x + rng.uniform(0.05, 0.8), y + rng.uniform(0.05, 0.8))

    hits = 0
    for _ in range(300):
        low, tall = [box() for _ in range(rng.randint(0, 4))], [box() for _ in range(rng.randint(0, 2))]
        valid = base_validity(low, tall=tall)
        x, y, yaw = rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(-4.0, 4.0)
        hx, hy = BASE_HALF[0] + BASE_CLEARANCE, BASE_HALF[1] + BASE_CLEARANCE
        c, s = math.cos(yaw), math.sin(yaw)
        arms = (x + ARMS_CENTRE[0] * c - ARMS_CENTRE[1] * s, y + ARMS_CENTRE[0] * s + ARMS_CENTRE[1] * c)
        hit = (any(rect_hits_box(x, y, yaw, hx, hy, b) for b in low + tall)
               or any(rect_hits_box(*arms, yaw, ARMS_HALF[0] + BASE_CLEARANCE, ARMS_HALF[1] + BASE_CLEARANCE, b) for b in tall))
        hits += hit
        assert valid((x, y, yaw)) == (not hit)
    assert 30 < hits < 270  # both answers were asked for
