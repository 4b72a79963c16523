"""Plain data that crosses into and out of the simulator (no pybullet import here).

A scene reaches ``sim`` as a :class:`SceneSpec` built from the knowledge base's scene description
(``SceneSpec.from_dict``: the dict schema is the one ``reasoner.scene.scene_description`` returns),
and perception leaves it as :class:`Percepts`: integer-valued facts whose names are documented in
``rules/README.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

Vec3 = tuple[float, float, float]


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
        """Build from the plain dict of ``reasoner.scene.scene_description`` (see its docstring)."""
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
                AffordanceBox(a["name"], a["kind"], Pose.from_dict(a.get("pose", {})), tuple(a["size"]), a.get("part", ""))  # type: ignore[arg-type]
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
class ExecResult:
    """What following a trajectory did: ok, the simulated seconds it took, and why not if it failed."""

    ok: bool
    sim_time: float
    message: str = ""
