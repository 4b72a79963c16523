"""Pictures of the world: PNG snapshots and GIF recordings through PyBullet's software renderer (no display).

The default camera is fitted to the bounding boxes of the robot, the objects it can handle and the
people, from the diagonal that hides the fewest bodies.  A recording redraws, frame by frame, only
the rectangle of the picture where something moved (``Recorder``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from stamp.sim import bullet
from stamp.sim.handle import SimWorld


@dataclass(frozen=True)
class Camera:
    """An orbit camera: look at ``target`` from ``distance`` m, ``yaw``/``pitch`` in degrees."""

    target: tuple[float, float, float] = (0.6, 0.0, 0.8)
    distance: float = 2.4
    yaw: float = -60.0
    pitch: float = -28.0
    fov: float = 55.0


CANDIDATE_YAWS = (125.0, 225.0, 35.0, 305.0)  # degrees: front-left first, then the other diagonals
MARGIN = 0.9  # the framed boxes fill at most this much of the picture's half-width and half-height


def _matrices(world: SimWorld, cam: Camera, aspect: float) -> tuple[Any, Any]:
    """View and projection as 4x4 row-major arrays (clip = proj @ view @ [x, y, z, 1])."""
    c = world.client
    view = np.asarray(c.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch, 0.0, 2)).reshape(4, 4).T
    proj = np.asarray(c.computeProjectionMatrixFOV(cam.fov, aspect, 0.05, 30.0)).reshape(4, 4).T
    return view, proj


def _ndc(corners: Any, view: Any, proj: Any) -> Any | None:
    """Normalized device x, y of points (N x 3); None when one is behind the camera."""
    clip = np.c_[corners, np.ones(len(corners))] @ (proj @ view).T
    if (clip[:, 3] <= 1e-6).any():
        return None
    return clip[:, :2] / clip[:, 3:4]


def _corners(boxes: Sequence[tuple[Sequence[float], Sequence[float]]]) -> Any:
    return np.array([[x, y, z] for lo, hi in boxes for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def framed_boxes(world: SimWorld) -> list[tuple[Sequence[float], Sequence[float]]]:
    """The bounding boxes a clip must show: every link of the robot, the objects it can handle
    (bodies with mass) and the people (bodies with sided parts); furniture only as far as they reach."""
    c = world.client
    boxes = [c.getAABB(world.robot_id, link) for link in range(-1, c.getNumJoints(world.robot_id))]
    for b in world.bodies.values():
        if b.spec.mass > 0 or any(p.side for p in b.spec.parts):
            boxes += [c.getAABB(b.id, link) for link in range(-1, c.getNumJoints(b.id))]
    return boxes


def fit_distance(world: SimWorld, cam: Camera, corners: Any, aspect: float = 4 / 3) -> float:
    """The smallest distance from ``cam.target`` (along the camera's yaw and pitch) at which every
    corner lies within ``MARGIN`` of the picture (a doubling, then a bisection)."""

    def fits(d: float) -> bool:
        xy = _ndc(corners, *_matrices(world, replace(cam, distance=d), aspect))
        return xy is not None and bool((np.abs(xy) <= MARGIN).all())

    lo, hi = 0.3, 0.6
    while not fits(hi):
        lo, hi = hi, hi * 2
        if hi > 40.0:
            return hi
    for _ in range(12):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return hi


def default_camera(world: SimWorld) -> Camera:
    """A camera that frames the robot, the objects it can handle and the people, from the diagonal
    that hides the fewest scene bodies.

    The target is the middle of the framed bounding boxes; at each candidate yaw the distance is the
    nearest at which all of them are in the picture (``fit_distance``).  Each candidate view is
    rendered once at low resolution with a segmentation mask; the view in which the most bodies are
    visible wins, then the one with the most balanced visible areas (sum of log pixel counts: no body
    hidden behind another), then the nearer one.
    """
    boxes = framed_boxes(world)
    corners = _corners(boxes)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    target = (float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2, float(lo[2] + hi[2]) / 2)
    extent = float(max(hi[0] - lo[0], hi[1] - lo[1], 1.0))
    pitch = -30.0 if extent < 2.0 else -42.0
    ids = [world.robot_id] + [b.id for b in world.bodies.values()]
    best, best_score = None, (-1, -math.inf)
    for yaw in CANDIDATE_YAWS:
        cam = Camera(target=target, yaw=yaw, pitch=pitch)
        cam = replace(cam, distance=fit_distance(world, cam, corners))
        seg = _segmentation(world, cam, (96, 72))
        counts = [int((seg == i).sum()) for i in ids]
        score = (sum(n >= 8 for n in counts), float(np.log1p(counts).sum()) - 0.5 * cam.distance)
        if score > best_score:
            best, best_score = cam, score
    assert best is not None
    return best


def _segmentation(world: SimWorld, cam: Camera, size: tuple[int, int]) -> Any:
    w, h = size
    view = world.client.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch, 0.0, 2)
    proj = world.client.computeProjectionMatrixFOV(cam.fov, w / h, 0.05, 30.0)
    seg = world.client.getCameraImage(w, h, view, proj, renderer=bullet.ER_TINY_RENDERER)[4]
    return np.reshape(np.asarray(seg, dtype=np.int64), (h, w)) & ((1 << 24) - 1)  # body id in the low 24 bits


def snapshot(world: SimWorld, path: str | None = None, camera: Camera | None = None, size: tuple[int, int] = (640, 480)) -> Any:
    """Render an RGB image (H x W x 3 uint8); write it to ``path`` as PNG when given."""
    world.resting.show(world)  # a drink riding in a held container, drawn where it rides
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


Box = tuple[tuple[float, ...], tuple[float, ...]]
MOVED_M = 5e-4  # a link whose bounding box moved less than this (m) since it was drawn is not drawn again


def crop_projection(proj: Any, size: tuple[int, int], rect: tuple[int, int, int, int]) -> Any:
    """The projection (4x4 row-major) that renders only the pixels ``rect`` = (u0, v0, u1, v1)
    (columns u0..u1-1, rows v0..v1-1, row 0 at the top) of a ``size`` picture, at the same scale."""
    w, h = size
    u0, v0, u1, v1 = rect
    sx, sy = (u1 - u0) / w, (v1 - v0) / h  # the crop's share of the picture's width and height
    cx, cy = (u0 + u1) / w - 1.0, 1.0 - (v0 + v1) / h  # its centre in normalized device coordinates
    out = np.array(proj, dtype=float)
    out[0] = (proj[0] - cx * proj[3]) / sx
    out[1] = (proj[1] - cy * proj[3]) / sy
    return out


class Recorder:
    """Collects a frame every ``every_s`` simulated seconds while the world steps.

    Only what moved is drawn again: at each frame every link's bounding box is compared with the
    one it had when last drawn, and the rectangle of the picture that covers the moved links (where
    they were and where they are) is rendered -- the whole scene, through a projection cut to that
    rectangle -- and pasted over the previous frame.  Frames have no shadows, so what did not move
    looks the same in every frame.  The camera is chosen at the first frame and kept.
    """

    def __init__(self, every_s: float, camera: Camera | None, size: tuple[int, int]) -> None:
        if every_s <= 0 or min(size) < 16:
            raise ValueError(f"a recording needs every_s > 0 and a size of at least 16 x 16 (got {every_s}, {size})")
        self.every_s = every_s
        self.camera = camera
        self.size = size
        self.frames: list[Any] = []
        self.rendered_px = 0  # pixels rendered so far (a whole frame is size[0] * size[1])
        self._next = -math.inf
        self._drawn: dict[tuple[int, int], Box] = {}  # (body, link) -> bounding box when last drawn
        self._canvas: Any = None
        self._mats: tuple[Any, Any] | None = None
        self._floor: Any = None  # the picture of the floor alone

    def tick(self, world: SimWorld) -> None:
        """Called after each physics step."""
        if world.sim_time < self._next:
            return
        self._next = world.sim_time + self.every_s
        world.resting.show(world)  # a drink riding in a held container, drawn where it rides
        if self.camera is None:  # choose the view once: the same camera for every frame of a clip
            self.camera = default_camera(world)
        if self._mats is None:
            self._mats = _matrices(world, self.camera, self.size[0] / self.size[1])
        now = _link_boxes(world)
        if self._canvas is None:
            self._canvas = self._render(world, (0, 0, *self.size))
            self._drawn = now
        else:
            moved = [k for k, b in now.items() if k not in self._drawn or _moved(self._drawn[k], b)]
            gone = [k for k in self._drawn if k not in now]
            if moved or gone:
                rect = self._rect([now[k] for k in moved] + [self._drawn[k] for k in moved + gone if k in self._drawn])
                if rect is not None:
                    u0, v0, u1, v1 = rect
                    self._canvas = self._canvas.copy()  # earlier frames keep their pixels
                    self._canvas[v0:v1, u0:u1] = self._render(world, rect)
                for k in moved:
                    self._drawn[k] = now[k]
                for k in gone:
                    del self._drawn[k]
        self.frames.append(self._canvas)  # an unchanged frame shares the previous one's array

    def _rect(self, boxes: list[Box]) -> tuple[int, int, int, int] | None:
        """Pixels covering ``boxes`` (padded by 2), the whole picture when one is behind the camera,
        None when none is in the picture."""
        w, h = self.size
        assert self._mats is not None
        xy = _ndc(_corners(boxes), *self._mats)
        if xy is None:
            return (0, 0, w, h)
        u = (xy[:, 0] + 1) / 2 * w
        v = (1 - xy[:, 1]) / 2 * h
        u0, u1 = max(0, int(math.floor(u.min())) - 2), min(w, int(math.ceil(u.max())) + 2)
        v0, v1 = max(0, int(math.floor(v.min())) - 2), min(h, int(math.ceil(v.max())) + 2)
        return (u0, v0, u1, v1) if u1 > u0 and v1 > v0 else None

    def _render(self, world: SimWorld, rect: tuple[int, int, int, int]) -> Any:
        """The pixels ``rect`` of the scene.  The floor, a flat and evenly lit box whose big
        triangles are most of the renderer's work, is drawn once (``_floor_layer``) and shows
        wherever the renderer, run without it, drew nothing -- the same pixels as with it."""
        c = world.client
        if self._floor is None:
            self._floor = self._floor_layer(world)
        floor_rgba = c.getVisualShapeData(world.floor_id)[0][7]
        c.changeVisualShape(world.floor_id, -1, rgbaColor=(1, 1, 1, 0))
        try:
            rgb, depth = self._draw(world, rect)
        finally:
            c.changeVisualShape(world.floor_id, -1, rgbaColor=floor_rgba)
        u0, v0, u1, v1 = rect
        return np.where((depth >= 1.0)[:, :, None], self._floor[v0:v1, u0:u1], rgb)

    def _floor_layer(self, world: SimWorld) -> Any:
        """The whole picture with the floor alone (every other visual hidden, then given back its colour)."""
        c = world.client
        hidden: list[tuple[int, int, int, Any]] = []
        for i in range(c.getNumBodies()):
            body = c.getBodyUniqueId(i)
            if body == world.floor_id:
                continue
            shape_of_link: dict[int, int] = {}
            for vs in c.getVisualShapeData(body):
                k = shape_of_link[vs[1]] = shape_of_link.get(vs[1], -1) + 1
                hidden.append((body, vs[1], k, vs[7]))
        try:
            for body, link, k, _ in hidden:
                c.changeVisualShape(body, link, shapeIndex=k, rgbaColor=(1, 1, 1, 0))
            return self._draw(world, (0, 0, *self.size))[0]
        finally:
            for body, link, k, rgba in hidden:
                c.changeVisualShape(body, link, shapeIndex=k, rgbaColor=rgba)

    def _draw(self, world: SimWorld, rect: tuple[int, int, int, int]) -> tuple[Any, Any]:
        """RGB and depth of the pixels ``rect`` as the world's visuals are now."""
        assert self._mats is not None
        view, proj = self._mats
        u0, v0, u1, v1 = rect
        cw, ch = u1 - u0, v1 - v0
        crop = crop_projection(proj, self.size, rect)
        _, _, rgba, depth, _ = world.client.getCameraImage(
            cw, ch, view.T.reshape(-1).tolist(), crop.T.reshape(-1).tolist(), renderer=bullet.ER_TINY_RENDERER,
            shadow=0, lightDirection=(1.0, -0.6, 2.0), flags=bullet.ER_NO_SEGMENTATION_MASK)
        self.rendered_px += cw * ch
        return (np.reshape(np.asarray(rgba, dtype=np.uint8), (ch, cw, 4))[:, :, :3],
                np.reshape(np.asarray(depth, dtype=np.float32), (ch, cw)))


def _moved(a: Box, b: Box) -> bool:
    return max(abs(x - y) for x, y in zip(a[0] + a[1], b[0] + b[1])) > MOVED_M


def _link_boxes(world: SimWorld) -> dict[tuple[int, int], Box]:
    """Bounding box of every link of every body in the world now."""
    c = world.client
    out: dict[tuple[int, int], Box] = {}
    for i in range(c.getNumBodies()):
        body = c.getBodyUniqueId(i)
        for link in range(-1, c.getNumJoints(body)):
            lo, hi = c.getAABB(body, link)
            out[(body, link)] = (tuple(lo), tuple(hi))
    return out


def save_gif(frames: Sequence[Any], path: str, every_s: float) -> None:
    """Write frames as an animated GIF (one loop, real-time speed).

    Runs of one frame (the same array: nothing moved) become one GIF frame shown for as long; all
    frames share one palette, taken from a sample of them (so quantizing is a nearest-colour look-up).
    """
    from PIL import Image

    if not frames:
        raise ValueError("no frames recorded (call start_recording() before moving)")
    runs: list[tuple[Any, int]] = []
    for f in frames:
        if runs and runs[-1][0] is f:
            runs[-1] = (f, runs[-1][1] + 1)
        else:
            runs.append((f, 1))
    sample = [runs[i][0][::4, ::4] for i in np.linspace(0, len(runs) - 1, min(8, len(runs))).astype(int)]
    palette = Image.fromarray(np.concatenate(sample, axis=0)).quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f, _ in runs]
    durations = [max(20, int(round(n * every_s * 1000))) for _, n in runs]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=durations, loop=0, optimize=False)
