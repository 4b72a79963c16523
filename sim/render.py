"""Pictures of the world: PNG snapshots and GIF recordings through PyBullet's software renderer (no display).

The default camera looks from the front left of the robot, over the table, at the middle of the
scene's bodies, so the robot, the table and the person are in the picture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from sim import bullet

if TYPE_CHECKING:
    from sim.world import World


@dataclass(frozen=True)
class Camera:
    """An orbit camera: look at ``target`` from ``distance`` m, ``yaw``/``pitch`` in degrees."""

    target: tuple[float, float, float] = (0.6, 0.0, 0.8)
    distance: float = 2.4
    yaw: float = -60.0
    pitch: float = -28.0
    fov: float = 55.0


CANDIDATE_YAWS = (125.0, 225.0, 35.0, 305.0)  # degrees: front-left first, then the other diagonals


def default_camera(world: "World") -> Camera:
    """A camera that frames the robot and every scene body, from the diagonal that hides the fewest of them.

    Each candidate view is rendered once at low resolution with a segmentation mask; the view in
    which the most bodies are visible wins, then the one with the most balanced visible areas
    (sum of log pixel counts: no body hidden behind another) and the most bodies wholly in frame.
    """
    c = world.client
    pts = [world.robot.base_pose()[:2] + (0.9,)]
    for b in world.bodies.values():
        lo, hi = c.getAABB(b.id, -1)
        pts.append(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2))
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    target = ((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, 0.7)
    extent = max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
    pitch = -30.0 if extent < 2.0 else -42.0
    ids = [world.robot_id] + [b.id for b in world.bodies.values()]
    best, best_score = None, (-1, -1.0)
    for yaw in CANDIDATE_YAWS:
        cam = Camera(target=target, distance=1.2 * extent + 1.3, yaw=yaw, pitch=pitch)
        seg = _segmentation(world, cam, (96, 72))
        counts = [int((seg == i).sum()) for i in ids]
        score = (sum(n >= 8 for n in counts), float(np.log1p(counts).sum()) + 0.5 * _in_frame(world, cam, ids))
        if score > best_score:
            best, best_score = cam, score
    assert best is not None
    return best


def _in_frame(world: "World", cam: Camera, ids: list[int]) -> int:
    """How many bodies have their whole bounding box inside the picture."""
    view = np.asarray(world.client.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch, 0.0, 2)).reshape(4, 4).T
    proj = np.asarray(world.client.computeProjectionMatrixFOV(cam.fov, 4 / 3, 0.05, 30.0)).reshape(4, 4).T
    inside = 0
    for i in ids:
        lo, hi = world.client.getAABB(i, -1)
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        clip = corners @ (proj @ view).T
        ndc = clip[:, :3] / clip[:, 3:4]
        inside += bool((clip[:, 3] > 0).all() and (np.abs(ndc[:, :2]) <= 1.0).all())
    return inside


def _segmentation(world: "World", cam: Camera, size: tuple[int, int]) -> Any:
    w, h = size
    view = world.client.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch, 0.0, 2)
    proj = world.client.computeProjectionMatrixFOV(cam.fov, w / h, 0.05, 30.0)
    seg = world.client.getCameraImage(w, h, view, proj, renderer=bullet.ER_TINY_RENDERER)[4]
    return np.reshape(np.asarray(seg, dtype=np.int64), (h, w)) & ((1 << 24) - 1)  # body id in the low 24 bits


def snapshot(world: "World", path: str | None = None, camera: Camera | None = None, size: tuple[int, int] = (640, 480)) -> Any:
    """Render an RGB image (H x W x 3 uint8); write it to ``path`` as PNG when given."""
    cam = camera or default_camera(world)
    w, h = size
    view = world.client.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch, 0.0, 2)
    proj = world.client.computeProjectionMatrixFOV(cam.fov, w / h, 0.05, 30.0)
    _, _, rgba, _, _ = world.client.getCameraImage(w, h, view, proj, renderer=bullet.ER_TINY_RENDERER,
                                                   lightDirection=(1.0, -0.6, 2.0), shadow=1)
    img = np.reshape(np.asarray(rgba, dtype=np.uint8), (h, w, 4))[:, :, :3]
    if path:
        from PIL import Image  # lazily: only pictures need pillow

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(img).save(path)
    return img


class Recorder:
    """Collects a frame every ``every_s`` simulated seconds while the world steps."""

    def __init__(self, every_s: float, camera: Camera | None, size: tuple[int, int]) -> None:
        self.every_s = every_s
        self.camera = camera
        self.size = size
        self.frames: list[Any] = []
        self._next = -math.inf

    def tick(self, world: "World") -> None:
        """Called after each physics step."""
        if world.sim_time >= self._next:
            self._next = world.sim_time + self.every_s
            if self.camera is None:  # choose the view once: the same camera for every frame of a clip
                self.camera = default_camera(world)
            self.frames.append(snapshot(world, None, self.camera, self.size))


def save_gif(frames: Sequence[Any], path: str, every_s: float) -> None:
    """Write frames as an animated GIF (one loop, real-time speed)."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames recorded (call start_recording() before moving)")
    images = [Image.fromarray(f) for f in frames]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(every_s * 1000), loop=0)
