"""Small rigid-body helpers for the behaviors: rotations, quaternions (xyzw, as PyBullet), frames."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def quat_from_matrix(m: np.ndarray) -> Quat:
    """Rotation matrix (columns = frame axes in the world) -> quaternion (x, y, z, w)."""
    t = float(np.trace(m))
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return (float(x), float(y), float(z), float(w))


def matrix_from_quat(q: Sequence[float]) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_axis(axis: Sequence[float], a: float) -> np.ndarray:
    """Rotation by ``a`` about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * (kx @ kx)


def matrix_from_rpy(rpy: Sequence[float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def levelling(m: np.ndarray) -> np.ndarray:
    """The smallest rotation that turns the up axis of the frame ``m`` back to the world's vertical."""
    up = np.asarray(m, float)[:, 2]
    axis = np.cross(up, (0.0, 0.0, 1.0))
    s = float(np.linalg.norm(axis))
    if s < 1e-9:
        return np.eye(3)
    return rot_axis(axis / s, math.atan2(s, float(up[2])))


def matrix_of(pose: "object") -> np.ndarray:
    """The rotation of a perceived pose (``Pose6D``): from its quaternion when it has one, else its rpy."""
    q = getattr(pose, "quat", None)
    return matrix_from_quat(q) if q is not None else matrix_from_rpy(getattr(pose, "rpy"))


def rpy_of(m: np.ndarray) -> tuple[float, float, float]:
    """Roll-pitch-yaw (rad) of a rotation matrix (the inverse of :func:`matrix_from_rpy`)."""
    pitch = math.asin(max(-1.0, min(1.0, -float(m[2, 0]))))
    return (math.atan2(float(m[2, 1]), float(m[2, 2])), pitch, math.atan2(float(m[1, 0]), float(m[0, 0])))


def side_grasp(approach_yaw: float, down_x: bool = True, pitch: float = 0.0) -> np.ndarray:
    """Tool frame for a side grasp: +z (approach) along ``approach_yaw``, tipped down by ``pitch``; y (closing) horizontal.

    ``down_x`` picks which way the tool's x axis points (down or up): a wrist has two ways to
    reach the same approach, IK may manage only one.
    """
    cy, sy, cp, sp = math.cos(approach_yaw), math.sin(approach_yaw), math.cos(pitch), math.sin(pitch)
    z = np.array([cy * cp, sy * cp, -sp])
    y = np.array([-sy, cy, 0.0]) * (1.0 if down_x else -1.0)
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def yaw_of(v: Sequence[float]) -> float:
    return math.atan2(v[1], v[0])


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def lerp(a: Sequence[float], b: Sequence[float], t: float) -> tuple[float, ...]:
    return tuple(x + (y - x) * t for x, y in zip(a, b))


def angle_between_quats(a: Sequence[float], b: Sequence[float]) -> float:
    dot = abs(sum(x * y for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, dot))


def slerp(a: Sequence[float], b: Sequence[float], t: float) -> Quat:
    qa, qb = np.asarray(a, float), np.asarray(b, float)
    d = float(np.dot(qa, qb))
    if d < 0:
        qb, d = -qb, -d
    if d > 0.9995:
        q = qa + t * (qb - qa)
    else:
        th = math.acos(d)
        q = (math.sin((1 - t) * th) * qa + math.sin(t * th) * qb) / math.sin(th)
    q = q / np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
