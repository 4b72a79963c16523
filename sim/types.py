"""Plain data that crosses into and out of the simulator (no pybullet import here).

A scene reaches ``sim`` as a :class:`SceneSpec` built from the knowledge base's scene description
(``SceneSpec.from_dict``: the dict schema is the one ``stamp.reasoner.scene.scene_description`` returns),
and perception leaves it as :class:`Percepts`: integer-valued facts whose names are documented in
``rules/README.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

Vec3 = tuple[float, float, float]
Pose7 = tuple[tuple[float, ...], tuple[float, ...]]  # position, quaternion (x, y, z, w)


@dataclass(frozen=True)
class Pose:
    """Position (m) and roll-pitch-yaw (rad) in a parent frame."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Pose":
        return Pose(tuple(map(float, d.get("xyz", (0, 0, 0)))), tuple(map(float, d.get("rpy", (0, 0, 0)))))  # type: ignore[arg-type]


@dataclass(frozen=True)
class Joint:
    """A revolute joint that attaches a part to its parent part (doors, a person's arms)."""

    parent: str  # name of the parent part ("" = the body's first part)
    axis: Vec3
    lower: float  # rad
    upper: float  # rad
    initial: float = 0.0  # rad
    origin: Vec3 = (0.0, 0.0, 0.0)  # a point on the axis, object frame (m); (0,0,0) = the part's own centre
    # axis (0, 0, 0) means the part is rigidly attached to its parent part (a door's handle, a person's hand)


@dataclass(frozen=True)
class Part:
    """One piece of an object's shape, in the object frame.

    kind is one of ``box`` (size), ``cylinder`` (radius, height), ``sphere`` (radius),
    ``hollow_cylinder`` (radius, height, wall; open top), ``hollow_box`` (size, wall; open top).
    """

    name: str
    kind: str
    pose: Pose
    size: Vec3 = (0.0, 0.0, 0.0)
    radius: float = 0.0
    height: float = 0.0
    wall: float = 0.0
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    joint: Joint | None = None
    side: str = ""  # "left"/"right" for a person's arm and hand parts (a person's hands are read from them)


@dataclass(frozen=True)
class AffordanceBox:
    """An affordance part: a box in the object frame (centre pose and full size, m)."""

    name: str  # the affordance individual, e.g. aff_mug_handle
    kind: str  # contain, grasp, wrap, support, door_handle, ...
    pose: Pose
    size: Vec3
    part: str = ""  # the shape part it moves with ("" = the body's base), e.g. the door for a door handle
    holdable: bool = False  # a hand closes on it (kb: stamp:handGrasp on its class)
    round: bool = False  # the box bounds a body round about the box's z axis (kb: stamp:boxRound)
    spills: bool = False  # what it holds would spill if the object were turned (kb: stamp:spills on its class)


@dataclass(frozen=True)
class BodySpec:
    """One scene individual as the simulator needs it."""

    name: str
    classes: tuple[str, ...]
    pose: Pose
    parts: tuple[Part, ...]
    affordances: tuple[AffordanceBox, ...] = ()
    mass: float = 0.0  # kg; 0 = static (table, fridge body)
    friction: float = 0.8
    liquid: str | None = None  # the drink this container holds (its particles are made inside its contain box)
    liquid_particles: int = 0
    located_in: str | None = None
    door_angle: float | None = None  # rad, for bodies with a door joint
    extends_hand: str | None = None  # "left" / "right" for a person
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Spread:
    """How far the seeded randomization moves a scene's start poses (at randomize = 1): each movable
    object by up to ``pos_m`` in x and y and ``yaw_rad`` about the vertical, each person by ``person_m``."""

    pos_m: float = 0.03
    yaw_rad: float = 0.13962634015954636  # 8 degrees
    person_m: float = 0.0


# named spreads (``--spread NAME``): the trials' usual one, and a wide one for robustness benches
SPREADS = {"default": Spread(), "wide": Spread(0.08, 0.5235987755982988, 0.15)}


@dataclass(frozen=True)
class RobotSpec:
    """Where the robot starts and which URDF it is."""

    name: str = "robot"
    base: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y (m), yaw (rad)
    urdf: str | None = None  # None = sim's own model


@dataclass(frozen=True)
class SceneSpec:
    name: str
    bodies: tuple[BodySpec, ...]
    robot: RobotSpec = RobotSpec()

    def body(self, name: str) -> BodySpec:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "SceneSpec":
        """Build from the plain dict of ``stamp.reasoner.scene.scene_description`` (see its docstring)."""
        bodies = []
        for b in d["bodies"]:
            parts = []
            for p in b.get("parts", ()):
                j = p.get("joint")
                joint = (
                    Joint(j.get("parent", ""), tuple(j["axis"]), float(j["lower"]), float(j["upper"]), float(j.get("initial", 0.0)),  # type: ignore[arg-type]
                          tuple(j.get("origin", (0.0, 0.0, 0.0))))
                    if j
                    else None
                )
                parts.append(
                    Part(
                        name=p["name"],
                        kind=p["kind"],
                        pose=Pose.from_dict(p.get("pose", {})),
                        size=tuple(p.get("size", (0, 0, 0))),  # type: ignore[arg-type]
                        radius=float(p.get("radius", 0.0)),
                        height=float(p.get("height", 0.0)),
                        wall=float(p.get("wall", 0.0)),
                        rgba=tuple(p.get("rgba", (0.7, 0.7, 0.7, 1.0))),  # type: ignore[arg-type]
                        joint=joint,
                        side=str(p.get("side", "")),
                    )
                )
            affs = tuple(
                AffordanceBox(a["name"], a["kind"], Pose.from_dict(a.get("pose", {})), tuple(a["size"]), a.get("part", ""),  # type: ignore[arg-type]
                              bool(a.get("holdable", False)), bool(a.get("round", False)), bool(a.get("spills", False)))
                for a in b.get("affordances", ())
            )
            bodies.append(
                BodySpec(
                    name=b["name"],
                    classes=tuple(b.get("classes", ())),
                    pose=Pose.from_dict(b.get("pose", {})),
                    parts=tuple(parts),
                    affordances=affs,
                    mass=float(b.get("mass", 0.0)),
                    friction=float(b.get("friction", 0.8)),
                    liquid=b.get("liquid"),
                    liquid_particles=int(b.get("liquid_particles", 0)),
                    located_in=b.get("located_in"),
                    door_angle=b.get("door_angle"),
                    extends_hand=b.get("extends_hand"),
                    extra=dict(b.get("extra", {})),
                )
            )
        r = d.get("robot", {})
        robot = RobotSpec(r.get("name", "robot"), tuple(r.get("base", (0.0, 0.0, 0.0))), r.get("urdf"))  # type: ignore[arg-type]
        return SceneSpec(d["name"], tuple(bodies), robot)


# --- what the perception manager reports, as plain float data (world frame, metres, radians) ---------
@dataclass(frozen=True)
class Pose6D:
    """Position (m) and roll-pitch-yaw (rad) in the world frame; ``quat`` (x, y, z, w) the same orientation
    exactly, when perception gives it (roll-pitch-yaw lose it where the pitch is a right angle)."""

    xyz: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        # a copy with other roll-pitch-yaw (dataclasses.replace) keeps no stale quaternion: the angles win
        # unless they are the quaternion's own, at a right-angle pitch where they lose the orientation
        if self.quat is not None and abs(abs(self.rpy[1]) - math.pi / 2) > 1e-3 and not _same_rotation(self.rpy, self.quat):
            object.__setattr__(self, "quat", None)


@dataclass(frozen=True)
class AffordanceMsg:
    """One affordance part as perceived: its box's centre pose and full size in the world frame."""

    name: str
    kind: str  # contain, grasp, wrap, support, door_handle, ...
    pose: Pose6D
    size: Vec3
    holdable: bool = False  # a hand may close on it
    round: bool = False  # round about its z axis (a cup's outside), not a box
    spills: bool = False  # what it holds would spill if the object were turned


@dataclass(frozen=True)
class ObjectMsg:
    """An object: 6D pose, axis-aligned bounding box (world), affordances."""

    name: str
    pose: Pose6D
    box: tuple[Vec3, Vec3]  # (min corner, max corner)
    affordances: tuple[AffordanceMsg, ...] = ()
    static: bool = False  # fixed furniture (table, fridge body), part of the 2D map
    hinge: tuple[Vec3, Vec3] | None = None  # a door's hinge: a point on its axis and the axis (world)
    door_angle: float | None = None  # rad, 0 = closed
    footprint: tuple[float, float, float, float] | None = None  # xy box of the parts low enough to meet the base

    def affordance(self, kind: str) -> AffordanceMsg | None:
        """The first affordance of ``kind`` (or named ``kind``), if the object has one."""
        for a in self.affordances:
            if a.kind == kind or a.name == kind:
                return a
        return None


@dataclass(frozen=True)
class WorldView:
    """What perception reports, as plain data (world frame, metres, radians)."""

    objects: Mapping[str, "ObjectMsg"]
    base: tuple[float, float, float]  # robot base x, y, yaw
    tools: Mapping[str, Pose6D] = field(default_factory=dict)  # robot hand -> tool pose
    holding: Mapping[str, str] = field(default_factory=dict)  # robot hand -> object it holds
    person_hands: Mapping[str, Mapping[str, Vec3]] = field(default_factory=dict)  # person -> side -> hand position
    extended: Mapping[str, str] = field(default_factory=dict)  # person -> side of the extended hand
    door_angles: Mapping[str, float] = field(default_factory=dict)  # object -> door angle (rad)
    person_reach: Mapping[str, Mapping[str, Vec3]] = field(default_factory=dict)  # person -> side -> held-out hand point
    person_arc: Mapping[str, Mapping[str, tuple[Vec3, ...]]] = field(default_factory=dict)  # ... and lower along the arm's sweep


def _same_rotation(rpy: Sequence[float], q: Sequence[float], tol: float = 1e-4) -> bool:
    """Whether roll-pitch-yaw and a quaternion (x, y, z, w) are one rotation."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    a = (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
         -sp, cp * sr, cp * cr)
    x, yq, z, w = q
    b = (1 - 2 * (yq * yq + z * z), 2 * (x * yq - z * w), 2 * (x * z + yq * w), 2 * (x * yq + z * w), 1 - 2 * (x * x + z * z),
         2 * (yq * z - x * w), 2 * (x * z - yq * w), 2 * (yq * z + x * w), 1 - 2 * (x * x + yq * yq))
    return all(abs(u - v) < tol for u, v in zip(a, b))


Term = int | str


@dataclass(frozen=True)
class Fact:
    """One percept fact: ``name(args...)``; ints are mm / centi-degrees, strs are constants."""

    name: str
    args: tuple[Term, ...]

    def __str__(self) -> str:
        return f"{self.name}({','.join(str(a) for a in self.args)})" if self.args else self.name


@dataclass(frozen=True)
class Percepts:
    """What the perception manager read off the simulator at one instant."""

    facts: tuple[Fact, ...]
    sim_time: float = 0.0

    def as_text(self) -> str:
        return "".join(f"{f}.\n" for f in self.facts)

    def where(self, name: str) -> list[Fact]:
        return [f for f in self.facts if f.name == name]


def facts_from_pairs(pairs: Sequence[tuple[str, Sequence[Term]]]) -> Percepts:
    return Percepts(tuple(Fact(n, tuple(a)) for n, a in pairs))


# --- the robot's joints (names fixed in sim/assets/robot; every room uses these) ---------------
BASE_JOINTS = ("base_x", "base_y", "base_yaw")  # virtual planar joints: the omnidirectional base
WAIST_JOINTS = ("waist_yaw", "waist_pitch")
ARM_JOINTS = {
    "left_hand": tuple(f"left_j{i}" for i in range(1, 7)),
    "right_hand": tuple(f"right_j{i}" for i in range(1, 7)),
}
FINGER_JOINTS = {
    "left_hand": ("left_finger_1", "left_finger_2"),
    "right_hand": ("right_finger_1", "right_finger_2"),
}
TOOL_LINKS = {"left_hand": "left_tool", "right_hand": "right_tool"}  # tool centre point between the fingers


@dataclass(frozen=True)
class JointTrajectory:
    """A time-parameterized joint path: ``positions[k]`` is reached at ``times[k]`` (s from start)."""

    joint_names: tuple[str, ...]
    times: tuple[float, ...]
    positions: tuple[tuple[float, ...], ...]

    @property
    def duration(self) -> float:
        return self.times[-1] if self.times else 0.0


@dataclass(frozen=True)
class HandGeometry:
    """A gripper's shape in its tool frame (z: approach, out of the palm along the fingers; y: closing),
    read off the robot model with the fingers open: what a grasp sampler needs to keep the hand clear.

    Boxes are (centre, full size) in the tool frame, metres.
    """

    opening: float  # the gap between the open finger pads
    pads: tuple[tuple[Vec3, Vec3], ...]  # the open fingers
    palm: tuple[Vec3, Vec3]

    @property
    def tip(self) -> float:
        """How far the fingertips reach past the tool point along the approach."""
        return max(c[2] + s[2] / 2 for c, s in self.pads)

    @property
    def pad_length(self) -> float:
        return max(s[2] for _, s in self.pads)

    @property
    def pad_width(self) -> float:
        """The pads' extent along the tool's x axis (across the closing plane)."""
        return max(s[0] for _, s in self.pads)

    @property
    def palm_front(self) -> float:
        """Where the palm's face is along the approach (negative: behind the tool point)."""
        c, s = self.palm
        return c[2] + s[2] / 2


@dataclass(frozen=True)
class ExecResult:
    """What following a trajectory did: ok, the simulated seconds it took, and why not if it failed."""

    ok: bool
    sim_time: float
    message: str = ""
