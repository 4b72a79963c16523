"""The only place ``sim`` imports PyBullet: one BulletClient per World (STYLE.md §5).

Other modules of ``sim`` take the client object (``BulletClient``) and the constants re-exported
here, so no module-global PyBullet connection exists and two Worlds in one process stay apart.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from typing import Any, Iterator


def _flush_c_stdio() -> None:
    """Flush C's stdio buffers (a banner printed into a pipe sits there until exit otherwise)."""
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def _import_pybullet() -> tuple[Any, Any]:
    """Import pybullet with the process's file descriptors 1 and 2 on /dev/null.

    The C extension prints "pybullet build time: ..." when it is imported (pybullet 3.2.7: to
    C's stderr; into a pipe a C stream may also sit in its buffer until exit and come out glued
    to whatever the command printed last).  The descriptors themselves are redirected (not
    ``sys.stdout``/``sys.stderr``, which tests replace), C's buffers are flushed while they point
    at /dev/null, and they are put back.  A failing import still raises its Python exception.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, ValueError, OSError):
            pass
    _flush_c_stdio()
    saved: dict[int, int] = {}
    try:
        for fd in (1, 2):
            try:
                saved[fd] = os.dup(fd)
            except OSError:  # no such descriptor: nothing to keep clean
                continue
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, fd)
            os.close(null)
        import pybullet
        from pybullet_utils import bullet_client as client_module

        _flush_c_stdio()
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet, client_module


pb, bullet_client = _import_pybullet()


class Client(bullet_client.BulletClient):  # type: ignore[misc]
    """A BulletClient that binds each PyBullet function to its client once.

    The base class builds a new ``functools.partial`` on every attribute look-up (about 1 us, and
    a physics step makes tens of them: a motor command per joint). The bound function is kept on
    the instance, so later look-ups are plain attribute reads. ``disconnect`` is not kept: looking it
    up is what marks the client as gone.
    """

    def __getattr__(self, name: str) -> Any:
        attribute = super().__getattr__(name)
        if name != "disconnect" and isinstance(attribute, functools.partial):
            self.__dict__[name] = attribute
        return attribute


GEOM_BOX = pb.GEOM_BOX
GEOM_CYLINDER = pb.GEOM_CYLINDER
GEOM_SPHERE = pb.GEOM_SPHERE
JOINT_FIXED = pb.JOINT_FIXED
JOINT_REVOLUTE = pb.JOINT_REVOLUTE
JOINT_PRISMATIC = pb.JOINT_PRISMATIC
POSITION_CONTROL = pb.POSITION_CONTROL
VELOCITY_CONTROL = pb.VELOCITY_CONTROL
ER_TINY_RENDERER = pb.ER_TINY_RENDERER
ER_NO_SEGMENTATION_MASK = pb.ER_NO_SEGMENTATION_MASK
ACTIVATION_STATE_ENABLE_SLEEPING = pb.ACTIVATION_STATE_ENABLE_SLEEPING
ACTIVATION_STATE_WAKE_UP = pb.ACTIVATION_STATE_WAKE_UP
URDF_USE_INERTIA_FROM_FILE = pb.URDF_USE_INERTIA_FROM_FILE


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C-level prints on file descriptor 1 (PyBullet's "argv[0]=" on connect would corrupt piped output)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # captured or replaced stdout: nothing at fd level to hide
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
            _flush_c_stdio()
    finally:
        os.dup2(saved, fd)
        os.close(saved)

GRAVITY = 9.81  # m/s^2, down -z


def connect(gui: bool = False) -> Any:
    """A new physics client: DIRECT (headless) unless ``gui`` asks for the window where a display exists.

    DIRECT is passed explicitly because ``None`` tries shared memory first.
    """
    with _quiet_stdout():
        if gui and os.environ.get("DISPLAY"):
            client = Client(connection_mode=pb.GUI)
        else:
            client = Client(connection_mode=pb.DIRECT)
    client.setGravity(0.0, 0.0, -GRAVITY)
    return client


def quat_from_rpy(rpy: tuple[float, float, float]) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of roll-pitch-yaw (rad)."""
    return tuple(pb.getQuaternionFromEuler(rpy))  # type: ignore[return-value]


def rpy_from_quat(q: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """Roll-pitch-yaw (rad) of a quaternion (x, y, z, w)."""
    return tuple(pb.getEulerFromQuaternion(q))  # type: ignore[return-value]


def multiply(pa: Any, qa: Any, pb_: Any, qb: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Compose two transforms: (pa, qa) * (pb, qb)."""
    p, q = pb.multiplyTransforms(pa, qa, pb_, qb)
    return tuple(p), tuple(q)


def invert(p: Any, q: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Inverse of a transform."""
    pi, qi = pb.invertTransform(p, q)
    return tuple(pi), tuple(qi)


def rotate(q: Any, v: Any) -> tuple[float, float, float]:
    """Rotate vector ``v`` by quaternion ``q``."""
    m = pb.getMatrixFromQuaternion(q)
    return (m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2], m[6] * v[0] + m[7] * v[1] + m[8] * v[2])
