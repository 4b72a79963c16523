"""The samplers of the geometric loop (issue 12): grasps, placements and base stances from perceived boxes
only -- lazy, unbounded, seeded, the most natural first."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from stamp.planner.motion.geometry import levelling, matrix_from_rpy
from stamp.planner.motion.message import AffordanceMsg, Pose6D
from stamp.planner.motion.samplers import FLOOR_CLEARANCE, _corners, grasps, placements, stances
from stamp.sim.types import HandGeometry

# the gripper of sim/assets/robot (stamp.sim.robot.Robot.hand_geometry reads the same off the model)
HAND = HandGeometry(0.102, (((0.0, -0.056, -0.009), (0.025, 0.01, 0.06)), ((0.0, 0.056, -0.009), (0.025, 0.01, 0.06))),
                    ((0.0, 0.0, -0.06), (0.05, 0.12, 0.04)))
SHOULDER = (0.05, -0.22, 1.05)


def box(name: str, xyz, size, yaw: float = 0.0, kind: str = "wrap", round_: bool = False) -> AffordanceMsg:
    return AffordanceMsg(name, kind, Pose6D(tuple(xyz), (0.0, 0.0, yaw)), tuple(size), True, round_)


def lowest(g) -> float:
    return float(np.min(g.pos[2] + _corners(HAND) @ g.rot.T[:, 2]))


def test_the_hand_closes_only_across_what_it_fits_and_keeps_clear_of_the_support() -> None:
    carton = box("carton", (0.5, -0.2, 0.81), (0.065, 0.065, 0.16), yaw=0.4)
    first = list(itertools.islice(grasps([carton], HAND, SHOULDER, floor_z=0.73, seed=1), 300))
    assert len(first) == 300  # unbounded: grid first, then random batches
    r = matrix_from_rpy((0.0, 0.0, 0.4))
    for g in first:
        across = abs(float(g.rot[:, 1] @ r[:, 0])), abs(float(g.rot[:, 1] @ r[:, 1])), abs(float(g.rot[:, 1] @ r[:, 2]))
        assert max(across) > 0.999, "a box is taken across its faces (its diagonal is wider than the hand)"
        assert abs(float(g.rot[:, 1] @ r[:, 2])) < 0.5, "never along its 16 cm height"
        assert lowest(g) >= 0.73 + FLOOR_CLEARANCE - 1e-9, "fingers or palm into the table"


def test_a_round_part_is_taken_from_any_side_and_the_robot_side_comes_first() -> None:
    cup = box("cup", (0.5, 0.1, 0.78), (0.084, 0.084, 0.10), round_=True)
    first = list(itertools.islice(grasps([cup], HAND, SHOULDER, floor_z=0.73), 200))
    yaws = {round(math.degrees(math.atan2(g.approach[1], g.approach[0]))) for g in first if abs(g.approach[2]) < 0.1}
    assert len(yaws) >= 8, "round: level approaches all round it"
    best = first[0]
    want = math.atan2(0.1 - SHOULDER[1], 0.5 - SHOULDER[0])
    assert abs(math.atan2(best.approach[1], best.approach[0]) - want) < math.radians(25) and abs(best.approach[2]) < 0.2
    assert [g.cost for g in first[:50]] == sorted(g.cost for g in first[:50])


def test_a_thin_flat_part_is_pinched_from_above_never_with_a_finger_under_it() -> None:
    # a brush head lying flat: 3 cm thick, 7 cm wide, 9 cm long, on a table at 0.73
    head = box("head", (0.5, 0.0, 0.745), (0.09, 0.07, 0.03))
    first = list(itertools.islice(grasps([head], HAND, SHOULDER, floor_z=0.73), 100))
    assert first, "some grasp fits"
    for g in first:
        assert lowest(g) >= 0.73 + FLOOR_CLEARANCE - 1e-9
        assert abs(float(g.rot[:, 1][2])) < 0.5, "closing across the thin (vertical) axis puts a finger into the table"


def test_a_handle_bar_is_taken_round_the_bar_not_along_it() -> None:
    bar = box("handle", (0.8, -1.67, 0.764), (0.09, 0.02, 0.012), kind="grasp")  # long along x
    for g in itertools.islice(grasps([bar], HAND, (0.37, -1.44, 1.05), floor_z=0.73), 120):
        assert abs(float(g.rot[:, 1][0])) < 1e-6, "the fingers close across the bar's section"


def test_the_sampler_is_seeded() -> None:
    cup = box("cup", (0.5, 0.1, 0.78), (0.084, 0.084, 0.10), round_=True)
    a = [g.pos.tolist() for g in itertools.islice(grasps([cup], HAND, SHOULDER, 0.73, seed=3), 400)]
    b = [g.pos.tolist() for g in itertools.islice(grasps([cup], HAND, SHOULDER, 0.73, seed=3), 400)]
    c = [g.pos.tolist() for g in itertools.islice(grasps([cup], HAND, SHOULDER, 0.73, seed=4), 400)]
    assert a == b and a != c


def test_places_lie_on_the_free_area_of_the_surface_shrunk_by_the_footprint_nearest_first() -> None:
    shelf = AffordanceMsg("shelf", "support", Pose6D((2.39, 1.2, 0.86)), (0.40, 0.54, 0.02))
    milk = (2.32, 1.17, 2.39, 1.24)  # xy box of what stands there already
    near = (2.25, 1.2)
    got = list(itertools.islice(placements(shelf, (0.035, 0.035), (0.0, 0.0), 0.0, [milk], near, seed=0), 200))
    assert got
    r = math.hypot(0.035, 0.035)
    for p in got:
        assert abs(p.xyz[0] - 2.39) <= 0.20 - r + 1e-9 and abs(p.xyz[1] - 1.2) <= 0.27 - r + 1e-9
        assert p.xyz[2] == 0.85  # on the surface (the support box's bottom face)
        ex = 0.035 * (abs(math.cos(p.yaw)) + abs(math.sin(p.yaw)))
        assert not (p.xyz[0] - ex < milk[2] and milk[0] < p.xyz[0] + ex and p.xyz[1] - ex < milk[3] and milk[1] < p.xyz[1] + ex)
    grid = [p.cost for p in got[:40]]
    assert grid == sorted(grid)


def test_stances_face_the_target_from_within_reach_free_on_the_map() -> None:
    table = (0.35, -0.6, 1.15, 0.6)

    def free(q) -> bool:  # the base (half 0.28) off the table
        return not (table[0] - 0.28 < q[0] < table[2] + 0.28 and table[1] - 0.28 < q[1] < table[3] + 0.28)

    target = (0.5, 0.1, 0.8)
    got = list(itertools.islice(stances(target, (0.22, 0.45), free, home_yaw=math.pi, seed=0, offset=(0.05, -0.22)), 100))
    assert got and all(free(s.pose) for s in got)
    for s in got:
        x, y, yaw = s.pose
        wx, wy = x + 0.05 * math.cos(yaw) + 0.22 * math.sin(yaw), y + 0.05 * math.sin(yaw) - 0.22 * math.cos(yaw)
        assert 0.22 - 1e-9 <= math.hypot(wx - target[0], wy - target[1]) <= 0.45 + 1e-9
    x, y, yaw = got[0].pose
    assert x < table[0] and abs(math.atan2(target[1] - y, target[0] - x) - yaw) < math.radians(40)  # from the robot's side, facing it


@pytest.mark.parametrize("rpy", [(0.05, 0.0, 0.3), (0.0, -0.04, -2.0), (0.03, 0.02, 1.0), (0.0, 0.0, 0.7)])
def test_levelling_takes_the_tilt_out_and_keeps_the_heading(rpy):
    # a loaded tray is offered level: the smallest turn that brings its up axis back to the vertical
    m = matrix_from_rpy(rpy)
    fixed = levelling(m) @ m
    assert np.allclose(fixed[:, 2], (0.0, 0.0, 1.0), atol=1e-9)
    assert math.atan2(fixed[1, 0], fixed[0, 0]) == pytest.approx(rpy[2], abs=0.01)  # the heading stays (nearly)
    tilt = math.acos(max(-1.0, min(1.0, m[2, 2])))
    angle = math.acos(max(-1.0, min(1.0, (np.trace(levelling(m)) - 1) / 2)))
    assert angle == pytest.approx(tilt, abs=1e-9)  # no more turn than the tilt itself
