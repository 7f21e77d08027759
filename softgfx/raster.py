"""Tile rasterization: each tile, owned by one thread, walks its triangle list in submission order.

Coverage uses exact integer edge functions at pixel centres (i + 0.5, j + 0.5) in 1/256-pixel fixed
point, with the top-left fill rule folded into a per-edge bias (a pixel exactly on an edge belongs to
the triangle only if that edge is a top or a left edge), so triangles sharing an edge cover every pixel
along it exactly once. Window z is interpolated from the same integers, so a pixel's depth does not
depend on which tile or thread computed it.

Two outputs:
- `raster_visibility`: the depth test (and write) into a depth target plus, per pixel, the index of the
  screen triangle that is visible ("visibility buffer"): opaque geometry is shaded once per pixel later.
- `raster_fragments`: the ordered list of fragments that pass the depth test, tile by tile, for
  geometry that blends (every fragment is shaded and merged in submission order).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .jit import allocating, inlined, kernel, zero_fill

from .binning import bin_lists
from .blocks import BLOCK_SHIFT
from .setup import HALF_PIXEL, SUBPIXEL

DEPTH_ALWAYS, DEPTH_LESS, DEPTH_LEQUAL, DEPTH_NEVER = 0, 1, 2, 3

# The scissor (Framebuffer.scissor) marks the pixel blocks of softgfx.blocks.
NO_SCISSOR = np.ones((1, 1), np.uint8)   # the argument when nothing is scissored (never read then)


@inlined
def tile_scissored_out(scissor, scissored, x0, y0, x1, y1):
    """True when the scissor leaves no pixel of [x0, x1) x [y0, y1) to draw."""
    if not scissored:
        return False
    for by in range(y0 >> BLOCK_SHIFT, ((y1 - 1) >> BLOCK_SHIFT) + 1):
        for bx in range(x0 >> BLOCK_SHIFT, ((x1 - 1) >> BLOCK_SHIFT) + 1):
            if scissor[by, bx] != 0:
                return False
    return True


@inlined
def depth_passes(func, z, stored):
    if func == DEPTH_LESS:
        return z < stored
    if func == DEPTH_LEQUAL:
        return z <= stored
    return func == DEPTH_ALWAYS


@inlined
def edge_at(tx, ty, s, k, px, py):
    """Edge function k of triangle s at the fixed-point point (px, py) (exact integers)."""
    x1 = tx[s, (k + 1) % 3]
    y1 = ty[s, (k + 1) % 3]
    return (tx[s, (k + 2) % 3] - x1) * (py - y1) - (ty[s, (k + 2) % 3] - y1) * (px - x1)


@inlined
def window_depth(e0, e1, e2, z0, z1, z2, inv_area):
    z = (np.float64(e0) * z0 + np.float64(e1) * z1 + np.float64(e2) * z2) * inv_area
    return np.float32(min(max(z, 0.0), 1.0))


@njit(cache=True, error_model="numpy")
def _raster_tile(tile_id, offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                 depth, dox, doy, depth_func, depth_write, vis, write_vis, vis_base, emit, base, fx, fy, ftri, fz,
                 scissor, scissored):
    """Rasterize one tile (depth[y - doy, x - dox] is pixel (x, y)'s depth); returns the number of fragments that passed the depth test.

    write_vis: vis[y, x] = vis_base + the visible triangle's index. emit: the fragments go to
    fx, fy, ftri, fz from index `base` on.

    With `scissored`, only pixels whose BLOCK x BLOCK block is marked in `scissor`
    (block rows x block columns) are drawn."""
    x0t = (tile_id % tiles_x) * tile
    y0t = (tile_id // tiles_x) * tile
    x1t = min(x0t + tile, width)
    y1t = min(y0t + tile, height)
    n = 0
    for k in range(offsets[tile_id], offsets[tile_id + 1]):
        s = lists[k]
        bx0 = max(tbox[s, 0], x0t)
        by0 = max(tbox[s, 1], y0t)
        bx1 = min(tbox[s, 2], x1t)
        by1 = min(tbox[s, 3], y1t)
        if bx0 >= bx1 or by0 >= by1:
            continue
        if tile_scissored_out(scissor, scissored, bx0, by0, bx1, by1):
            continue   # (the scissor would reject each of these pixels anyway)
        px = bx0 * SUBPIXEL + HALF_PIXEL
        py = by0 * SUBPIXEL + HALF_PIXEL
        r0 = edge_at(tx, ty, s, 0, px, py)
        r1 = edge_at(tx, ty, s, 1, px, py)
        r2 = edge_at(tx, ty, s, 2, px, py)
        # Steps of each edge function for one pixel to the right (sx) and one pixel up (sy).
        sx0 = -(ty[s, 2] - ty[s, 1]) * SUBPIXEL
        sx1 = -(ty[s, 0] - ty[s, 2]) * SUBPIXEL
        sx2 = -(ty[s, 1] - ty[s, 0]) * SUBPIXEL
        sy0 = (tx[s, 2] - tx[s, 1]) * SUBPIXEL
        sy1 = (tx[s, 0] - tx[s, 2]) * SUBPIXEL
        sy2 = (tx[s, 1] - tx[s, 0]) * SUBPIXEL
        b0 = tbias[s, 0]
        b1 = tbias[s, 1]
        b2 = tbias[s, 2]
        z0 = tz[s, 0]
        z1 = tz[s, 1]
        z2 = tz[s, 2]
        inv_area = 1.0 / np.float64(tarea[s])
        for y in range(by0, by1):
            # With the biases folded in, a pixel is covered when no edge value is negative: when
            # their bitwise OR is not. A row's covered pixels are contiguous (the triangle is
            # convex): skip to the first and stop after the last.
            e0 = r0 + b0
            e1 = r1 + b1
            e2 = r2 + b2
            srow = scissor[y >> BLOCK_SHIFT] if scissored else scissor[0]
            # (pixel indices are never negative: unsigned ones spare numba's wraparound test)
            drow = depth[np.uint64(y - doy)]
            x = bx0
            while x < bx1 and (e0 | e1 | e2) < 0:
                e0 += sx0
                e1 += sx1
                e2 += sx2
                x += 1
            while x < bx1 and (e0 | e1 | e2) >= 0:
                if not scissored or srow[np.uint64(x >> BLOCK_SHIFT)] != 0:
                    z = window_depth(e0 - b0, e1 - b1, e2 - b2, z0, z1, z2, inv_area)
                    dx = np.uint64(x - dox)
                    if depth_passes(depth_func, z, drow[dx]):
                        if depth_write:
                            drow[dx] = z
                        if write_vis:
                            vis[np.uint64(y), np.uint64(x)] = vis_base + s
                        if emit:
                            fx[base + n] = x
                            fy[base + n] = y
                            ftri[base + n] = s
                            fz[base + n] = z
                        n += 1
                e0 += sx0
                e1 += sx1
                e2 += sx2
                x += 1
            r0 += sy0
            r1 += sy1
            r2 += sy2
    return n


@allocating
def heaviest_first(load):
    """The tiles t with load[t] >= 0 (a negative load: no work), most load first, ties in tile order.

    The parallel tile kernels deal them round-robin to the caller's lanes (Pipeline.lanes, numba's
    most threads: `for lane in prange(lanes): for k in range(lane, n, lanes)`): the work of a frame sits in a
    few tiles (under the damage, a handful), and numba's equal shares of the tile order gave one
    thread most of it. Tiles are independent, so the order never changes the bytes."""
    n = 0
    for t in range(load.shape[0]):
        if load[t] >= 0:
            n += 1
    ids = np.empty(n, np.int64)
    keys = np.empty(n, np.int64)
    j = 0
    for t in range(load.shape[0]):
        if load[t] >= 0:
            ids[j] = t
            keys[j] = -load[t]
            j += 1
    return ids[np.argsort(keys, kind="mergesort")]


@kernel(parallel=True)
def raster_visibility(offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                      depth, depth_func, depth_write, vis, write_vis, reset_vis, vis_base, passed, scissor,
                      scissored, threads, bx0, by0, bx1, by1):
    """Depth test every covered pixel; with write_vis, `vis` gets vis_base + the visible triangle's
    index (with reset_vis, every pixel of the box (bx0, by0, bx1, by1), which holds every
    triangle's box, is -1 first: nothing visible). `passed[t]` counts. With `scissored`, see `_raster_tile`. The tiles that hold
    pixels of the box, most triangles first (`heaviest_first`), are dealt to `threads` lanes (the
    pipeline's `lanes`, numba's most threads; any count >= 1 gives the same result)."""
    dummy_i = np.empty(0, np.int32)
    dummy_f = np.empty(0, np.float32)
    tiles = offsets.shape[0] - 1
    load = np.empty(tiles, np.int64)
    for t in range(tiles):
        passed[t] = 0
        load[t] = -1
        x0 = max((t % tiles_x) * tile, bx0)
        y0 = max((t // tiles_x) * tile, by0)
        x1 = min((t % tiles_x) * tile + tile, width, bx1)
        y1 = min((t // tiles_x) * tile + tile, height, by1)
        if x0 < x1 and y0 < y1 and not tile_scissored_out(scissor, scissored, x0, y0, x1, y1):
            load[t] = offsets[t + 1] - offsets[t]
    order = heaviest_first(load)
    m = order.shape[0]
    lanes = max(threads, 1)
    for th in prange(lanes):
        for k in range(th, m, lanes):
            t = order[k]
            x0 = max((t % tiles_x) * tile, bx0)
            y0 = max((t // tiles_x) * tile, by0)
            x1 = min((t % tiles_x) * tile + tile, width, bx1)
            y1 = min((t // tiles_x) * tile + tile, height, by1)
            if reset_vis:  # the tile's part of the box starts empty (with a scissor: of its blocks; the gather reads no others)
                if scissored:
                    for by in range(y0 >> BLOCK_SHIFT, ((y1 - 1) >> BLOCK_SHIFT) + 1):
                        for bx in range(x0 >> BLOCK_SHIFT, ((x1 - 1) >> BLOCK_SHIFT) + 1):
                            if scissor[by, bx] != 0:
                                for y in range(max(by << BLOCK_SHIFT, y0), min((by + 1) << BLOCK_SHIFT, y1)):
                                    for x in range(max(bx << BLOCK_SHIFT, x0), min((bx + 1) << BLOCK_SHIFT, x1)):
                                        vis[y, x] = -1
                else:
                    for y in range(y0, y1):
                        for x in range(x0, x1):
                            vis[y, x] = -1
            passed[t] = _raster_tile(t, offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias,
                                     tbox, depth, 0, 0, depth_func, depth_write, vis, write_vis, vis_base, False, 0,
                                     dummy_i, dummy_i, dummy_i, dummy_f, scissor, scissored)


# With fewer tiles than this holding triangles, raster_fragments and merge.blend_ordered run on the
# calling thread: a draw in one to three tiles (a sprite, the hologram's bust in the corner) gives
# each thread a tile or nothing, and waking the other thread costs more than it saves (measured on
# the benchmark flight's blended draws at 2 threads: 8-27 us -> 5-16 us each, the bust, two tiles,
# 140 -> 106 us; with four tiles both ways took the same).
PARALLEL_FROM_TILES = 4


@inlined
def busy_tiles(offsets) -> int:
    """How many tiles hold at least one entry (offsets: a tile's entries are offsets[t] .. offsets[t + 1])."""
    n = 0
    for t in range(offsets.shape[0] - 1):
        if offsets[t + 1] > offsets[t]:
            n += 1
    return n


ONE_PASS_MAX_FRAGMENTS = 1 << 22
"""raster_fragments gives each tile scratch room for as many fragments as its triangles' boxes
(clipped to the tile) hold pixels, the most it can emit, when the draw's boxes hold at most this
many pixels in all (about 11 screens of 806x453): 16 bytes a pixel of address space, 64 MB at
most, of which only the fragments that pass are written (the rest is never touched, so never
paged in). Past it, the draw is rasterized on one
thread, a tile's triangles a piece at a time (`_raster_in_pieces`). Measured on the benchmark
flight's forward draws at 806x453 against counting the fragments first and rasterizing again:
the hologram's bust (2,080 triangles in two tiles) 222 -> 123 us, a score digit 112 -> 49 us, a
fading asteroid 55 -> 29 us."""


@inlined
def _box_pixels(s, x0t, y0t, x1t, y1t, tbox):
    """Pixels of triangle s's box inside the tile [x0t, x1t) x [y0t, y1t)."""
    w = min(tbox[s, 2], x1t) - max(tbox[s, 0], x0t)
    h = min(tbox[s, 3], y1t) - max(tbox[s, 1], y0t)
    return w * h if w > 0 and h > 0 else 0


@inlined
def _tile_box_pixels(t, offsets, lists, tiles_x, tile, width, height, tbox):
    """How many pixels the boxes of tile t's triangles hold inside the tile (a pixel counted once
    per box): at least as many as the tile's fragments, whatever the depth test does."""
    x0t = (t % tiles_x) * tile
    y0t = (t // tiles_x) * tile
    n = 0
    for k in range(offsets[t], offsets[t + 1]):
        n += _box_pixels(lists[k], x0t, y0t, min(x0t + tile, width), min(y0t + tile, height), tbox)
    return n


@njit(cache=True, error_model="numpy")
def _raster_in_pieces(offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                      depth, depth_func, depth_write, scissor, scissored, most):
    """raster_fragments for a draw whose boxes hold more than its scratch limit: on one thread,
    tile by tile, each tile's triangles in consecutive pieces whose boxes hold at most `most`
    pixels (a triangle's box in a tile holds at most tile^2), each piece rasterized into the
    scratch and appended to the output (grown by doubling). The same fragments in the same order."""
    tiles = offsets.shape[0] - 1
    most = max(most, tile * tile)
    dummy_vis = np.empty((1, 1), np.int32)
    piece = np.empty(tiles + 1, np.int64)   # _raster_tile reads piece[t] .. piece[t + 1]
    sx = np.empty(most, np.int32)
    sy = np.empty(most, np.int32)
    stri = np.empty(most, np.int32)
    sz = np.empty(most, np.float32)
    cap = min(most, 1 << 16)   # (grown as the fragments come)
    fx = np.empty(cap, np.int32)
    fy = np.empty(cap, np.int32)
    ftri = np.empty(cap, np.int32)
    fz = np.empty(cap, np.float32)
    frag_offsets = np.empty(tiles + 1, np.int64)
    total = 0
    for t in range(tiles):
        frag_offsets[t] = total
        x0t = (t % tiles_x) * tile
        y0t = (t // tiles_x) * tile
        x1t = min(x0t + tile, width)
        y1t = min(y0t + tile, height)
        k = offsets[t]
        while k < offsets[t + 1]:
            room = 0
            end = k
            while end < offsets[t + 1]:
                more = _box_pixels(lists[end], x0t, y0t, x1t, y1t, tbox)
                if room + more > most:
                    break
                room += more
                end += 1
            piece[t] = k
            piece[t + 1] = end
            n = _raster_tile(t, piece, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                             depth, 0, 0, depth_func, depth_write, dummy_vis, False, 0, True, np.int64(0),
                             sx, sy, stri, sz, scissor, scissored)
            if total + n > cap:
                while total + n > cap:
                    cap *= 2
                grown_x = np.empty(cap, np.int32)
                grown_y = np.empty(cap, np.int32)
                grown_t = np.empty(cap, np.int32)
                grown_z = np.empty(cap, np.float32)
                grown_x[:total] = fx[:total]
                grown_y[:total] = fy[:total]
                grown_t[:total] = ftri[:total]
                grown_z[:total] = fz[:total]
                fx, fy, ftri, fz = grown_x, grown_y, grown_t, grown_z
            for i in range(n):
                fx[total + i] = sx[i]
                fy[total + i] = sy[i]
                ftri[total + i] = stri[i]
                fz[total + i] = sz[i]
            total += n
            k = end
    frag_offsets[tiles] = total
    return frag_offsets, fx[:total].copy(), fy[:total].copy(), ftri[:total].copy(), fz[:total].copy()


@kernel(parallel=True)
def raster_fragments(tiles_x, tiles_y, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                     depth, depth_func, depth_write, scissor, scissored, threads, one_pass_max):
    """The fragments that pass the depth test, tile by tile, in submission order within a tile:
    (frag_offsets int64[tiles + 1], fx, fy, ftri int32[F], fz f32[F]). With `scissored`, see
    `_raster_tile`.

    The draw is binned here (binning.bin_lists, the tiles_x x tiles_y tiles of `tile` pixels): a
    forward draw is most often a sprite of two triangles, and a kernel call of its own for the
    binning cost more than the binning. Each tile is rasterized once into scratch room for as many
    fragments as its triangles' boxes hold pixels (`_tile_box_pixels`), and the tiles' fragments
    are then packed in tile order. From PARALLEL_FROM_TILES tiles with triangles on, the tiles are
    dealt to `threads` lanes, heaviest first (`heaviest_first`, by box pixels); the bytes are the
    same either way. A draw whose boxes hold more than `one_pass_max` pixels (the pipeline passes
    ONE_PASS_MAX_FRAGMENTS) is rasterized by `_raster_in_pieces` instead."""
    offsets, lists = bin_lists(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height)
    tiles = offsets.shape[0] - 1
    room = np.empty(tiles + 1, np.int64)   # where each tile's scratch room starts
    room[0] = 0
    for t in range(tiles):
        room[t + 1] = room[t] + _tile_box_pixels(t, offsets, lists, tiles_x, tile, width, height, tbox)
    if room[tiles] > one_pass_max:
        return _raster_in_pieces(offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea, tbias, tbox,
                                 depth, depth_func, depth_write, scissor, scissored, one_pass_max)
    counts = np.empty(tiles, np.int64)
    dummy_vis = np.empty((1, 1), np.int32)
    sx = np.empty(room[tiles], np.int32)
    sy = np.empty(room[tiles], np.int32)
    stri = np.empty(room[tiles], np.int32)
    sz = np.empty(room[tiles], np.float32)
    if busy_tiles(offsets) >= PARALLEL_FROM_TILES:
        load = np.empty(tiles, np.int64)
        for t in range(tiles):
            counts[t] = 0
            load[t] = room[t + 1] - room[t] if room[t + 1] > room[t] else -1
        order = heaviest_first(load)
        lanes = max(threads, 1)
        for lane in prange(lanes):
            for k in range(lane, order.shape[0], lanes):
                t = order[k]
                counts[t] = _raster_tile(t, offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea,
                                         tbias, tbox, depth, 0, 0, depth_func, depth_write, dummy_vis, False,
                                         0, True, room[t], sx, sy, stri, sz, scissor, scissored)
    else:
        for t in range(tiles):
            counts[t] = 0
            if room[t + 1] > room[t]:
                counts[t] = _raster_tile(t, offsets, lists, tiles_x, tile, width, height, tx, ty, tz, tarea,
                                         tbias, tbox, depth, 0, 0, depth_func, depth_write, dummy_vis, False,
                                         0, True, room[t], sx, sy, stri, sz, scissor, scissored)
    frag_offsets = np.empty(tiles + 1, np.int64)
    frag_offsets[0] = 0
    for t in range(tiles):
        frag_offsets[t + 1] = frag_offsets[t] + counts[t]
    total = frag_offsets[tiles]
    fx = np.empty(total, np.int32)
    fy = np.empty(total, np.int32)
    ftri = np.empty(total, np.int32)
    fz = np.empty(total, np.float32)
    for t in range(tiles):   # (packed in tile order: a copy of what passed, small next to the raster)
        a = room[t]
        o = frag_offsets[t]
        for i in range(counts[t]):
            fx[o + i] = sx[a + i]
            fy[o + i] = sy[a + i]
            ftri[o + i] = stri[a + i]
            fz[o + i] = sz[a + i]
    return frag_offsets, fx, fy, ftri, fz


@inlined
def _gather_span(vis, y, x0, x1, vis_draw, row_counts, cursor, fx, fy, ftri, count_only):
    vrow = vis[np.uint64(y)]   # (unsigned indices, as in _raster_tile)
    for x in range(x0, x1):
        s = vrow[np.uint64(x)]
        if s < 0:
            continue
        d = np.uint64(vis_draw[np.uint64(s)])
        if count_only:
            row_counts[d] += 1
        else:
            i = cursor[d]
            fx[np.uint64(i)] = x
            fy[np.uint64(i)] = y
            ftri[np.uint64(i)] = s
            cursor[d] = i + 1


@inlined
def _gather_row(vis, y, x0, x1, vis_draw, row_counts, cursor, fx, fy, ftri, count_only, scissor, scissored):
    """The row's pixels x0 .. x1 - 1, left to right; with `scissored`, only the runs of
    scissored-in blocks. `row_counts`: the row's counts by draw."""
    if not scissored:
        _gather_span(vis, y, x0, x1, vis_draw, row_counts, cursor, fx, fy, ftri, count_only)
        return
    srow = scissor[y >> BLOCK_SHIFT]
    n = ((x1 - 1) >> BLOCK_SHIFT) + 1 if x1 > x0 else 0
    b = x0 >> BLOCK_SHIFT
    while b < n:
        if srow[b] == 0:
            b += 1
            continue
        first = b
        while b < n and srow[b] != 0:
            b += 1
        _gather_span(vis, y, max(first << BLOCK_SHIFT, x0), min(b << BLOCK_SHIFT, x1), vis_draw, row_counts,
                     cursor, fx, fy, ftri, count_only)


@kernel(parallel=True)
def gather_visible(vis, vis_draw, n_draws, scissor, scissored, stride, bx0, by0, bx1, by1):
    """Group the visible pixels of the box (bx0, by0, bx1, by1) (end-exclusive, inside vis) by draw:
    fragments of draw d, rows bottom to top, x left to right.

    `vis_draw[s]` is the draw that screen triangle s belongs to. Returns (draw_starts int64[D + 1],
    fx, fy, ftri int32[F]): draw d's fragments are [draw_starts[d], draw_starts[d + 1]). With
    `scissored`, only the pixels of the scissor's blocks are read (raster_visibility set no others).
    The box's rows are visited in `stride` order (softgfx.work_order.spread_stride of their count):
    the scissored-in rows cluster.
    """
    by0, by1 = max(by0, 0), min(by1, vis.shape[0])   # (a box reaching outside reads nothing there)
    x0, x1 = max(bx0, 0), min(bx1, vis.shape[1])
    h = max(by1 - by0, 0)
    x1 = max(x1, x0)
    row_counts = np.empty((h, n_draws), np.int64)
    zero_fill(row_counts.reshape(-1))
    dummy = np.empty(0, np.int32)
    no_cursor = np.empty(0, np.int64)
    for i in prange(h):
        r = (np.int64(i) * stride) % h
        _gather_row(vis, by0 + r, x0, x1, vis_draw, row_counts[r], no_cursor, dummy, dummy, dummy, True,
                    scissor, scissored)
    # Offsets by draw, then by row: serial, so the layout does not depend on the threads.
    row_offsets = np.empty((h, n_draws), np.int64)
    draw_starts = np.empty(n_draws + 1, np.int64)
    total = 0
    for d in range(n_draws):
        draw_starts[d] = total
        for r in range(h):
            row_offsets[r, d] = total
            total += row_counts[r, d]
    draw_starts[n_draws] = total
    fx = np.empty(total, np.int32)
    fy = np.empty(total, np.int32)
    ftri = np.empty(total, np.int32)
    for i in prange(h):
        r = (np.int64(i) * stride) % h
        # the row's own offsets serve as its cursors (each row is one step's)
        _gather_row(vis, by0 + r, x0, x1, vis_draw, row_counts[r], row_offsets[r], fx, fy, ftri, False,
                    scissor, scissored)
    return draw_starts, fx, fy, ftri
