"""A scene recorded and run by `Pipeline.execute` equals the same calls made one by one, frame
after frame, incremental or not; recording allocates nothing per draw in steady state."""
from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from raster_helpers import passthrough_mesh, window_to_clip
from softgfx.pipeline import DrawState, Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.scene import Scene
from softgfx.targets import Framebuffer

W, H = 72, 40
STATES = (DrawState(), DrawState(blend="alpha", depth_write=False), DrawState(depth_test="less"),
          DrawState(blend="add", depth_write=False, cull="none"), DrawState(depth_test="always"))


def quad(x0, y0, x1, y1, color, z):
    xy = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64)
    colors = np.tile(np.asarray(color, np.float32), (4, 1))
    return passthrough_mesh(window_to_clip(xy, W, H, z=np.full(4, z)), [[0, 1, 2], [0, 2, 3]], colors)


def random_frame(rng, previous):
    """Commands of a frame: mostly the last frame's, some moved, some new, some gone, a clear here
    and there. A command: ("clear", color or None, depth) or ("draw", mesh, state index)."""
    if previous is None or rng.random() < 0.1:
        previous = [("clear", (0.1, 0.2, 0.3, 1.0), 1.0)]
    out = []
    for c in previous:
        r = rng.random()
        if c[0] == "draw" and r < 0.15:
            continue                                        # it went
        if c[0] == "draw" and r < 0.35:
            c = new_draw(rng)                               # it changed
        out.append(c)
        if rng.random() < 0.15:
            out.append(new_draw(rng) if rng.random() < 0.8 else ("clear", None, float(rng.choice([1.0, 0.5]))))
    return out


def new_draw(rng):
    x0, y0 = rng.uniform(-8, W), rng.uniform(-8, H)
    size = rng.uniform(3, 30)
    color = tuple(float(v) for v in rng.uniform(0.0, 1.0, 4))
    return ("draw", quad(x0, y0, x0 + size, y0 + size * rng.uniform(0.5, 1.5), color, rng.uniform(-0.9, 0.9)),
            int(rng.integers(len(STATES))))


def record(scene, frame):
    scene.reset()
    scene.label("pass")
    for c in frame:
        if c[0] == "clear":
            scene.clear(c[1], c[2])
        else:
            scene.draw(PASSTHROUGH, c[1], state=STATES[c[2]])
    return scene


def one_by_one(pipe, fb, frame):
    for c in frame:
        if c[0] == "clear":
            if c[1] is None:
                fb.clear_depth(c[2])
            else:
                fb.clear(c[1], c[2])
        else:
            pipe.draw(fb, PASSTHROUGH, c[1], state=STATES[c[2]])
    pipe.finish(fb)


@pytest.mark.parametrize("incremental", [True, False])
def test_a_recorded_scene_equals_the_same_calls_one_by_one(incremental):
    rng = np.random.default_rng(3)
    fb, ref = Framebuffer.create(W, H, colors=2), Framebuffer.create(W, H, colors=2)
    pipe, plain, scene = Pipeline(tile_size=16, incremental=incremental), Pipeline(tile_size=16, incremental=False), Scene()
    frame, partial = None, 0
    for index in range(40):
        frame = random_frame(rng, frame)
        damage = pipe.execute(fb, record(scene, frame))
        one_by_one(plain, ref, frame)
        for got, want in zip(fb.colors + [fb.depth], ref.colors + [ref.depth]):
            np.testing.assert_array_equal(got.read_array() if hasattr(got, "read_array") else got.array_for_drawing(),
                                          want.read_array() if hasattr(want, "read_array") else want.array_for_drawing(),
                                          err_msg=f"frame {index}")
        if incremental:
            partial += not damage.all()
        else:
            assert damage is None
    assert not incremental or partial >= 10, f"only {partial} frames were redrawn in part"


def test_a_scene_opening_with_a_layer_starts_from_its_picture():
    """clear, static draws, depth clear: the layer is rendered once and each frame clears to it;
    a change in the layer's draws renders it again."""
    fb, ref = Framebuffer.create(W, H, colors=2), Framebuffer.create(W, H, colors=2)
    pipe, plain, scene = Pipeline(tile_size=16), Pipeline(tile_size=16, incremental=False), Scene()
    sky = ("draw", quad(0, 0, W, H, (0.2, 0.4, 0.6, 1.0), 0.99), 0)
    rng = np.random.default_rng(5)
    for index in range(8):
        if index == 5:
            sky = ("draw", quad(0, 0, W / 2, H, (0.9, 0.1, 0.1, 1.0), 0.99), 0)
        frame = [("clear", (0.0, 0.0, 0.0, 1.0), 1.0), sky, ("clear", None, 1.0), new_draw(rng)]
        pipe.execute(fb, record(scene, frame))
        one_by_one(plain, ref, frame)
        for got, want in zip(fb.colors, ref.colors):
            np.testing.assert_array_equal(got.read_array(), want.read_array(), err_msg=f"frame {index}")
        np.testing.assert_array_equal(fb.depth.array_for_drawing(), ref.depth.array_for_drawing())
        layer = fb.history.layer
        assert layer is not None and not layer[0].flags.writeable
        if index in (0, 4):
            kept = layer
        if index in (1, 4):
            assert layer is kept, "the layer was rendered again although its draws did not change"
    assert fb.history.layer is not kept


def test_recording_allocates_nothing_per_draw_in_steady_state():
    meshes = [quad(k, k, k + 9, k + 7, (1.0, 0.5, 0.25, 1.0), 0.1) for k in range(20)]
    uniforms, textures, state = {}, {}, STATES[1]
    scene = Scene()

    def frame():
        scene.reset()
        scene.label("pass")
        scene.clear((0.0, 0.0, 0.0, 1.0), 1.0)
        for m in meshes:
            scene.draw(PASSTHROUGH, m, uniforms, textures, state)
        scene.clear_depth(1.0)

    frame()
    frame()
    tracemalloc.start()
    try:
        before = tracemalloc.take_snapshot()
        for _ in range(50):
            frame()
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    grown = [s for s in after.compare_to(before, "lineno")
             if s.size_diff > 0 and s.traceback[0].filename.replace("\\", "/").endswith("softgfx/scene.py")]
    assert not grown, grown
    assert scene.count == len(meshes) + 3


def test_execute_says_what_is_wrong_with_its_arguments():
    fb, pipe, scene = Framebuffer.create(W, H, colors=1), Pipeline(), Scene()
    with pytest.raises(TypeError, match="Scene"):
        pipe.execute(fb, [("draw",)])
    with pytest.raises(TypeError, match="Framebuffer"):
        pipe.execute(None, scene)
    scene.clear((1.0, 0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match="4 components"):
        pipe.execute(fb, scene)
    scene.reset()
    scene.clear_depth(1.0)
    with pytest.raises(ValueError, match="no depth target"):
        pipe.execute(Framebuffer.create(W, H, colors=1, depth=False), scene)
    scene.reset()
    scene.draw(PASSTHROUGH, "not a mesh")
    with pytest.raises(TypeError, match="Mesh"):
        pipe.execute(fb, scene)


def test_a_depth_clear_between_opaque_draws_shades_each_pixel_once():
    """A background, a depth clear, then draws over it: the draws after the clear join the same
    visibility buffer, so each pixel is shaded once, by the draw that shows there."""
    fb, ref = Framebuffer.create(W, H, colors=2), Framebuffer.create(W, H, colors=2)
    pipe, plain = Pipeline(tile_size=16, incremental=False), Pipeline(tile_size=16, incremental=False)
    frame = [("clear", (0.0, 0.0, 0.0, 1.0), 1.0), ("draw", quad(0, 0, W, H, (0.2, 0.4, 0.6, 1.0), -0.5), 0),
             ("clear", None, 1.0), ("draw", quad(8, 4, 40, 30, (0.9, 0.1, 0.1, 1.0), 0.5), 0),
             ("draw", quad(20, 10, 60, 36, (0.1, 0.9, 0.1, 1.0), 0.2), 2),
             ("clear", None, 0.5), ("draw", quad(30, 0, 50, 20, (0.1, 0.1, 0.9, 1.0), 0.4), 0)]
    pipe.execute(fb, record(Scene(), frame))
    one_by_one(plain, ref, frame)
    for got, want in zip(fb.colors, ref.colors):
        np.testing.assert_array_equal(got.read_array(), want.read_array())
    np.testing.assert_array_equal(fb.depth.array_for_drawing(), ref.depth.array_for_drawing())
    assert pipe.stats.pixels_shaded == W * H
    assert plain.stats.pixels_shaded > W * H
