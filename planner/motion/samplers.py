"""Samplers of the geometric loop: grasps, placements and base stances, drawn lazily from what
perception reports (affordance boxes, support surfaces, the floor map), never from object classes.

Each sampler is an unbounded, seeded generator. It first yields a fixed grid of the most natural
candidates (cheapest first), then random batches for as long as the caller keeps drawing, each
batch sorted by the same cost. The caller -- a skill of the behavior manager -- draws until its
budget of collision checks is spent and checks every candidate whole before the robot moves.

- :func:`grasps`: tool poses closing across an affordance box the open hand fits across: side
  grasps around it, grasps from above, pinches across the thin axis of flat parts; the open
  fingers and the palm kept clear of the support surface below.
- :func:`placements`: object poses over the free area of a support surface, shrunk by the
  object's footprint.
- :func:`stances`: base poses within the arm's reach of a target, facing it, free on the map;
  cells with room around them first.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import Callable, Iterator, Sequence

import numpy as np

from stamp.planner.motion.geometry import matrix_of, quat_from_matrix, wrap_angle, yaw_of
from stamp.planner.motion.message import AffordanceMsg
from stamp.sim.types import HandGeometry

GRID_YAWS = 16  # approach directions of the first grid around a part
BATCH = 48  # random candidates drawn at a time after the grid
GIVE_UP = 2000  # random candidates in a row that all failed: the sampler has nothing more to give
CLOSE_MARGIN = 0.004  # m: the open hand is this much wider than the part on each side, at least
FLOOR_CLEARANCE = 0.006  # m: the open fingers and the palm stay this high above the support surface
MIN_BITE = 0.015  # m: the fingertips reach at least this far into the part (or through a thinner one)
TIP_PAST = 0.005  # m: natural depth: the fingertips just past the part's far face
UPWARD = 0.5  # an approach rising more steeply than this (z of its direction) comes from below: none


def _cheapest_first(grid: list, draw: Callable[[], list], give_up: int = GIVE_UP) -> Iterator:
    """The grid's candidates by cost, then batches from ``draw`` (``BATCH`` draws each) by cost, until
    ``give_up`` draws in a row gave nothing (every candidate of grasps, placements and stances has a cost)."""
    yield from sorted(grid, key=lambda c: c.cost)
    misses = 0
    while misses < give_up:
        batch = draw()
        misses = 0 if batch else misses + BATCH
        yield from sorted(batch, key=lambda c: c.cost)


@dataclass(frozen=True)
class Grasp:
    """A tool pose that closes the hand across a part: rotation (columns x, y = closing, z = approach)
    and the tool point, in the world frame."""

    part: str  # the affordance box it closes on
    kind: str  # the affordance kind
    rot: np.ndarray
    pos: np.ndarray
    cost: float
    width: float  # the part's width across the closing axis

    @property
    def approach(self) -> np.ndarray:
        return self.rot[:, 2]

    def pose(self, back: float = 0.0) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The tool pose, or the pre-grasp ``back`` metres before it along the approach."""
        p = self.pos - self.approach * back
        return tuple(float(v) for v in p), quat_from_matrix(self.rot)


@dataclass(frozen=True)
class _Family:
    """Grasps of one part closing along one axis ``k``; approaches lie in the plane of ``u`` and ``v``."""

    aff: AffordanceMsg
    centre: np.ndarray
    r: np.ndarray  # the box's axes (columns)
    half: np.ndarray  # its half sizes
    k: np.ndarray
    u: np.ndarray
    v: np.ndarray
    width: float
    bar: np.ndarray | None = None  # an elongated part's long axis: approaching along it costs more


def _extents(fam: _Family, d: np.ndarray) -> np.ndarray:
    """Half the part's extent along each row of ``d`` (a box; a round box's section is an ellipse)."""
    loc = d @ fam.r  # components along the box's axes
    h = fam.half
    if fam.aff.round:
        return np.hypot(h[0] * loc[:, 0], h[1] * loc[:, 1]) + h[2] * np.abs(loc[:, 2])
    return np.abs(loc) @ h


def _families(aff: AffordanceMsg, opening: float, rng: random.Random | None) -> list[_Family]:
    """Closing axes across which the open hand fits: any horizontal one of a round box; any one across a
    bar (a handle: the hand closes round the bar, never along it, where the rest of the part may go on
    past its box); a box's own axes otherwise, never along its longest one if it is elongated."""
    r = matrix_of(aff.pose)
    c = np.asarray(aff.pose.xyz, float)
    half = np.asarray(aff.size, float) / 2
    order = np.argsort(half)
    # a bar: long, and thin across (a handle): closed round in any direction; a long box of a wide
    # section (a carton) is closed across its faces only, a diagonal grip would turn it in the hand
    elongated = half[order[2]] > 1.5 * half[order[1]] and 2 * half[order[1]] <= opening / 2
    axes: list[tuple[np.ndarray, np.ndarray | None]] = []  # (closing axis, the axis approaches must be square to)
    jitter = rng.random() if rng else 0.0
    if aff.round or elongated:  # close across any direction of the section round the long (or round) axis
        long_axis = r[:, 2] if aff.round else r[:, order[2]]
        e1 = r[:, 0] if aff.round else r[:, order[0]]
        e2 = np.cross(long_axis, e1)
        for j in range(6):
            psi = math.pi * (j + jitter) / 6
            axes.append((math.cos(psi) * e1 + math.sin(psi) * e2, long_axis))
        if aff.round:
            axes.append((r[:, 2], None))
    else:
        long_box = half[order[2]] > 1.5 * half[order[1]]
        axes = [(r[:, i], None) for i in range(3) if not (long_box and i == order[2])]
    out = []
    for k, long_axis in axes:
        k = k / np.linalg.norm(k)
        probe = _Family(aff, c, r, half, k, k, k, 0.0)
        width = 2 * float(_extents(probe, k[None, :])[0])
        if width > opening - 2 * CLOSE_MARGIN:
            continue
        if long_axis is not None and not aff.round:  # approaches across the bar first (u), along it last (v)
            u = np.cross(k, long_axis)
        else:
            u = np.cross(k, r[:, 2]) if abs(float(np.dot(k, r[:, 2]))) < 0.9 else r[:, 0]
        u = u / np.linalg.norm(u)
        v = np.cross(k, u)
        bar = long_axis if long_axis is not None and not aff.round else None
        out.append(_Family(aff, c, r, half, k, u, v / np.linalg.norm(v), width, bar))
    return out


def _corners(hand: HandGeometry) -> np.ndarray:
    """The corners of the open pads and the palm in the tool frame (rows)."""
    pts = []
    for c, s in (*hand.pads, hand.palm):
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                for sz in (-0.5, 0.5):
                    pts.append(np.asarray(c) + np.array([sx * s[0], sy * s[1], sz * s[2]]))
    return np.asarray(pts)


def _grasps_of(fam: _Family, hand: HandGeometry, corners: np.ndarray, phi: np.ndarray, depth: np.ndarray | None,
               along: np.ndarray, flip: np.ndarray, floor_z: float, toward: np.ndarray) -> list[Grasp]:
    """The grasps of ``fam`` approaching at angles ``phi`` in its plane, ``along`` (fraction of the half
    extent) off centre across the fingers, at ``depth`` (0..1 of the room; None: the natural depth);
    the ones that do not fit or meet the support are left out. Vectorized over the candidates."""
    a = np.cos(phi)[:, None] * fam.u + np.sin(phi)[:, None] * fam.v
    y = flip[:, None] * fam.k
    x = np.cross(y, a)
    h_a, h_t = _extents(fam, a), _extents(fam, x)
    # along the approach: the palm stays outside the part, the fingertips bite into it
    e_hi = -h_a - hand.palm_front - 0.002
    e_lo = -h_a + np.minimum(2 * h_a, MIN_BITE) - hand.tip
    natural = np.clip(h_a + TIP_PAST - hand.tip, e_lo, e_hi)
    e = natural if depth is None else e_lo + depth * (e_hi - e_lo)
    pos = fam.centre + a * e[:, None] + x * (along * h_t)[:, None]
    low = pos[:, 2] + np.min(corners[:, 0][None, :] * x[:, 2:3] + corners[:, 1][None, :] * y[:, 2:3]
                             + corners[:, 2][None, :] * a[:, 2:3], axis=1)
    ok = (e_lo <= e_hi) & (a[:, 2] <= UPWARD) & (low >= floor_z + FLOOR_CLEARANCE)
    # natural first: from the robot's side (the direction from the shoulder), level, centred
    want = yaw_of(fam.centre[:2] - toward[:2])
    flat = np.hypot(a[:, 0], a[:, 1])  # how horizontal the approach is: from straight above it has no side
    dyaw = np.abs((np.arctan2(a[:, 1], a[:, 0]) - want + math.pi) % (2 * math.pi) - math.pi) * flat
    elevation = np.arcsin(np.clip(-a[:, 2], -1.0, 1.0))
    # an upright part (as tall as it is wide) is natural to take from the side, a flat one from above
    ez = float(_extents(fam, np.array([[0.0, 0.0, 1.0]]))[0])
    eh = float(min(_extents(fam, np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))))
    tilt_cost = 0.8 if ez >= eh else 0.2
    # fingers side by side, not one under the part (gravity holds it on them, nothing below is pinched)
    upright = 0.5 * abs(float(fam.k[2]))
    near = 0.8 * float(np.linalg.norm(fam.centre[:2] - toward[:2]))  # the nearer part first (the tray handle on this hand's side)
    cost = (dyaw + tilt_cost * np.abs(elevation) + upright + near + 0.3 * np.abs(along) + 0.01 * (flip < 0)
            + (0.1 * depth if depth is not None else 0.0))
    if fam.bar is not None:  # tipped along the bar a little is fine; along it from its end is not
        cost = cost + 3.0 * np.maximum(0.0, np.abs(a @ fam.bar) - math.sin(math.radians(45)))
    return [Grasp(fam.aff.name, fam.aff.kind, np.column_stack([x[i], y[i], a[i]]), pos[i], float(cost[i]), fam.width)
            for i in np.nonzero(ok)[0]]


def grasps(parts: Sequence[AffordanceMsg], hand: HandGeometry, toward: Sequence[float], floor_z: float,
           seed: int = 0) -> Iterator[Grasp]:
    """Grasps of ``parts`` (the affordance boxes the hand may take), the most natural first, unbounded.

    :param hand: the gripper's shape (``sim`` reads it off the robot model).
    :param toward: where the arm comes from (its shoulder): grasps from that side cost least.
    :param floor_z: the support surface under the part: fingers and palm stay above it.
    :param seed: seeds the random batches after the grid.
    """
    t = np.asarray(toward, float)
    corners = _corners(hand)
    grid: list[Grasp] = []
    phi = np.repeat(2 * math.pi * np.arange(GRID_YAWS) / GRID_YAWS, 2)
    flip = np.tile([1.0, -1.0], GRID_YAWS)
    for aff in parts:
        for fam in _families(aff, hand.opening, None):
            for off in (0.0, 0.5, -0.5):  # centred on the part; off centre only where centred does not fit
                got = _grasps_of(fam, hand, corners, phi, None, np.full(len(phi), off), flip, floor_z, t)
                grid += got
                if got:
                    break
    rng = random.Random(seed)
    nrng = np.random.default_rng(seed)
    fams = [(aff, _families(aff, hand.opening, rng)) for aff in parts]
    fams = [(aff, fs) for aff, fs in fams if fs]

    def draw() -> list[Grasp]:
        batch: list[Grasp] = []
        for aff, fs in fams:
            if len(fs) > 3:  # closing axes drawn round a part's section: new ones each batch
                fs = _families(aff, hand.opening, rng)
            for fam in fs:
                n = max(4, BATCH // (len(fams) * len(fs)))
                batch += _grasps_of(fam, hand, corners, nrng.uniform(0, 2 * math.pi, n), nrng.uniform(0, 1, n),
                                    nrng.uniform(-0.8, 0.8, n), nrng.choice([1.0, -1.0], n), floor_z, t)
        return batch

    yield from _cheapest_first(grid, draw if fams else list)


@dataclass(frozen=True)
class Placement:
    """Where an object's frame goes on a surface: position (its base on the surface) and yaw."""

    xyz: tuple[float, float, float]
    yaw: float
    cost: float


def _footprint_hits(cx: float, cy: float, yaw: float, half: Sequence[float], boxes: Sequence[Sequence[float]],
                    margin: float) -> bool:
    """The object's footprint (centre, yaw, half sizes) grown by ``margin`` overlaps one of the xy ``boxes``."""
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    ex, ey = half[0] * c + half[1] * s + margin, half[0] * s + half[1] * c + margin
    return any(cx - ex < b[2] and b[0] < cx + ex and cy - ey < b[3] and b[1] < cy + ey for b in boxes)


def placements(surface: AffordanceMsg, half: Sequence[float], centre_offset: Sequence[float], yaw0: float,
               occupied: Sequence[Sequence[float]], near: Sequence[float], seed: int = 0,
               margin: float = 0.012) -> Iterator[Placement]:
    """Object poses over the free area of ``surface`` (a support box; its bottom face is the surface),
    the area shrunk by the object's footprint, nearest ``near`` first; unbounded.

    :param half: the object's footprint half sizes in its own frame (x, y).
    :param centre_offset: the footprint's centre relative to the object's frame, in its frame (x, y).
    :param yaw0: the object's yaw now (kept, or turned a little).
    :param occupied: xy boxes (x0, y0, x1, y1) of what stands on the surface already.
    :param near: the xy the object should stay near (where it stands now, say).
    """
    r = matrix_of(surface.pose)
    c = np.asarray(surface.pose.xyz, float)
    sx, sy = surface.size[0] / 2, surface.size[1] / 2
    top = float(c[2] - surface.size[2] / 2)
    reach = math.hypot(half[0], half[1])  # the footprint turned any way stays within this radius
    rng = random.Random(seed)
    nx, ny = float(near[0]), float(near[1])

    def make(u: float, w: float, yaw: float) -> Placement | None:
        p = c + r[:, 0] * u + r[:, 1] * w
        cs, sn = math.cos(yaw), math.sin(yaw)
        off = (centre_offset[0] * cs - centre_offset[1] * sn, centre_offset[0] * sn + centre_offset[1] * cs)
        fx, fy = float(p[0]), float(p[1])
        if _footprint_hits(fx, fy, yaw, half, occupied, margin):
            return None
        cost = math.hypot(fx - nx, fy - ny) + 0.05 * abs(wrap_angle(yaw - yaw0))
        return Placement((fx - off[0], fy - off[1], top), yaw, cost)

    lim_u, lim_w = sx - reach, sy - reach
    if lim_u < 0 or lim_w < 0:
        return
    n = 9
    grid = [make(-lim_u + 2 * lim_u * i / (n - 1), -lim_w + 2 * lim_w * j / (n - 1), yaw0) for i in range(n) for j in range(n)]

    def draw() -> list[Placement]:  # a full surface yields nothing more
        got = [make(rng.uniform(-lim_u, lim_u), rng.uniform(-lim_w, lim_w), yaw0 + rng.uniform(-0.6, 0.6)) for _ in range(BATCH)]
        return [p for p in got if p is not None]

    yield from _cheapest_first([p for p in grid if p is not None], draw)


@dataclass(frozen=True)
class Stance:
    """A base pose (x, y, yaw) and its cost (lower first)."""

    pose: tuple[float, float, float]
    cost: float


def stances(target: Sequence[float], reach: tuple[float, float], valid: Callable[[Sequence[float]], bool],
            home_yaw: float, roomy: Callable[[Sequence[float]], bool] | None = None, seed: int = 0,
            offset: Sequence[float] = (0.0, 0.0), spread: float = math.pi) -> Iterator[Stance]:
    """Base poses from which a point ``offset`` in front of the base (base frame: the arm's working
    point) lies at a distance in ``reach`` from ``target``, the base facing it; free on the floor map
    (``valid``). The side ``home_yaw`` (from the target towards the robot) first, cells that are
    also ``roomy`` (free with a wider margin) before cramped ones; unbounded.

    :param spread: how far round from ``home_yaw`` (rad, either way) stances are drawn.
    """
    tx, ty = float(target[0]), float(target[1])
    lo, hi = reach
    rng = random.Random(seed)

    def make(side: float, dist: float, turn: float) -> Stance | None:
        a = home_yaw + side
        yaw = wrap_angle(a + math.pi + turn)  # facing the target (turned a little)
        cs, sn = math.cos(yaw), math.sin(yaw)
        # the working point (offset in the base frame) at ``dist`` from the target, on the side ``a``
        wx, wy = tx + math.cos(a) * dist, ty + math.sin(a) * dist
        x = wx - (offset[0] * cs - offset[1] * sn)
        y = wy - (offset[0] * sn + offset[1] * cs)
        q = (x, y, yaw)
        if not valid(q):
            return None
        cramped = roomy is not None and not roomy(q)
        return Stance(q, abs(side) * 0.6 + abs(turn) * 0.4 + 0.5 * (dist - lo) + (1.0 if cramped else 0.0))

    grid = []
    sides = sorted({round(s, 6) for k in range(13) for s in (k * spread / 12, -k * spread / 12)}, key=abs)
    for side in sides:
        for f in (0.0, 0.25, 0.5, 0.75, 1.0):
            for turn in (0.0, 0.3, -0.3):
                st = make(side, lo + f * (hi - lo), turn)
                if st is not None:
                    grid.append(st)

    def draw() -> list[Stance]:
        got = [make(rng.uniform(-spread, spread), rng.uniform(lo, hi), rng.uniform(-0.5, 0.5)) for _ in range(BATCH)]
        return [st for st in got if st is not None]

    yield from _cheapest_first(grid, draw, give_up=5000)
