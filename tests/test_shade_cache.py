"""The shade cache (softgfx/shade_cache.py): repeated opaque draws keep their per-pixel shading, and
the pictures are byte-identical to shading every pixel every time."""
from __future__ import annotations

import numpy as np
import pytest

from softgfx import transform as tf
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.programs import lit_textured
from softgfx.programs.basic import PASSTHROUGH
from softgfx import shade_cache
from softgfx.shade_cache import ShadeCache
from softgfx.shapes import uv_sphere
from softgfx.targets import DepthTarget, Framebuffer
from softgfx.texture import Texture

from raster_helpers import passthrough_mesh, window_to_clip

W, H = 48, 32
OPAQUE = DrawState(cull="none")


def quad(x0, y0, x1, y1, z=0.0, color=(0.2, 0.6, 0.9, 1.0)):
    clip = window_to_clip(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64), W, H, z=z)
    colors = np.tile(np.asarray(color, np.float32), (4, 1))
    colors[:, 0] = np.linspace(0.1, 0.9, 4)  # something that varies across the quad
    return passthrough_mesh(clip, [0, 1, 2, 0, 2, 3], colors)


def frame(pipe, fb, meshes):
    fb.clear((0.0, 0.0, 0.0, 1.0), depth=1.0)
    for mesh in meshes:
        pipe.draw(fb, PASSTHROUGH, mesh, state=OPAQUE)
    pipe.finish(fb)
    return fb.colors[0].data.copy()


def test_second_use_fills_and_third_use_reads_the_cache():
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    bg = quad(0, 0, W, H, z=0.5)
    pictures = []
    for _ in range(3):
        before = (pipe.stats.pixels_shaded, pipe.stats.pixels_cached)
        pictures.append(frame(pipe, fb, [bg]))
        pictures[-1] = (pictures[-1], pipe.stats.pixels_shaded - before[0], pipe.stats.pixels_cached - before[1])
    (p1, shaded1, cached1), (p2, shaded2, cached2), (p3, shaded3, cached3) = pictures
    assert (shaded1, cached1) == (W * H, 0)      # first use: shaded, key remembered
    assert (shaded2, cached2) == (W * H, 0)      # second use: shaded into a new entry
    assert (shaded3, cached3) == (0, W * H)      # third use: all from the cache
    assert np.array_equal(p1, p2) and np.array_equal(p1, p3)
    assert len(fb.shade_cache.entries) == 1


def test_pixels_uncovered_later_are_shaded_and_pictures_match_uncached():
    cached, plain = Pipeline(tile_size=16), Pipeline(tile_size=16, incremental=False)
    fa, fb = Framebuffer.create(W, H), Framebuffer.create(W, H)
    bg = quad(0, 0, W, H, z=0.5)
    for step in range(6):  # an occluder moving across the background
        x = 4 + 6 * step
        occluder = quad(x, 4, x + 10, 20, z=0.0, color=(1.0, 0.1, 0.1, 1.0))
        a = frame(cached, fa, [bg, occluder])
        b = frame(plain, fb, [bg, occluder])
        assert np.array_equal(a, b), step
    assert cached.stats.pixels_cached > 0
    assert plain.stats.pixels_cached == 0


def test_a_changed_uniform_or_mesh_is_a_new_key():
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    tex = Texture(np.random.default_rng(1).random((8, 8, 4)).astype(np.float32), filter="trilinear")
    mesh = Mesh.from_meshdata(uv_sphere(12, 8))
    proj = tf.perspective(np.radians(45.0), W / H, 0.1, 10.0)
    view = tf.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))

    def draw(model, m=mesh):
        fb.clear((0.0, 0.0, 0.0, 1.0), depth=1.0)
        u = lit_textured.uniforms(model, view, proj, (0.0, 0.0, 3.0), (0.3, 0.5, 1.0))
        pipe.draw(fb, lit_textured.PROGRAM, m, u, {"albedo": tex}, OPAQUE)
        pipe.finish(fb)
        return fb.colors[0].data.copy()

    still = tf.rotate_y(0.3)
    for _ in range(3):
        first = draw(still)
    assert pipe.stats.pixels_cached > 0
    reference = Pipeline(tile_size=16, incremental=False)
    for model in (tf.rotate_y(0.5), still):  # a new key shades, the old one is still kept
        cached_before = pipe.stats.pixels_cached
        got = draw(model)
        fb2 = Framebuffer.create(W, H)
        fb2.clear((0.0, 0.0, 0.0, 1.0), depth=1.0)
        u = lit_textured.uniforms(model, view, proj, (0.0, 0.0, 3.0), (0.3, 0.5, 1.0))
        reference.draw(fb2, lit_textured.PROGRAM, mesh, u, {"albedo": tex}, OPAQUE)
        assert np.array_equal(got, fb2.colors[0].data)
    assert pipe.stats.pixels_cached > cached_before  # `still` came back from the cache
    assert np.array_equal(got, first)
    other = Mesh(mesh.attributes, mesh.indices, "copy")  # same contents, another mesh: another key
    shaded_before = pipe.stats.pixels_shaded
    draw(still, other)
    assert pipe.stats.pixels_shaded > shaded_before


def test_a_depth_texture_in_the_cached_part_disables_the_cache():
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    depth = DepthTarget(8, 8)
    tex = Texture.from_depth(depth)
    assert tex.dynamic
    mesh = Mesh.from_meshdata(uv_sphere(12, 8))
    proj = tf.perspective(np.radians(45.0), W / H, 0.1, 10.0)
    view = tf.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    u = lit_textured.uniforms(np.eye(4), view, proj, (0.0, 0.0, 3.0), (0.3, 0.5, 1.0))
    for value in (0.2, 0.4, 0.9):
        depth.clear(value)  # the texture's contents change between draws
        fb.clear((0.0, 0.0, 0.0, 1.0), depth=1.0)
        pipe.draw(fb, lit_textured.PROGRAM, mesh, u, {"albedo": tex}, OPAQUE)
        pipe.finish(fb)
        assert np.allclose(fb.colors[0].data[H // 2, W // 2, :3] > 0, True)
    assert pipe.stats.pixels_cached == 0
    assert not fb.shade_cache.entries


def test_a_colour_mask_or_a_blended_draw_is_not_cached():
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    bg = quad(0, 0, W, H, z=0.5)
    masked = DrawState(cull="none", color_write=(True, False, True, True))
    blended = DrawState(cull="none", blend="alpha", depth_write=False)
    for state in (masked, blended):
        for _ in range(3):
            fb.clear((0.0, 0.0, 0.0, 1.0), depth=1.0)
            pipe.draw(fb, PASSTHROUGH, bg, state=state)
            pipe.finish(fb)
    assert pipe.stats.pixels_cached == 0


def test_a_budget_too_small_for_an_entry_keeps_nothing():
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    fb.shade_cache = ShadeCache(budget_bytes=100)
    bg = quad(0, 0, W, H, z=0.5)
    pictures = [frame(pipe, fb, [bg]) for _ in range(3)]
    assert pipe.stats.pixels_cached == 0 and not fb.shade_cache.entries
    assert all(np.array_equal(pictures[0], p) for p in pictures)


def test_the_least_recently_used_entry_goes_first():
    cache = ShadeCache(budget_bytes=3 * (W * H * (1 + 16)))
    for key in ("a", "b", "c", "d"):
        assert cache.lookup(key, H, W, [4]) is None   # first sight
        assert cache.lookup(key, H, W, [4]) is not None
    assert list(cache.entries) == ["b", "c", "d"]
    assert cache.nbytes <= cache.budget_bytes


def test_mesh_arrays_are_read_only_copies():
    attrs = np.zeros((3, 8), np.float32)
    idx = np.array([[0, 1, 2]], np.int32)
    mesh = Mesh(attrs, idx)
    attrs[0, 0] = 5.0  # the caller's array stays theirs
    assert mesh.attributes[0, 0] == 0.0
    with pytest.raises(ValueError):
        mesh.attributes[0, 0] = 1.0
    with pytest.raises(ValueError):
        mesh.indices[0, 0] = 1


@pytest.mark.parametrize("debug_view", ["final", "normals", "shadow_factor"])
def test_game_flight_is_byte_identical_with_and_without_caching_the_static_parts(debug_view):
    from game.flight import first_busy_tick, fly
    from game.render.frame import GameRenderer

    cached = GameRenderer(120, 68, seed=7, debug_view=debug_view)
    plain = GameRenderer(120, 68, seed=7, debug_view=debug_view, cache_static=False)
    start = first_busy_tick(7) - 12
    frames = 0
    for world in fly(7, start + 24):
        if world.tick < start or world.tick % 3:
            continue
        a = cached.render(world).copy()
        b = plain.render(world)
        assert np.array_equal(a, b), world.tick
        # the glow as the bloom left it (cached: a blurred copy; the bright target keeps the pass's output)
        assert np.array_equal(cached.post.bloom_input, plain.post.bloom_input), world.tick
        assert cached.post.bloom_input is not cached.bright.read_array()
        frames += 1
    assert frames >= 8
    assert cached.pipe.stats.pixels_cached > 0
    # the ground's prepared values (the surface program's two stages) were kept and reused
    from game.render.programs import surface
    assert any(key[0] == surface.PROGRAM.serial for key in cached.fb.shade_cache.entries)


def test_clear_to_a_read_only_image_restores_exactly_what_was_drawn_over():
    from softgfx.targets import ColorTarget
    rng = np.random.default_rng(5)
    image = rng.random((H, W, 4)).astype(np.float32)
    image.flags.writeable = False
    pipe = Pipeline(tile_size=16)
    fb = Framebuffer.create(W, H)
    target = fb.colors[0]
    for step in range(4):
        fb.clear_depth(1.0)
        target.clear_to(image)
        assert np.array_equal(target.read_array(), image), step
        x = 3 + 9 * step
        pipe.draw(fb, PASSTHROUGH, quad(x, 2, x + 7, 11, z=0.0), state=OPAQUE)
        pipe.finish(fb)
        assert not np.array_equal(target.read_array(), image)
    target.data[H - 1, W - 1] = 7.0       # a write through `data` is not reported: all blocks count
    target.clear_to(image)
    assert np.array_equal(target.read_array(), image)
    writable = image.copy()                # a writable image may change: always copied whole
    target.clear_to(writable)
    writable[0, 0] = 3.0
    target.clear_to(writable)
    assert np.array_equal(target.read_array(), writable)
    with pytest.raises(ValueError):
        target.clear_to(np.zeros((H, W, 3), np.float32))
    with pytest.raises(ValueError):
        ColorTarget(4, 4).clear_to(np.zeros((H, W, 4), np.float32))


@pytest.mark.parametrize("shape", [(1, 1), (7, 13), (128, 128)])
def test_prefix_sum_2d_counts_the_marked_blocks_of_every_rectangle(shape):
    rng = np.random.default_rng(shape[0])
    mask = (rng.random(shape) < 0.3).astype(np.uint8)
    summed = shade_cache.prefix_sum_2d(mask)
    want = np.zeros((shape[0] + 1, shape[1] + 1), np.int64)
    want[1:, 1:] = mask.astype(np.int64).cumsum(0).cumsum(1)
    assert np.array_equal(summed, want)
