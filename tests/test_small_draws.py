"""Small draws run interpolation on one thread (softgfx.interpolate.SERIAL_BELOW), large ones in
parallel, and setup batches draws together: the results must not depend on either. Here the same
triangles go through each path (alone and in pieces, in a batch and alone) and the results are
compared."""
from __future__ import annotations

import numpy as np
import pytest

from raster_helpers import passthrough_mesh, render
from softgfx import interpolate, setup
from softgfx.blocks import BLOCK, BLOCK_SHIFT
from softgfx.pipeline import DrawState
from softgfx.targets import Framebuffer

W, H = 120, 90


def triangle_soup(n, seed):
    """n triangles with perspective (w in 0.5 .. 3), some crossing the near plane and the sides."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.2, 1.2, (n, 1, 4))
    clip = (centres + rng.normal(0.0, 0.08, (n, 3, 4))).reshape(-1, 4)
    w = rng.uniform(0.5, 3.0, (n * 3, 1))
    clip[:, 3] = 1.0
    clip[:, 2] = rng.uniform(-1.3, 1.0, n * 3)
    return (clip * w).astype(np.float32), np.arange(n * 3, dtype=np.int32).reshape(n, 3)


PIECE = 1024   # triangles in a piece: a small draw


def test_setup_is_the_same_in_pieces():
    n = 6 * PIECE
    clip, indices = triangle_soup(n, 1)
    whole, status, _ = setup.setup_triangles(clip, indices, W, H, setup.CULL_BACK)
    piece = PIECE
    parts, statuses = [], []
    for lo in range(0, n, piece):
        # the piece's own vertices, so that the vertex pass is split too
        tris, st, _ = setup.setup_triangles(clip[3 * lo:3 * (lo + piece)], indices[lo:lo + piece] - 3 * lo,
                                            W, H, setup.CULL_BACK)
        tris.source += lo
        parts.append(tris)
        statuses.append(st)
    pieces = setup.ScreenTris.concatenate(parts)
    assert whole.count == pieces.count > 2 * PIECE
    assert np.array_equal(status, np.concatenate(statuses))
    assert (status == setup.ST_CLIPPED).any() and (status == setup.ST_CULLED).any()
    for name in setup.ScreenTris.FIELDS:
        assert np.array_equal(getattr(whole, name), getattr(pieces, name)), name


def grid(x0, x1, y0, y1, cells=12):
    """A perspective grid of quads over window x0..x1, y0..y1 (two triangles a cell)."""
    xs = np.linspace(x0, x1, cells + 1)
    ys = np.linspace(y0, y1, cells + 1)
    gx, gy = np.meshgrid(xs, ys)
    w = 1.0 + 0.5 * (gx - gx.min()) + 0.25 * (gy - gy.min())
    clip = np.stack([gx * w, gy * w, 0.3 * w, w], -1).reshape(-1, 4)
    colors = np.stack([gx, gy, gx * gy, np.ones_like(gx)], -1).reshape(-1, 4).astype(np.float32)
    k = np.arange(cells)
    a = (k[None, :] + (cells + 1) * k[:, None]).reshape(-1)
    quads = np.stack([a, a + 1, a + cells + 2, a, a + cells + 2, a + cells + 1], -1).reshape(-1, 3)
    return clip, quads, colors


def test_interpolation_is_the_same_on_one_thread_and_in_parallel():
    w, h = 60, 40
    state = DrawState()
    clip, idx, col = grid(-1.0, 1.0, -1.0, 1.0)
    one = Framebuffer.create(w, h, colors=1)
    one.clear((0, 0, 0, 0))
    render(one, [(passthrough_mesh(clip, idx, col), state)])
    assert w * h > interpolate.SERIAL_BELOW            # the whole screen: the parallel path
    quarters = Framebuffer.create(w, h, colors=1)
    quarters.clear((0, 0, 0, 0))
    meshes = []
    for x0, y0 in ((-1.0, -1.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 0.0)):
        c, i, k = grid(-1.0, 1.0, -1.0, 1.0)
        xy = c[:, :2] / c[:, 3:]
        keep = np.all((xy[i][:, :, 0] >= x0) & (xy[i][:, :, 0] <= x0 + 1.0)
                      & (xy[i][:, :, 1] >= y0) & (xy[i][:, :, 1] <= y0 + 1.0), axis=1)
        meshes.append((passthrough_mesh(c, i[keep], k), state))
    render(quarters, meshes)                            # about w * h / 4 fragments each: one thread
    assert w * h / 4 < interpolate.SERIAL_BELOW
    assert np.array_equal(one.colors[0].data, quarters.colors[0].data)
    assert (one.colors[0].data[:, :, 3] > 0).all()


@pytest.mark.parametrize("depth_write", [True, False])
def test_blended_draws_are_the_same_on_one_thread_and_in_parallel(depth_write):
    """raster_fragments and blend_ordered run on the calling thread when fewer than
    raster.PARALLEL_FROM_TILES tiles hold triangles: the same blended, depth-tested grids drawn
    in two tiles (64-pixel tiles) and in 24 (16-pixel tiles) give the same colours and depth."""
    from softgfx import raster
    w, h = 96, 64
    state = DrawState(depth_test="lequal", depth_write=depth_write, blend="alpha", cull="none")
    layers = []
    for k in range(3):   # three overlapping grids at different depths, alpha 0.5
        c, i, col = grid(-1.0 + 0.25 * k, 0.8, -0.9 + 0.2 * k, 1.0, cells=10)
        c = c.copy()
        c[:, 2] = (0.6 - 0.4 * k) * c[:, 3] * (1.0 if k != 1 else -1.0)
        col = col.copy()
        col[:, 3] = 0.5
        layers.append((passthrough_mesh(c, i, col), state))
    images = {}
    for tile in (64, 16):
        fb = Framebuffer.create(w, h, colors=1)
        fb.clear((0.1, 0.2, 0.3, 1.0), depth=1.0)
        pipe = render(fb, layers, tile=tile)
        tiles_x = -(-w // tile)
        assert (-(-h // tile) * tiles_x < raster.PARALLEL_FROM_TILES) == (tile == 64)
        images[tile] = (fb.colors[0].data.copy(), fb.depth.data.copy())
        assert pipe.stats.fragments_passed > w * h   # the grids overlap
    assert np.array_equal(images[64][0], images[16][0])
    assert np.array_equal(images[64][1], images[16][1])
    assert (images[64][1] < 1.0).any() == depth_write


def test_opaque_draws_are_the_same_on_one_thread_and_in_parallel():
    """Overlapping opaque grids drawn in two tiles (fewer than raster.PARALLEL_FROM_TILES) and in
    24 give the same colours and depth."""
    w, h = 96, 64
    layers = []
    for k in range(3):
        c, i, col = grid(-1.0 + 0.25 * k, 0.8, -0.9 + 0.2 * k, 1.0, cells=10)
        c = c.copy()
        c[:, 2] = (0.6 - 0.4 * k) * c[:, 3] * (1.0 if k != 1 else -1.0)
        layers.append((passthrough_mesh(c, i, col), DrawState()))
    images = []
    for tile in (64, 16):
        fb = Framebuffer.create(w, h, colors=1)
        fb.clear((0.1, 0.2, 0.3, 1.0), depth=1.0)
        render(fb, layers, tile=tile)
        images.append((fb.colors[0].data.copy(), fb.depth.data.copy()))
    assert np.array_equal(images[0][0], images[1][0]) and np.array_equal(images[0][1], images[1][1])
    assert (images[0][1] < 1.0).mean() > 0.5


def test_heaviest_first_orders_the_busy_tiles():
    from softgfx.raster import heaviest_first
    load = np.array([3, -1, 0, 7, 3, -5, 7, 1], np.int64)
    assert heaviest_first(load).tolist() == [3, 6, 0, 4, 7, 2]   # ties in tile order; < 0 left out
    assert heaviest_first(np.full(4, -1, np.int64)).shape == (0,)
    assert heaviest_first(np.empty(0, np.int64)).shape == (0,)


@pytest.mark.parametrize("scissored", [False, True])
@pytest.mark.parametrize("state", [DrawState(), DrawState(blend="alpha", depth_write=True, cull="none")],
                         ids=["opaque", "blended"])
def test_draws_are_the_same_dealt_to_any_number_of_lanes(scissored, state):
    """The parallel tile kernels (raster_visibility; raster_fragments and blend_ordered) deal their
    busy tiles, heaviest first, round-robin to the pipeline's lanes (Pipeline.lanes): with
    1, 2, 3, 7 or 64 lanes (more than tiles) the same overlapping grids (in 24 tiles of 16 pixels,
    some busier than others; half the blocks scissored) give the same colours and depth."""
    w, h = 96, 64
    layers = []
    for k in range(3):
        c, i, col = grid(-1.0 + 0.25 * k, 0.8 - 0.5 * k, -0.9 + 0.2 * k, 1.0, cells=6 + 6 * k)
        c = c.copy()
        c[:, 2] = (0.6 - 0.4 * k) * c[:, 3] * (1.0 if k != 1 else -1.0)
        col = col.copy()
        col[:, 3] = 0.6
        layers.append((passthrough_mesh(c, i, col), state))
    images = []
    for lanes in (1, 2, 3, 7, 64):
        fb = Framebuffer.create(w, h, colors=1)
        if scissored:
            fb.scissor = (np.add.outer(np.arange(fb.block_rows), np.arange(fb.block_cols)) % 2).astype(np.uint8)
        fb.clear((0.1, 0.2, 0.3, 1.0), depth=1.0)
        render(fb, layers, tile=16, lanes=lanes)
        images.append((fb.colors[0].data.copy(), fb.depth.data.copy()))
    for colour, depth in images[1:]:
        assert np.array_equal(colour, images[0][0]) and np.array_equal(depth, images[0][1])
    assert (images[0][1] < 1.0).mean() > 0.3


@pytest.mark.parametrize("box", [(0, 0, 64, 64), (5, 7, 40, 50)])
@pytest.mark.parametrize("scissored", [False, True])
def test_gather_matches_a_reference(box, scissored):
    """gather_visible groups the visible pixels of its box by draw, rows bottom to top, x left to
    right (in parallel over rows, each row's fragments stored at its own offsets)."""
    from softgfx import raster
    rng = np.random.default_rng(sum(box) + scissored)
    vis = rng.integers(-1, 40, size=(64, 64)).astype(np.int32)
    vis_draw = np.sort(rng.integers(0, 3, size=40)).astype(np.int32)
    scissor = (rng.random((8, 8)) < 0.6).astype(np.uint8) if scissored else raster.NO_SCISSOR
    x0, y0, x1, y1 = box
    starts, fx, fy, ftri = raster.gather_visible(vis, vis_draw, 3, scissor, scissored, 5, *box)
    want = []
    for d in range(3):
        for y in range(y0, y1):
            for x in range(x0, x1):
                s = vis[y, x]
                if s >= 0 and vis_draw[s] == d and (not scissored or scissor[y >> BLOCK_SHIFT, x >> BLOCK_SHIFT]):
                    want.append((x, y, s))
    assert list(zip(fx.tolist(), fy.tolist(), ftri.tolist())) == want
    counts = [sum(1 for _, _, s in want if vis_draw[s] == d) for d in range(3)]
    assert starts.tolist() == [0, counts[0], counts[0] + counts[1], sum(counts)]


@pytest.mark.parametrize("sizes", [(5, 0, 300, 7), (setup.CHUNK * 3 + 1, 0, 4 * PIECE, setup.CHUNK - 1, 1)])
def test_a_batch_sets_each_draw_up_as_if_it_were_alone(sizes):
    """Draws set up together (softgfx.setup.setup_batch, as Pipeline.prepare batches them) get the
    triangles each would get alone, whatever the draws' sizes (empty ones, chunk boundaries inside a
    draw, a small batch and a large one) and cull modes."""
    rng = np.random.default_rng(len(sizes))
    clips, indices, culls, alone = [], [], [], []
    for k, n in enumerate(sizes):
        clip, idx = triangle_soup(n, 10 + k)
        extra = rng.integers(0, 3 * n, size=(n // 4, 3)).astype(np.int32) if n else np.zeros((0, 3), np.int32)
        idx = np.concatenate([idx, extra])              # triangles that share vertices too
        cull = (setup.CULL_BACK, setup.CULL_NONE, setup.CULL_FRONT)[k % 3]
        clips.append(clip)
        indices.append(idx)
        culls.append(cull)
        alone.append(setup.setup_triangles(clip, idx, W, H, cull))
    first = np.cumsum([0] + [i.shape[0] for i in indices]).astype(np.int64)
    vfirst = np.cumsum([0] + [c.shape[0] for c in clips]).astype(np.int64)
    tris, status, out_first, hist, boxes = setup.setup_batch(
        np.concatenate(clips), np.concatenate(indices), first, vfirst, np.array(culls, np.int64), W, H)
    assert np.array_equal(hist, sum(a[2] for a in alone))
    assert np.array_equal(status, np.concatenate([a[1] for a in alone]))
    for k, (one, _, _) in enumerate(alone):
        a, b = int(out_first[k]), int(out_first[k + 1])
        assert b - a == one.count
        part = tris.view(a, b)
        for name in setup.ScreenTris.FIELDS:
            assert np.array_equal(getattr(part, name), getattr(one, name)), (k, name)
        want = (0, 0, 0, 0) if one.count == 0 else (one.box[:, 0].min(), one.box[:, 1].min(),
                                                    one.box[:, 2].max(), one.box[:, 3].max())
        assert tuple(boxes[k]) == tuple(want), k
    joined = setup.ScreenTris.concatenate([tris.view(int(out_first[k]), int(out_first[k + 1]))
                                           for k in range(len(sizes))])
    assert joined.base is tris and joined.count == tris.count      # consecutive views: no copy


def test_prepared_draws_set_up_together_draw_as_if_drawn_one_by_one():
    """Pipeline.prepare leaves setup to one call for every draw prepared since (softgfx.pipeline
    _SetupBatch): draws prepared together, around a vertex kernel that fails (its rows are given
    back), past the growth of the batch's clip array, draw what drawing them one by one draws."""
    from softgfx.pipeline import Pipeline, Program
    from softgfx.programs.basic import PASSTHROUGH

    def failing_vertex(attributes, uniforms, clip_out, varyings_out):
        raise RuntimeError("vertex kernel failed")

    failing = Program("failing", failing_vertex, PASSTHROUGH.fragment, varyings=PASSTHROUGH.varyings,
                      attributes=PASSTHROUGH.attributes)
    w, h = 60, 40
    state = DrawState(depth_test="always", depth_write=False, blend="add", cull="none")
    meshes = []
    for k in range(3):
        c, i, col = grid(-1.0 + 0.3 * k, 0.6 + 0.3 * k, -1.0, 1.0, cells=40)   # 1,681 vertices each
        meshes.append(passthrough_mesh(c, i, 0.25 * col))
    one = Framebuffer.create(w, h, colors=1)
    one.clear((0, 0, 0, 0))
    render(one, [(m, state) for m in meshes])
    together = Framebuffer.create(w, h, colors=1)
    together.clear((0, 0, 0, 0))
    pipe = Pipeline(tile_size=16)
    prepared = [pipe.prepare(together, PASSTHROUGH, meshes[0], state=state)]
    with pytest.raises(RuntimeError, match="vertex kernel failed"):
        pipe.prepare(together, failing, meshes[1], state=state)
    prepared += [pipe.prepare(together, PASSTHROUGH, m, state=state) for m in meshes[1:]]
    assert sum(m.attributes.shape[0] for m in meshes) > 4096       # the clip array grew
    assert prepared[0]._batch is prepared[2]._batch is not None    # nothing set up yet
    for d in prepared:
        pipe.submit(together, d)
    pipe.finish(together)
    assert np.array_equal(one.colors[0].data, together.colors[0].data)
    assert (one.colors[0].data[:, :, 3] > 0).mean() > 0.5


@pytest.mark.parametrize("first, vfirst", [([0, 5], [0, 9]), ([0, 4, 3], [0, 3, 9]), ([1, 4], [0, 9]),
                                           ([0, 4], [0, 8]), ([0], [0])])
def test_setup_batch_refuses_a_layout_that_does_not_fit_its_arrays(first, vfirst):
    clip, indices = triangle_soup(4, 3)                       # 4 triangles, 12 vertices
    clip, indices = clip[:9], indices[:4] % 9
    culls = np.zeros(max(len(first) - 1, 0), np.int64)
    with pytest.raises(ValueError, match="setup_batch"):
        setup.setup_batch(clip, indices, np.array(first, np.int64), np.array(vfirst, np.int64), culls, W, H)


def test_setup_compiles_one_flavour_of_indices():
    # Meshes' indices are read-only and joined ones are not: setup_batch hands the kernel a
    # read-only view of either, so that numba compiles it (half a minute) once, not twice.
    clip = np.array([[-0.5, -0.5, 0.0, 1.0], [0.5, -0.5, 0.0, 1.0], [0.0, 0.5, 0.0, 1.0]], np.float32)
    writable = np.array([[0, 1, 2]], np.int32)
    read_only = writable.copy()
    read_only.flags.writeable = False
    a = setup.setup_triangles(clip, writable, 16, 16, setup.CULL_BACK)
    b = setup.setup_triangles(clip, read_only, 16, 16, setup.CULL_BACK)
    assert a[0].count == b[0].count == 1 and np.array_equal(a[0].x, b[0].x)
    assert writable.flags.writeable   # (the caller's array is left as it was)
    flavours = {sig[1].mutable for sig in setup._setup.signatures}
    assert flavours == {False}


def test_gather_clamps_a_box_reaching_outside_the_buffer():
    from softgfx import raster
    vis = np.full((6, 5), -1, np.int32)
    vis[2, 3] = 0
    vis_draw = np.zeros(1, np.int32)
    inside = raster.gather_visible(vis, vis_draw, 1, raster.NO_SCISSOR, False, 1, 0, 0, 5, 6)
    outside = raster.gather_visible(vis, vis_draw, 1, raster.NO_SCISSOR, False, 1, -40, -3, 90, 70)
    for a, b in zip(inside, outside):
        assert np.array_equal(a, b)
    assert inside[1].tolist() == [3] and inside[2].tolist() == [2]


def test_screen_tris_views_slice_their_base_when_read():
    """A view of a batch's screen triangles (ScreenTris.view) slices each array from its base on
    first read: the same values and memory as slicing at once, views of views address the base,
    consecutive views join back into a view, and an unknown attribute is still an AttributeError."""
    from softgfx.setup import ScreenTris
    base = ScreenTris(60)
    for k, name in enumerate(ScreenTris.FIELDS):
        a = getattr(base, name)
        a[...] = (np.arange(a.size).reshape(a.shape) + k) % 2 if a.dtype == np.bool_ else np.arange(a.size).reshape(a.shape) + k
    inner = base.view(10, 40).view(5, 12)
    assert inner.base is base and (inner.start, inner.count) == (15, 7)
    for name in ScreenTris.FIELDS:
        got = getattr(inner, name)
        assert np.array_equal(got, getattr(base, name)[15:22]) and np.shares_memory(got, getattr(base, name))
        assert getattr(inner, name) is got   # sliced once
    joined = ScreenTris.concatenate([base.view(0, 25), base.view(25, 60)])
    assert joined.base is base and joined.count == 60 and np.array_equal(joined.box, base.box)
    with pytest.raises(AttributeError):
        inner.no_such_field


@pytest.mark.parametrize("depth_write", [True, False])
@pytest.mark.parametrize("scissored", [False, True])
def test_forward_raster_in_one_pass_matches_the_raster_in_pieces(depth_write, scissored):
    """raster_fragments rasterizes each tile once into room for its triangles' box pixels, or
    (past `one_pass_max`; 0 here) on one thread, a tile's triangles a piece of at most tile^2 box
    pixels at a time into an output that grows: the fragments, their order and the depth left
    behind are the same both ways, on one thread (64-pixel tiles: two busy tiles) and dealt to
    1-3 lanes (16-pixel tiles), and every fragment lies in its triangle's box."""
    from softgfx import raster
    w, h = 120, 90
    clip, indices = triangle_soup(600, 7)
    tris, _, _ = setup.setup_triangles(clip, indices, w, h, setup.CULL_NONE)
    rng = np.random.default_rng(3)
    start_depth = rng.uniform(0.2, 1.0, (h, w)).astype(np.float32)
    scissor = (rng.random((-(-h // BLOCK), -(-w // BLOCK))) < 0.6).astype(np.uint8) \
        if scissored else raster.NO_SCISSOR
    results = []
    for tile, lanes in ((64, 1), (16, 1), (16, 2), (16, 3)):
        for limit in (raster.ONE_PASS_MAX_FRAGMENTS, 0):
            depth = start_depth.copy()
            out = raster.raster_fragments(-(-w // tile), -(-h // tile), tile, w, h, tris.x, tris.y, tris.z,
                                          tris.area, tris.bias, tris.box, depth, raster.DEPTH_LESS, depth_write,
                                          scissor, scissored, lanes, limit)
            results.append((tile, [np.asarray(a).copy() for a in out], depth))
    for tile, (offsets, fx, fy, ftri, fz), depth in results:
        ref_tile, ref, ref_depth = next(r for r in results if r[0] == tile)
        for a, b in zip((offsets, fx, fy, ftri, fz), ref):
            assert np.array_equal(a, b)
        assert np.array_equal(depth, ref_depth)
        box = tris.box[ftri]
        assert ((fx >= box[:, 0]) & (fx < box[:, 2]) & (fy >= box[:, 1]) & (fy < box[:, 3])).all()
    # Tile by tile the fragments differ in order only; as a set per pixel they are the same.
    keyed = []
    for _, (_, fx, fy, ftri, fz), _ in results:
        order = np.lexsort((ftri, fx, fy))
        keyed.append(np.stack([fx[order], fy[order], ftri[order], fz[order].view(np.int32)]))
    assert all(np.array_equal(k, keyed[0]) for k in keyed)
    assert results[0][1][1].shape[0] > 1000
    assert np.array_equal(results[0][2], results[-1][2])
    assert (results[0][2] != start_depth).any() == depth_write
