"""Collision checking for motion planning: a robot configuration -> valid or not.

The planner sees only a function ``Callable[[Sequence[float]], bool]`` over the joints it plans
(STYLE.md §5). Each call resets those joints (no physics step), moves a held object rigidly with its
hand, and asks PyBullet for contacts: robot vs the world's obstacles (broadphase AABB overlap first,
exact ``getClosestPoints`` only on overlapping pairs) and robot vs itself (adjacent links excluded).
Wrap planning in :meth:`ValidityFn.preserved` so the world is exactly as before afterwards.
"""

from __future__ import annotations

import contextlib
import math
import weakref
from dataclasses import dataclass
from collections import Counter
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

Validity = Callable[[Sequence[float]], bool]


@dataclass(frozen=True)
class HeldBody:
    """A body carried rigidly by a robot link (the tool link of the hand that holds it)."""

    body: int
    link: int  # robot link the body moves with
    rel_pos: tuple[float, float, float]  # body pose in the link frame
    rel_orn: tuple[float, float, float, float]
    touching_links: frozenset[int]  # robot links allowed to touch it (the gripper)


@dataclass(frozen=True)
class _Model:
    """A body's joint tree as PyBullet has it (it never changes while the body exists)."""

    link_names: dict[str, int]  # link name -> index (-1: the base)
    joint_index: dict[str, int]  # joint name -> index
    parents: dict[int, int]  # link -> parent link
    has_col: dict[int, bool]  # link -> whether it has a collision shape
    subtrees: dict[int, frozenset[int]]  # link -> it and the links below it, as they are asked for


_MODELS: "weakref.WeakKeyDictionary[Any, dict[tuple[Any, ...], _Model]]" = weakref.WeakKeyDictionary()


def _model(client: Any, robot: int) -> _Model:
    """The joint tree of body ``robot``, read once per client (validity functions are made by the hundred:
    reading it each time was most of their cost). Keyed by the body's name and joint count too, so a
    body id used again after a removal is read afresh."""
    n = client.getNumJoints(robot)
    body = client.getBodyInfo(robot)
    key = (robot, n, body)
    models = _MODELS.setdefault(client, {})
    if key not in models:
        infos = [client.getJointInfo(robot, j) for j in range(n)]
        links = {body[0].decode(): -1}
        links.update({info[12].decode(): j for j, info in enumerate(infos)})
        models[key] = _Model(links, {info[1].decode(): j for j, info in enumerate(infos)},
                             {j: info[16] for j, info in enumerate(infos)},
                             {link: len(client.getCollisionShapeData(robot, link)) > 0 for link in range(-1, n)}, {})
    return models[key]


def _link_names(client: Any, robot: int) -> dict[str, int]:
    return _model(client, robot).link_names


def _joint_index(client: Any, robot: int) -> dict[str, int]:
    return _model(client, robot).joint_index


def _parents(client: Any, robot: int) -> dict[int, int]:
    return _model(client, robot).parents


def subtree(client: Any, robot: int, root: int) -> frozenset[int]:
    """The link ``root`` and every link below it."""
    model = _model(client, robot)
    if root not in model.subtrees:
        model.subtrees[root] = _below(model.parents, root)
    return model.subtrees[root]


def _below(parents: dict[int, int], root: int) -> frozenset[int]:
    out = {root}
    changed = True
    while changed:
        changed = False
        for child, parent in parents.items():
            if parent in out and child not in out:
                out.add(child)
                changed = True
    return frozenset(out)


def _has_collision(client: Any, robot: int, link: int) -> bool:
    return _model(client, robot).has_col.get(link, False)


def _collision_parent(parents: dict[int, int], has_col: dict[int, bool], link: int) -> int:
    """The nearest ancestor with a collision shape: links with no shape (virtual joints) are skipped."""
    p = parents.get(link, -1)
    while p != -1 and not has_col.get(p, False):
        p = parents.get(p, -1)
    return p


def self_collision_pairs(client: Any, robot: int, moving: frozenset[int]) -> tuple[tuple[int, int], ...]:
    """Link pairs to test for self-collision: at least one moving, not adjacent, both with shapes.

    Adjacent means joined by one or two joints, counting through shape-less links, since a parent
    and its child touch at the joint by construction (and two limbs at a sharply bent elbow). Pairs already touching in the current (home) state
    are left out too: the model asserts no self-contact there, so such contact is the model's
    design (finger pads on a palm), not a collision.
    """
    parents = _parents(client, robot)
    links = [-1, *parents.keys()]
    has_col = {link: _has_collision(client, robot, link) for link in links}
    col_links = [link for link in links if has_col[link]]
    adjacent = set()
    for link in col_links:  # parent and grandparent: an elbow's two limbs meet when it bends far
        p = _collision_parent(parents, has_col, link)
        adjacent.add((min(link, p), max(link, p)))
        if p != -1:
            g = _collision_parent(parents, has_col, p)
            adjacent.add((min(link, g), max(link, g)))
    boxes = {link: client.getAABB(robot, link) for link in col_links}
    pairs = []
    for i, a in enumerate(col_links):
        for b in col_links[i + 1 :]:
            if (a, b) in adjacent or (a not in moving and b not in moving):
                continue
            (alo, ahi), (blo, bhi) = boxes[a], boxes[b]
            apart = any(alo[k] > bhi[k] or blo[k] > ahi[k] for k in range(3))  # then they cannot touch
            if not apart and client.getClosestPoints(robot, robot, 0.0, a, b):
                continue
            pairs.append((a, b))
    return tuple(pairs)


class ValidityFn:
    """Callable validity check over a fixed list of robot joints; counts its calls."""

    def __init__(
        self,
        client: Any,
        robot: int,
        joint_indices: Sequence[int],
        obstacles: Sequence[int],
        held: Sequence[HeldBody] = (),
        margin: float = 0.0,
        max_tilt: float | None = None,
        names: Mapping[int, str] | None = None,
        graze: Mapping[int, float] | None = None,
        clear: Mapping[int, float] | None = None,
    ) -> None:
        self.client = client
        self.robot = robot
        self.joints = tuple(joint_indices)
        self.obstacles = frozenset(obstacles) - {robot} - {h.body for h in held}
        self.held = tuple(held)
        self.margin = margin
        self.max_tilt = max_tilt  # rad: keep held bodies upright (None: any orientation)
        self.graze = dict(graze or {})  # body -> how deep (m) it may be touched (a target the open fingers brush)
        self.clear = dict(clear or {})  # body -> how far (m) the robot keeps from it (what a fast motion passes by)
        # the distance each such body is queried at (others: the margin), and how far the boxes are grown to find them
        self._bound = {**{b: -d for b, d in self.graze.items()}, **self.clear}
        self._box_m = max([margin, *self.clear.values()])
        self.checks = 0
        self.names = dict(names or {})  # body id -> scene name, for reporting what blocked
        self.hits: Counter[str] = Counter()  # what the rejected configurations touched: scene names, "self", "tilt"
        self.last_hit = ""
        self._held_ids = frozenset(h.body for h in self.held)
        moving: set[int] = set()
        for j in self.joints:
            moving |= subtree(client, robot, j)
        self.moving_links = frozenset(moving)
        self.robot_links = frozenset(
            link for link in range(-1, client.getNumJoints(robot)) if _has_collision(client, robot, link)
        )
        self.moving_col = tuple(sorted(self.moving_links & self.robot_links))
        self.self_pairs = self_collision_pairs(client, robot, self.moving_links)
        # the broadphase of the robot against itself as array lookups: row k of the boxes is link _links[k]
        self._links = tuple(sorted(self.robot_links))
        row = {link: k for k, link in enumerate(self._links)}
        self._pair_a = np.array([row[a] for a, _ in self.self_pairs], dtype=np.intp)
        self._pair_b = np.array([row[b] for _, b in self.self_pairs], dtype=np.intp)
        self._bind()

    def _bind(self) -> None:
        """Raw pybullet functions bound to this client: BulletClient's per-call lookup costs ~2 us each."""
        import functools

        import pybullet as p

        cid = getattr(self.client, "_client", 0)
        self._cid = cid
        # one call for all joints: resetting them one by one costs ~20 us a joint, all at once ~30 us in all
        self._reset = functools.partial(p.resetJointStatesMultiDof, physicsClientId=cid)
        self._joint_list = list(self.joints)
        self._aabb = functools.partial(p.getAABB, physicsClientId=cid)
        self._overlap = functools.partial(p.getOverlappingObjects, physicsClientId=cid)
        self._closest = functools.partial(p.getClosestPoints, physicsClientId=cid)
        self._link_state = functools.partial(p.getLinkState, physicsClientId=cid)
        self._multiply = functools.partial(p.multiplyTransforms, physicsClientId=cid)
        self._reset_base = functools.partial(p.resetBasePositionAndOrientation, physicsClientId=cid)
        self._held_links = {h.body: tuple(range(-1, self.client.getNumJoints(h.body))) for h in self.held}

    def set(self, q: Sequence[float]) -> None:
        """Put the robot (and what it holds) at ``q`` without stepping physics."""
        self._reset(self.robot, self._joint_list, [[float(v)] for v in q])
        for h in self.held:
            ls = self._link_state(self.robot, h.link, computeForwardKinematics=True)
            pos, orn = self._multiply(ls[4], ls[5], h.rel_pos, h.rel_orn)
            self._reset_base(h.body, pos, orn)

    def _world_contact(self, body: int, link: int, aabb: Any, skip: frozenset[int] = frozenset()) -> bool:
        m, g = self.margin, self._box_m
        lo = (aabb[0][0] - g, aabb[0][1] - g, aabb[0][2] - g)
        hi = (aabb[1][0] + g, aabb[1][1] + g, aabb[1][2] + g)
        bound = self._bound
        for other, olink in self._overlap(lo, hi) or ():
            if other not in self.obstacles or other in skip:
                continue
            if self._closest(body, other, bound[other] if other in bound else m, link, olink):
                self.last_hit = self.names.get(other, f"body{other}")
                return True
        return False

    def in_collision(self) -> bool:
        """Whether the current configuration touches an obstacle or itself.

        Broadphase first: link AABBs against the world (``getOverlappingObjects``) and against each
        other; exact distance queries only where boxes overlap.
        """
        listed = [self._aabb(self.robot, link) for link in self._links]
        boxes = dict(zip(self._links, listed))
        for link in self.moving_col:
            if self._world_contact(self.robot, link, boxes[link]):
                return True
        box = np.asarray(listed)  # (links, 2, 3): each link's lower and upper corner
        for h in self.held:
            for hl in self._held_links[h.body]:
                hb = self._aabb(h.body, hl)
                if self._world_contact(h.body, hl, hb, self._held_ids):
                    return True
                m = self.margin
                near = np.all((box[:, 0] - m <= np.asarray(hb[1])) & (np.asarray(hb[0]) - m <= box[:, 1]), axis=1)
                for k in np.flatnonzero(near):
                    link = self._links[k]
                    if link not in h.touching_links and self._closest(h.body, self.robot, m, hl, link):
                        self.last_hit = "self"
                        return True
        if len(self.self_pairs):
            lo, hi = box[:, 0], box[:, 1]
            a, b = self._pair_a, self._pair_b
            for k in np.flatnonzero(np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)):
                if self._closest(self.robot, self.robot, 0.0, self.self_pairs[k][0], self.self_pairs[k][1]):
                    self.last_hit = "self"
                    return True
        return False

    def __call__(self, q: Sequence[float]) -> bool:
        self.checks += 1
        self.set(q)
        if self.max_tilt is not None and not self._upright():
            self.last_hit = "tilt"
            self.hits["tilt"] += 1
            return False
        if self.in_collision():
            self.hits[self.last_hit] += 1
            return False
        return True

    def blockers(self, n: int = 3) -> tuple[str, ...]:
        """The scene bodies the rejected configurations touched most often (most first): what blocked."""
        return tuple(name for name, _ in self.hits.most_common() if name not in ("self", "tilt"))[:n]

    def _upright(self) -> bool:
        """Held bodies tilted no more than ``max_tilt`` from upright (an open cup keeps its drink)."""
        import pybullet as p

        limit = math.cos(self.max_tilt or 0.0)
        for h in self.held:
            x, y, _, _ = p.getBasePositionAndOrientation(h.body, physicsClientId=self._cid)[1]
            if 1.0 - 2.0 * (x * x + y * y) < limit:  # the body's z axis, its world z component
                return False
        return True

    @contextlib.contextmanager
    def preserved(self) -> Iterator["ValidityFn"]:
        """Put the joints this function moves, and the bodies it carries, back where they were after
        planning with it (the rest of the world it never moves)."""
        joints = [self.client.getJointState(self.robot, j)[0] for j in self.joints]
        held = [self.client.getBasePositionAndOrientation(h.body) for h in self.held]
        try:
            yield self
        finally:
            self._reset(self.robot, self._joint_list, [[v] for v in joints])
            for h, (p, q) in zip(self.held, held):
                self._reset_base(h.body, p, q)


def held_body(client: Any, robot: int, link: int, body: int, touching: frozenset[int]) -> HeldBody:
    """Record ``body``'s current pose relative to robot ``link`` so it can be carried rigidly."""
    ls = client.getLinkState(robot, link, computeForwardKinematics=True)
    inv_pos, inv_orn = client.invertTransform(ls[4], ls[5])
    bpos, born = client.getBasePositionAndOrientation(body)
    rel_pos, rel_orn = client.multiplyTransforms(inv_pos, inv_orn, bpos, born)
    return HeldBody(body, link, tuple(rel_pos), tuple(rel_orn), touching)  # type: ignore[arg-type]


def make_body_validity_fn(
    client: Any,
    robot: int,
    joint_names: Sequence[str],
    obstacles: Sequence[int],
    held: Sequence[tuple[int, str]] = (),
    margin: float = 0.0,
    also_touching: Sequence[str] = (),
    max_tilt: float | None = None,
    names: Mapping[int, str] | None = None,
    graze: Mapping[int, float] | None = None,
    clear: Mapping[int, float] | None = None,
) -> ValidityFn:
    """Validity function for any robot body: ``held`` lists (body id, link name carrying it).

    The links allowed to touch a held body are the subtree under the carrying link's arm flange
    (the parent of the carrying link and everything below it: palm and fingers).
    """
    jidx = _joint_index(client, robot)
    missing = [n for n in joint_names if n not in jidx]
    if missing:
        raise KeyError(f"robot has no joints {missing}")
    links = _link_names(client, robot)
    parents = _parents(client, robot)
    extra: frozenset[int] = frozenset()
    for name in also_touching:  # e.g. the other hand supporting a two-handed carry
        extra |= subtree(client, robot, parents.get(links[name], links[name]))
    hb = []
    for body, link_name in held:
        link = links[link_name]
        flange = parents.get(link, link)
        hb.append(held_body(client, robot, link, body, subtree(client, robot, flange) | extra))
    return ValidityFn(client, robot, [jidx[n] for n in joint_names], obstacles, hb, margin, max_tilt, names, graze, clear)


def make_validity_fn(
    world: Any,
    joint_names: Sequence[str],
    held: str | Sequence[str] | None = None,
    ignore: Sequence[str] = (),
    margin: float = 0.0,
    hands: dict[str, str] | None = None,
    touching_hands: Sequence[str] = (),
    max_tilt: float | None = None,
    graze: Mapping[str, float] | None = None,
    clear: Mapping[str, float] | None = None,
) -> ValidityFn:
    """Validity function over ``joint_names`` of ``world``'s robot (a ``stamp.sim.world.World``).

    :param joint_names: the joints the planner moves (names from ``stamp.sim.types``).
    :param held: the object name(s) the robot's hands hold now; each moves rigidly with the hand
        that holds it (``world.held_by``), and may touch that hand's palm and fingers.
    :param ignore: objects contact with which is allowed (the target during the final approach).
    :param margin: extra clearance (m) required from obstacles.
    :param touching_hands: hands whose palm and fingers may touch the held objects (two-handed carry).
    :param max_tilt: keep held objects within this tilt from upright (rad), e.g. a cup with a drink.
    :param graze: objects that may be touched, no deeper than the given depth (m): a target the open
        fingers brush on their way round it, pressed no further than that.
    :param clear: objects the robot (and what it holds) must keep at least the given distance (m) from,
        whatever ``margin`` asks of the rest: the target a fast motion passes by, which it lags a little.
    :param hands: object -> hand for objects planned as held before the grasp is made (their pose
        relative to the tool is taken as it is now).
    """
    from stamp.sim.types import TOOL_LINKS

    held_names = [held] if isinstance(held, str) else list(held or ())
    skip = set(held_names) | set(ignore)
    obstacles = [b.id for name, b in world.bodies.items() if name not in skip]
    holders = {world.held_by(h): h for h in TOOL_LINKS if world.held_by(h)}
    holders.update(hands or {})
    pairs = []
    for name in held_names:
        hand = holders.get(name)
        if hand is None:
            raise ValueError(f"{name} is not held by a robot hand")
        pairs.append((world.body_id(name), TOOL_LINKS[hand]))
    touch = [TOOL_LINKS[h] for h in touching_hands]
    names = {b.id: name for name, b in world.bodies.items()}
    depth = {world.body_id(n): d for n, d in (graze or {}).items() if n not in skip}
    room = {world.body_id(n): d for n, d in (clear or {}).items() if n not in skip}
    return make_body_validity_fn(world.client, world.robot_id, joint_names, obstacles, pairs, margin, touch, max_tilt, names, depth,
                                 room)
