"""Generate ``sim/assets/robot/stamp_robot.urdf``: the dual-arm mobile service robot of stamp.

The paper's kind of robot: an omnidirectional base (virtual planar joints ``base_x``, ``base_y``,
``base_yaw`` so the base is part of joint space), a 2-DoF waist (``waist_yaw``, ``waist_pitch``),
two 6-DoF arms (``left_j1..6``, ``right_j1..6``) and two parallel grippers with two prismatic
fingers each (``*_finger_1/2``, 0 = closed, 0.05 m = open, opening = sum of both).

Kinematic conventions (all angles rad, lengths m):

- at all-zero joints the arms hang straight down; ``j1`` (shoulder pitch) and ``j4`` (elbow) and
  ``j6`` (wrist pitch) are positive when they raise the arm / bend forward, ``j2`` (shoulder roll)
  is positive outward for both arms, ``j3``/``j5`` twist about the limb;
- the tool link (``left_tool`` / ``right_tool``) sits between the fingertips; its +z axis is the
  approach direction (out of the palm, along the fingers) and its y axis the finger closing axis.

Run ``python sim/assets/make_robot.py`` to rewrite the URDF after editing the numbers below.
"""

from __future__ import annotations

import math
from pathlib import Path

OUT = Path(__file__).resolve().parent / "robot" / "stamp_robot.urdf"

BASE_SIZE = (0.50, 0.46, 0.30)  # mobile base box (x, y, z); its frame is on the floor
TORSO_TOP = 0.78  # waist joints height
CHEST = (0.20, 0.28, 0.34)  # chest box above the waist pitch joint
SHOULDER = (0.05, 0.22, 0.27)  # shoulder joint in the chest frame (y mirrored per side) -> z 1.05
UPPER_ARM = 0.26
FOREARM = 0.24
PALM_Z = (0.005, 0.045)  # palm box from/to below the wrist joint
FINGER_LEN = 0.06
TOOL_Z = 0.085  # tool point below the wrist joint (between the fingertips)
FINGER_OPEN = 0.05  # per finger

GREY = "0.55 0.57 0.60 1"
DARK = "0.20 0.22 0.25 1"
ORANGE = "0.95 0.55 0.15 1"
WHITE = "0.92 0.92 0.92 1"


def _inertial(mass: float, r: float = 0.05) -> str:
    i = 0.4 * mass * r * r  # a sphere's inertia is close enough for a position-controlled link
    return (
        f'<inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        f'<inertia ixx="{i:.6f}" iyy="{i:.6f}" izz="{i:.6f}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _geom(kind: str, dims: tuple[float, ...]) -> str:
    if kind == "box":
        return f'<box size="{dims[0]} {dims[1]} {dims[2]}"/>'
    if kind == "cylinder":
        return f'<cylinder radius="{dims[0]}" length="{dims[1]}"/>'
    return f'<sphere radius="{dims[0]}"/>'


def link(name: str, mass: float, shapes: list[tuple[str, tuple[float, ...], tuple[float, float, float], str]]) -> str:
    """A link with one visual and one collision element per shape (kind, dims, xyz, rgba)."""
    body = [f'<link name="{name}">', _inertial(mass)]
    for i, (kind, dims, xyz, rgba) in enumerate(shapes):
        o = f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="0 0 0"/>'
        g = _geom(kind, dims)
        body.append(f'<visual name="{name}_v{i}">{o}<geometry>{g}</geometry><material name="m_{name}_{i}"><color rgba="{rgba}"/></material></visual>')
        body.append(f'<collision name="{name}_c{i}">{o}<geometry>{g}</geometry></collision>')
    body.append("</link>")
    return "\n  ".join(body)


def joint(name: str, kind: str, parent: str, child: str, xyz: tuple[float, float, float], axis: tuple[float, float, float] = (0, 0, 1),
          limits: tuple[float, float, float, float] | None = None, rpy: tuple[float, float, float] = (0, 0, 0)) -> str:
    """A URDF joint; ``limits`` = (lower, upper, velocity, effort)."""
    out = [f'<joint name="{name}" type="{kind}">', f'<parent link="{parent}"/><child link="{child}"/>',
           f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>']
    if kind != "fixed":
        out.append(f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>')
    if limits is not None:
        lo, hi, vel, eff = limits
        out.append(f'<limit lower="{lo}" upper="{hi}" velocity="{vel}" effort="{eff}"/>')
        out.append('<dynamics damping="0.5" friction="0.0"/>')
    out.append("</joint>")
    return "\n  ".join(out)


def arm(side: str, sign: int) -> list[str]:
    """One 6-DoF arm with its gripper, attached to the chest."""
    s = side
    parts: list[str] = []
    up0, up1 = 0.05, UPPER_ARM - 0.05
    fo0, fo1 = 0.05, FOREARM - 0.02
    parts.append(link(f"{s}_shoulder", 1.5, [("sphere", (0.045,), (0, 0, 0), DARK)]))
    parts.append(joint(f"{s}_j1", "revolute", "chest", f"{s}_shoulder", (SHOULDER[0], sign * SHOULDER[1], SHOULDER[2]),
                       (0, -1, 0), (-1.0, 3.0, 1.5, 80.0)))
    parts.append(link(f"{s}_shoulder_roll", 0.5, []))
    parts.append(joint(f"{s}_j2", "revolute", f"{s}_shoulder", f"{s}_shoulder_roll", (0, 0, 0), (sign, 0, 0), (-1.0, 1.6, 1.5, 80.0)))
    parts.append(link(f"{s}_upper_arm", 1.5, [("cylinder", (0.035, up1 - up0), (0, 0, -(up0 + up1) / 2), GREY)]))
    parts.append(joint(f"{s}_j3", "revolute", f"{s}_shoulder_roll", f"{s}_upper_arm", (0, 0, 0), (0, 0, 1), (-3.0, 3.0, 2.0, 40.0)))
    parts.append(link(f"{s}_elbow", 0.6, [("sphere", (0.04,), (0, 0, 0), DARK)]))
    parts.append(joint(f"{s}_j4", "revolute", f"{s}_upper_arm", f"{s}_elbow", (0, 0, -UPPER_ARM), (0, -1, 0), (0.0, 2.5, 2.0, 40.0)))
    parts.append(link(f"{s}_forearm", 1.0, [("cylinder", (0.03, fo1 - fo0), (0, 0, -(fo0 + fo1) / 2), GREY)]))
    parts.append(joint(f"{s}_j5", "revolute", f"{s}_elbow", f"{s}_forearm", (0, 0, 0), (0, 0, 1), (-3.1, 3.1, 2.5, 20.0)))
    palm_h = PALM_Z[1] - PALM_Z[0]
    parts.append(link(f"{s}_wrist", 0.5, [("box", (0.05, 0.12, palm_h), (0, 0, -(PALM_Z[0] + PALM_Z[1]) / 2), DARK)]))
    parts.append(joint(f"{s}_j6", "revolute", f"{s}_forearm", f"{s}_wrist", (0, 0, -FOREARM), (0, -1, 0), (-2.0, 2.0, 2.5, 20.0)))
    for k, fsign in ((1, 1), (2, -1)):
        # finger box: inner face 1 mm from the centre plane at q = 0, pads start 1 mm below the palm
        fy = fsign * (0.001 + 0.005)
        parts.append(link(f"{s}_finger_{k}_link", 0.1, [("box", (0.025, 0.01, FINGER_LEN), (0, fy, -(FINGER_LEN / 2 + 0.001)), ORANGE)]))
        parts.append(joint(f"{s}_finger_{k}", "prismatic", f"{s}_wrist", f"{s}_finger_{k}_link", (0, 0, -PALM_Z[1]), (0, fsign, 0),
                           (0.0, FINGER_OPEN, 0.1, 40.0)))
    parts.append(link(f"{s}_tool", 0.01, []))
    parts.append(joint(f"{s}_tool_joint", "fixed", f"{s}_wrist", f"{s}_tool", (0, 0, -TOOL_Z), rpy=(math.pi, 0, 0)))
    return parts


def robot_urdf() -> str:
    """The whole robot as URDF text."""
    bx, by, bz = BASE_SIZE
    parts = [
        link("world_link", 0.0, []),
        link("base_x_link", 0.1, []),
        joint("base_x", "prismatic", "world_link", "base_x_link", (0, 0, 0), (1, 0, 0), (-20.0, 20.0, 0.8, 2000.0)),
        link("base_y_link", 0.1, []),
        joint("base_y", "prismatic", "base_x_link", "base_y_link", (0, 0, 0), (0, 1, 0), (-20.0, 20.0, 0.8, 2000.0)),
        link("base_link", 40.0, [("box", (bx, by, bz), (0, 0, bz / 2 + 0.01), WHITE)]),
        joint("base_yaw", "revolute", "base_y_link", "base_link", (0, 0, 0), (0, 0, 1), (-math.pi, math.pi, 1.5, 2000.0)),
        link("torso", 10.0, [("cylinder", (0.08, TORSO_TOP - bz - 0.03), (0, 0, (TORSO_TOP + bz + 0.03) / 2 - 0.0), GREY)]),
        joint("torso_joint", "fixed", "base_link", "torso", (0, 0, 0)),
        link("waist_yaw_link", 2.0, []),
        joint("waist_yaw", "revolute", "torso", "waist_yaw_link", (0, 0, TORSO_TOP), (0, 0, 1), (-1.57, 1.57, 1.0, 300.0)),
        link("chest", 8.0, [("box", CHEST, (0, 0, CHEST[2] / 2 + 0.02), WHITE), ("sphere", (0.09,), (0, 0, CHEST[2] + 0.13), WHITE)]),
        joint("waist_pitch", "revolute", "waist_yaw_link", "chest", (0, 0, 0), (0, 1, 0), (-0.2, 0.6, 1.0, 300.0)),
    ]
    parts += arm("left", 1) + arm("right", -1)
    return '<?xml version="1.0"?>\n<robot name="stamp_robot">\n  ' + "\n  ".join(parts) + "\n</robot>\n"


def main() -> None:
    """Write the URDF next to this script."""
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(robot_urdf())
    print(OUT)


if __name__ == "__main__":
    main()
