"""The scissor, masked clears and damage tracking: redrawing only the damaged blocks gives the bytes
of redrawing everything (softgfx.damage, Framebuffer.scissor)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import run_python
from raster_helpers import passthrough_mesh, window_to_clip
from softgfx.blocks import BLOCK
from softgfx.damage import DepthChanges
from softgfx.pipeline import DrawState, Pipeline
from softgfx.programs.basic import DEPTH_ONLY, PASSTHROUGH
from softgfx.scene import Scene
from softgfx.targets import ColorTarget, DepthTarget, Framebuffer

BLENDED = DrawState(blend="alpha", depth_write=False, cull="none")
OPAQUE = DrawState(cull="none")


def random_scene(rng, w, h, n=24):
    """Meshes of random coloured triangles at random depths (some half transparent)."""
    out = []
    for k in range(4):
        xy = rng.uniform([-10, -10], [w + 10, h + 10], (3 * n, 2))
        clip = window_to_clip(xy, w, h, z=rng.uniform(-0.9, 0.9, 3 * n))
        colors = rng.random((3 * n, 4)).astype(np.float32)
        colors[:, 3] = 0.6 if k % 2 else 1.0
        out.append((passthrough_mesh(clip, np.arange(3 * n).reshape(-1, 3), colors), BLENDED if k % 2 else OPAQUE))
    return out


def draw_all(fb, scene, tile):
    pipe = Pipeline(tile_size=tile)
    for mesh, state in scene:
        pipe.draw(fb, PASSTHROUGH, mesh, state=state)
    pipe.finish(fb)


def background(w, h, seed):
    return np.random.default_rng(seed).random((h, w, 4)).astype(np.float32)


@pytest.mark.parametrize("size,tile", [((61, 37), 16), ((64, 64), 8), ((100, 30), 64)])
def test_a_scissored_frame_changes_the_marked_blocks_exactly_as_an_unscissored_one(size, tile):
    w, h = size
    rng = np.random.default_rng(w * h)
    scene = random_scene(rng, w, h)
    full = Framebuffer.create(w, h, colors=1)
    full.colors[0].clear_to(background(w, h, 1))
    full.clear_depth(1.0)
    draw_all(full, scene, tile)
    scissored = Framebuffer.create(w, h, colors=1)
    scissored.colors[0].clear_to(background(w, h, 2))   # another picture outside the scissor
    scissored.depth.clear(0.5)
    mask = (rng.random((scissored.block_rows, scissored.block_cols)) < 0.4).astype(np.uint8)
    scissored.scissor = mask
    scissored.colors[0].clear_to(background(w, h, 1), scissored.scissor)
    scissored.clear_depth(1.0)                          # the framebuffer's clears obey the scissor
    draw_all(scissored, scene, tile)
    scissored.scissor = None
    inside = np.kron(mask, np.ones((BLOCK, BLOCK), np.uint8))[:h, :w].astype(bool)
    a, b = full.colors[0].data, scissored.colors[0].data
    assert np.array_equal(a[inside], b[inside])
    assert np.array_equal(b[~inside], background(w, h, 2)[~inside])
    assert np.array_equal(full.depth.data[inside], scissored.depth.data[inside])
    assert np.all(scissored.depth.data[~inside] == np.float32(0.5))
    assert (a[inside] != background(w, h, 1)[inside]).any()   # the scene drew inside


@pytest.mark.parametrize("size", [(1, 1), (3, 1), (13, 7), (97, 31)])
def test_a_full_colour_clear_writes_the_value_bit_for_bit_everywhere(size):
    w, h = size
    t = ColorTarget(w, h)
    t.data[...] = np.float32(7.0)
    value = np.array([-0.0, np.nan, 1e-45, -3.4e38], np.float32)
    t.clear(value)
    got = t.data.view(np.uint32)
    assert np.array_equal(got, np.broadcast_to(value.view(np.uint32), (h, w, 4)))


def test_masked_clears_and_what_the_targets_know_afterwards():
    fb = Framebuffer.create(20, 12, colors=1)
    mask = np.zeros((fb.block_rows, fb.block_cols), np.uint8)
    mask[0, 1] = 1
    fb.clear(color=(0.0, 0.0, 0.0, 0.0), depth=1.0)
    fb.scissor = mask
    fb.clear(color=(1.0, 0.5, 0.25, 1.0), depth=0.25)
    fb.scissor = None
    c, d = fb.colors[0].data, fb.depth.data
    assert np.all(c[:8, 8:16] == np.float32([1.0, 0.5, 0.25, 1.0])) and not c[8:, :].any() and not c[:, :8].any()
    assert np.all(d[:8, 8:16] == np.float32(0.25)) and np.all(d[8:, :] == 1.0)
    # a depth target's drawn blocks: cleared blocks are clean, a masked clear to another value
    # makes every other block unknown
    t = DepthTarget(20, 12)
    t.clear(1.0)
    assert not t.drawn_blocks().any()
    t.clear(0.5, mask)
    assert t.drawn_blocks().sum() == t.drawn_blocks().size - 1 and t.drawn_blocks()[0, 1] == 0
    with pytest.raises(ValueError, match="block mask"):
        fb.scissor = np.zeros((3, 3), np.uint8)
    with pytest.raises(ValueError, match="block mask"):
        t.clear(1.0, mask.astype(np.int32))


def test_a_masked_clear_to_the_clean_value_fills_only_blocks_drawn_since():
    """Blocks not drawn since they were cleared to the value hold it already: a masked clear to it
    fills only the marked blocks that were drawn (the shadow map's clear under its damage)."""
    t = DepthTarget(24, 16)
    t.clear(1.0)
    t.array_for_drawing()[0:8, 0:8] = 0.5          # drawn, and reported as drawn
    t.note_drawn(np.array([[0, 0, 8, 8]], np.int32))
    t.array_for_drawing()[8:16, 8:16] = 0.25       # written behind the target's back: not reported
    mask = np.ones((t.block_rows, t.block_cols), np.uint8)
    mask[0, 2] = 0
    t.array_for_drawing()[0:8, 16:24] = 0.75       # outside the mask
    t.note_drawn(np.array([[16, 0, 24, 8]], np.int32))
    t.clear(1.0, mask)
    d = t.array_for_drawing()
    assert np.all(d[0:8, 0:8] == 1.0)              # marked and drawn: filled
    assert np.all(d[8:16, 8:16] == 0.25)           # marked, known clean: not touched
    assert np.all(d[0:8, 16:24] == 0.75)           # not marked: not touched
    np.testing.assert_array_equal(t.drawn_blocks(), np.array([[0, 0, 1], [0, 0, 0]], np.uint8))


def test_clear_to_with_a_mask_restores_only_the_marked_blocks():
    fb = Framebuffer.create(24, 16, colors=1)
    sky = background(24, 16, 3)
    sky.flags.writeable = False
    target = fb.colors[0]
    target.clear_to(sky)
    fb.scissor = np.ones((fb.block_rows, fb.block_cols), np.uint8)
    draw_all(fb, random_scene(np.random.default_rng(4), 24, 16), 8)   # draws over some blocks
    fb.scissor = None
    drawn = target.read_array().copy()
    mask = np.zeros((fb.block_rows, fb.block_cols), np.uint8)
    mask[1, :2] = 1
    target.clear_to(sky, mask)
    now = target.read_array()
    inside = np.kron(mask, np.ones((8, 8), np.uint8)).astype(bool)
    assert np.array_equal(now[inside], sky[inside]) and np.array_equal(now[~inside], drawn[~inside])
    target.clear_to(sky)   # the rest is still known to be drawn over: a full clear restores it
    assert np.array_equal(target.read_array(), sky)


def quad(x0, y0, x1, y1, w, h, color=(1.0, 0.0, 0.0, 1.0), z=0.0):
    xy = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64)
    colors = np.tile(np.asarray(color, np.float32), (4, 1))
    return passthrough_mesh(window_to_clip(xy, w, h, z=np.full(4, z)), [[0, 1, 2], [0, 2, 3]], colors)


def record(scene, *meshes):
    """A scene of PASSTHROUGH draws of `meshes`, None recording a depth clear."""
    scene.reset()
    for m in meshes:
        if m is None:
            scene.clear_depth(1.0)
        else:
            scene.draw(PASSTHROUGH, m, state=OPAQUE)
    return scene


def test_execute_damages_what_moved_appeared_or_went():
    w, h = 64, 48
    fb = Framebuffer.create(w, h, colors=1)
    pipe, scene = Pipeline(tile_size=16), Scene()
    still, mover = quad(2, 2, 14, 14, w, h), quad(30, 20, 38, 28, w, h)
    assert pipe.execute(fb, record(scene, still, mover)).all()          # the first frame: everything
    assert not pipe.execute(fb, record(scene, still, mover)).any()      # the same draws: nothing
    moved = quad(40, 20, 48, 28, w, h)
    mask = pipe.execute(fb, record(scene, still, moved))
    expect = np.zeros_like(mask)
    expect[20 // BLOCK:27 // BLOCK + 1, 30 // BLOCK:37 // BLOCK + 1] = 1          # where it was (pixels 30..37, 20..27)
    expect[20 // BLOCK:27 // BLOCK + 1, 40 // BLOCK:47 // BLOCK + 1] = 1          # where it is
    np.testing.assert_array_equal(mask, expect)
    assert pipe.execute(fb, record(scene, still, None)).all()           # it went, and a clear came
    assert not pipe.execute(fb, record(scene, still, None)).any()
    fb.colors[0].data                                                    # a write outside execute ...
    assert pipe.execute(fb, record(scene, still, None)).all()           # ... makes the next frame all damage
    assert pipe.execute(fb, record(scene, still, None)) is not None
    assert Pipeline(tile_size=16, incremental=False).execute(fb, record(scene, still)) is None


def test_depth_changes_are_found_block_by_block():
    w = h = 64
    shadow = Framebuffer([], DepthTarget(w, h, "map"))
    pipe, changes = Pipeline(tile_size=16), DepthChanges(shadow.depth)
    state = DrawState(cull="none")

    def frame(x0):
        shadow.clear_depth(1.0)
        pipe.draw(shadow, DEPTH_ONLY, quad(x0, 8, x0 + 8, 16, w, h, z=-0.5), {"mvp": np.eye(4)},
                  state=state)
        pipe.finish(shadow)
        return changes.update()

    assert frame(8).all()                       # the first frame: everything
    assert not frame(8).any()                   # the same picture
    got = frame(16)                             # moved one block to the right
    expect = np.zeros_like(got)
    expect[1, 1] = expect[1, 2] = 1
    np.testing.assert_array_equal(got, expect)
    assert not frame(16).any()


@pytest.mark.parametrize("h, w", [(64, 64), (37, 29), (1, 9), (8, 1)])
def test_block_comparison_marks_exactly_the_blocks_whose_bits_differ(h, w):
    """_compare_blocks against numpy: a candidate block is changed when any texel's bits differ
    (NaNs with other payloads, -0 against +0), the kept copy follows the candidates and nothing
    else, and a mask wider or taller than the target reads and writes nothing outside it."""
    from softgfx.damage import _compare_blocks
    rng = np.random.default_rng(h * 100 + w)
    rows, cols = -(-h // BLOCK), -(-w // BLOCK)
    for trial in range(6):
        kept = rng.random((h, w), dtype=np.float32)
        current = kept.copy()
        flat = current.reshape(-1)
        picks = rng.choice(flat.size, size=min(flat.size, 5), replace=False)
        specials = np.array([np.nan, -0.0, np.inf, 0.5, 2.0], np.float32)
        flat[picks] = specials[: picks.size]
        nan_bits = current.view(np.uint32).reshape(-1)
        if trial % 2:   # a NaN in both with different payloads
            kept.view(np.uint32).reshape(-1)[picks[0]] = 0x7FC00001
            nan_bits[picks[0]] = 0x7FC00002
        extra = trial % 3   # block rows and columns beyond the target's
        candidates = (rng.random((rows + extra, cols + extra)) < 0.7).astype(np.uint8)
        changed = np.zeros_like(candidates)
        before = kept.copy()
        _compare_blocks(current, kept, candidates, changed)
        differs = current.view(np.uint32) != before.view(np.uint32)
        expect = np.zeros_like(candidates)
        follows = before.copy()
        for by in range(rows):
            for bx in range(cols):
                if candidates[by, bx]:
                    block = (slice(by * BLOCK, (by + 1) * BLOCK), slice(bx * BLOCK, (bx + 1) * BLOCK))
                    expect[by, bx] = differs[block].any()
                    follows[block] = current[block]
        np.testing.assert_array_equal(changed, expect)
        np.testing.assert_array_equal(kept.view(np.uint32), follows.view(np.uint32))


FLIGHT_SIZE = (160, 90)


def fly_both_ways(frames, warmup=0, **options):
    from bench.flight import benchmark_worlds
    from game.render.frame import GameRenderer
    w, h = FLIGHT_SIZE
    kept = GameRenderer(w, h, seed=7, **options)
    plain = GameRenderer(w, h, seed=7, cache_static=False, **options)
    partial = 0
    for index, world in benchmark_worlds(warmup, frames):
        a = kept.render(world).copy()
        b = plain.render(world)
        assert np.array_equal(a, b), f"frame {index} (tick {world.tick})"
        tracker = kept.fb.history.damage
        partial += tracker.damaged_blocks < tracker.blocks
    return kept, partial


def test_the_benchmark_flight_is_byte_identical_with_damage_tracking():
    kept, partial = fly_both_ways(40)
    assert partial >= 20, "most frames should redraw only part of the picture"
    assert kept.pipe.stats.pixels_cached > 0


@pytest.mark.parametrize("options", [dict(debug_view="shadow_factor"), dict(bloom_levels=1), dict(shadows=False),
                                     dict(tile_size=16)])
def test_damage_tracking_with_other_switches(options):
    """The same bytes as redrawing everything, and most frames took the partial path (the first
    frame is all damage): a tracker that fell back to full redraws would compare full with full."""
    kept, partial = fly_both_ways(12, **options)
    assert partial >= 8, f"only {partial} of 12 frames redrew part of the picture"


FLIGHT_SCRIPT = r'''
import hashlib
from bench.flight import benchmark_worlds
from game.render.frame import GameRenderer
digest = hashlib.sha256()
r = GameRenderer(128, 72, seed=7, tile_size=TILE)
for _, world in benchmark_worlds(0, 12):
    digest.update(r.render(world).tobytes())
print(digest.hexdigest())
'''


def test_a_damage_tracked_flight_is_identical_for_threads_and_tiles():
    outs = {run_python(FLIGHT_SCRIPT.replace("TILE", str(tile)), env={"NUMBA_NUM_THREADS": threads}).strip()
            for threads in ("1", "2") for tile in (16, 64)}
    assert len(outs) == 1, outs


def test_grow_blocks_is_a_square_dilation():
    from softgfx.damage import grow_blocks
    m = np.zeros((7, 9), np.uint8)
    m[3, 4] = 1
    m[0, 8] = 1
    g = grow_blocks(m, 2)
    expect = np.zeros_like(m)
    expect[1:6, 2:7] = 1
    expect[0:3, 6:9] = 1
    np.testing.assert_array_equal(g, expect)
    np.testing.assert_array_equal(grow_blocks(m, 0), m)
    assert grow_blocks(m, 50).all()


def test_grow_blocks_matches_a_shifted_or_reference():
    """The kernel (each marked block fills its square) against shifted ORs of the whole mask, on
    random masks of several densities, shapes and radii, uint8 or bool; a negative radius grows
    nothing, and the input is left alone."""
    from softgfx.damage import grow_blocks
    rng = np.random.default_rng(4)

    def reference(mask, radius):
        out = mask != 0
        for axis in (0, 1):
            grown = out.copy()
            for k in range(1, max(radius, 0) + 1):
                if k >= out.shape[axis]:
                    break
                if axis == 0:
                    grown[k:] |= out[:-k]
                    grown[:-k] |= out[k:]
                else:
                    grown[:, k:] |= out[:, :-k]
                    grown[:, :-k] |= out[:, k:]
            out = grown
        return out.astype(np.uint8)

    for _ in range(60):
        shape = (int(rng.integers(1, 40)), int(rng.integers(1, 60)))
        mask = (rng.random(shape) < rng.choice([0.0, 0.02, 0.2, 0.9])).astype(np.uint8)
        radius = int(rng.integers(-1, 6))
        for given in (mask, mask.astype(bool), mask * 7):
            before = given.copy()
            got = grow_blocks(given, radius)
            assert got.dtype == np.uint8 and got.shape == shape
            np.testing.assert_array_equal(got, reference(mask, radius))
            np.testing.assert_array_equal(given, before)


def test_a_draw_that_comes_or_goes_damages_only_its_own_box():
    w, h = 64, 48
    fb = Framebuffer.create(w, h, colors=1)
    pipe, scene = Pipeline(tile_size=16), Scene()
    a, b, c = quad(2, 2, 10, 10, w, h), quad(40, 30, 48, 38, w, h), quad(2, 30, 10, 38, w, h)
    extra = quad(20, 2, 28, 10, w, h)
    expect = np.zeros((fb.block_rows, fb.block_cols), np.uint8)
    expect[0:2, 20 // BLOCK:27 // BLOCK + 1] = 1                          # only where the extra draw is
    pipe.execute(fb, record(scene, a, None, b, c))
    np.testing.assert_array_equal(pipe.execute(fb, record(scene, a, extra, None, b, c)), expect)   # came before a clear
    np.testing.assert_array_equal(pipe.execute(fb, record(scene, a, None, b, c)), expect)          # went
    np.testing.assert_array_equal(pipe.execute(fb, record(scene, a, None, b, extra, c)), expect)   # came in the middle
    swapped = expect.copy()
    swapped[30 // BLOCK:37 // BLOCK + 1, 40 // BLOCK:47 // BLOCK + 1] = 1   # ... and b, which it swapped places with
    np.testing.assert_array_equal(pipe.execute(fb, record(scene, a, None, extra, b, c)), swapped)
    assert pipe.execute(fb, record(scene, a, extra, b, c)).all()     # the clear went: everything


def test_the_shadow_map_is_redrawn_only_where_the_ship_moved():
    """With the caches, the shadow pass goes through a damage tracker of its own: while the ship
    holds still it draws nothing and reports no changed texel block; when the ship moves, the map
    equals the one a renderer without caches draws."""
    from bench.flight import benchmark_worlds
    from game.render.frame import GameRenderer
    w, h = FLIGHT_SIZE
    kept = GameRenderer(w, h, seed=7)
    plain = GameRenderer(w, h, seed=7, cache_static=False)
    worlds = benchmark_worlds(0, 3)
    for _, world in worlds:
        kept.render(world)
        plain.render(world)
        assert np.array_equal(kept.shadow_fb.depth.array_for_drawing(), plain.shadow_fb.depth.array_for_drawing())
    tracker, changes = kept.shadow_fb.history.damage, kept.shadow_fb.depth.changes
    assert 0 < tracker.damaged_blocks < tracker.blocks // 4
    assert changes.changed.any()
    before = kept.shadow_fb.depth.array_for_drawing().copy()
    passed = kept.pipe.stats.fragments_passed
    frame = kept.render(world).copy()              # the same world again: the ship holds still
    assert tracker.damaged_blocks == 0
    assert not changes.changed.any()
    assert kept.pipe.stats.fragments_passed == passed   # (the main pass's damage is empty too)
    assert np.array_equal(kept.shadow_fb.depth.array_for_drawing(), before)
    assert np.array_equal(frame, plain.render(world))
