"""Recording a run: the camera frames what matters, and redrawing only what moved gives the
pictures a whole render would (pixel counts and pixel values, no timing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_sim_world import spec

from stamp.sim import render
from stamp.sim.world import World

SIZE = (160, 120)


def _recorder(world: World, size: tuple[int, int] = SIZE) -> render.Recorder:
    rec = render.Recorder(1e-6, render.default_camera(world), size)
    rec._mats = render._matrices(world, rec.camera, size[0] / size[1])
    return rec


def test_a_cut_projection_renders_the_same_pixels_as_the_whole_picture() -> None:
    with World(spec("cup_table")) as world:
        rec = _recorder(world)
        whole, _ = rec._draw(world, (0, 0, *SIZE))
        for u0, v0, u1, v1 in [(10, 5, 90, 70), (0, 60, 160, 120), (81, 0, 160, 61), (33, 44, 34, 45)]:
            part, _ = rec._draw(world, (u0, v0, u1, v1))
            assert part.shape == (v1 - v0, u1 - u0, 3)
            assert np.array_equal(part, whole[v0:v1, u0:u1])


def test_the_floor_drawn_once_gives_the_pixels_of_a_render_with_it() -> None:
    with World(spec("drinks_table")) as world:
        rec = _recorder(world)
        with_floor, _ = rec._draw(world, (0, 0, *SIZE))
        composed = rec._render(world, (0, 0, *SIZE))
        assert np.array_equal(composed, with_floor)
        assert np.array_equal(rec._draw(world, (0, 0, *SIZE))[0], with_floor)  # every colour given back


def test_camera_frames_the_robot_the_objects_and_the_person() -> None:
    for scene in ("cup_table", "drinks_table", "kitchen_fridge"):
        with World(spec(scene)) as world:
            cam = render.default_camera(world)
            corners = render._corners(render.framed_boxes(world))
            xy = render._ndc(corners, *render._matrices(world, cam, 4 / 3))
            assert xy is not None and np.abs(xy).max() <= render.MARGIN + 1e-6, scene
            assert np.abs(xy).max() > 0.6, scene  # fitted, not from afar
            framed = {b for b, _ in _boxes_of(world)}
            assert world.robot_id in framed and world.bodies["obj_human"].id in framed


def _boxes_of(world: World) -> list[tuple[int, int]]:
    boxes = render.framed_boxes(world)
    keys = [(world.robot_id, link) for link in range(-1, world.client.getNumJoints(world.robot_id))]
    for b in world.bodies.values():
        if b.spec.mass > 0 or any(p.side for p in b.spec.parts):
            keys += [(b.id, link) for link in range(-1, world.client.getNumJoints(b.id))]
    assert len(keys) == len(boxes)
    return keys


def test_a_recorded_frame_is_the_scene_as_it_is(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(render, "MOVED_M", 0.0)
    with World(spec("drinks_table")) as world:
        world.recorder = rec = _recorder(world)
        world.step_seconds(0.05)
        still = rec.rendered_px
        world.step_seconds(0.05)
        assert rec.rendered_px - still < 0.2 * len(rec.frames) * SIZE[0] * SIZE[1]  # little moves at rest
        world.set_joint_positions(("base_x", "right_j2"), (0.3, 0.6))
        world.step_seconds(0.1)
        fresh = rec._render(world, (0, 0, *SIZE))
        differ = (np.abs(rec.frames[-1].astype(int) - fresh).max(axis=2) > 0).mean()
        assert differ < 0.001
        assert not np.array_equal(rec.frames[0], rec.frames[-1])  # the robot moved in the clip


def test_gif_shows_a_still_run_of_frames_once(tmp_path: Path) -> None:
    from PIL import Image

    a = np.zeros((48, 64, 3), np.uint8)
    b = a.copy()
    b[10:20, 10:30] = (200, 30, 30)
    render.save_gif([a, a, a, b], str(tmp_path / "c.gif"), 0.2)
    im = Image.open(tmp_path / "c.gif")
    assert im.n_frames == 2 and im.size == (64, 48)
    assert im.info["duration"] == 600
    im.seek(1)
    assert np.asarray(im.convert("RGB"))[15, 15].tolist() == [200, 30, 30]
    with pytest.raises(ValueError, match="at least 16"):
        render.Recorder(0.1, None, (8, 8))
