"""The final composite of a frame to 8-bit RGB, optionally fused with FXAA.

``composite_to_rgb8`` computes, per pixel,

    out = to8(color + bloom_sample + vignette_rgb * vignette_a * flash_alpha)

in float32, in exactly that order (``((c + b) + (v * a) * f)``), with
``to8(v) = uint8(floor(clamp(v, 0, 1) * 255 + 0.5))`` (NaN counts as 0).  There is no tone
mapping and no gamma, as in the original program.  The output is in image order: row 0
of ``out`` is the top of the screen, that is row H-1 of the GL-ordered colour target.

``bloom`` may have any resolution (a 1/2 or 1/4 bloom chain): it is then sampled with a
GL linear fetch (``softgfx.post.resample.bilinear_coord``), bit-identical to first
resampling it with ``upsample_bilinear``.  ``bloom`` and ``vignette`` may be None.

``fxaa_composite`` runs FXAA (quality or console) and the composite in one pass over the
rows, through a one-row scratch buffer instead of a full-size intermediate image; it
shares the per-row FXAA and composite code with the unfused functions, so it is
bit-identical to ``fxaa_quality``/``fxaa_console`` into an image followed by
``composite_to_rgb8``.

``to_rgb8`` is the plain conversion (no bloom, no vignette).
"""

import numpy as np
from numba import njit, prange

from ..blocks import BLOCK_SHIFT
from ..jit import inlined, kernel
from .fxaa import (EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, QUALITY_STEPS, SUBPIX, _luma_kernel,
                   check_quality_params, fxaa_console_row, fxaa_quality_row, luma_buffer,
                   spread_stride)
from .fxaa_history import NO_BLOOM, FxaaHistory, apply_plan_span, plan_row
from .resample import (bilinear_coord, column_table, require_distinct, require_same_size,
                       scale_factor, validate_image)

F0 = np.float32(0.0)
F_HALF = np.float32(0.5)
F1 = np.float32(1.0)
F255 = np.float32(255.0)


BLOOM_NONE = 0      # no bloom term
BLOOM_SAME = 1      # bloom at the colour's resolution: read directly
BLOOM_SCALED = 2    # bloom at another resolution: GL linear fetch


@inlined
def to8(v):
    """float32 -> uint8: floor(clamp(v, 0, 1) * 255 + 0.5); NaN -> 0."""
    v = min(F1, max(F0, v))
    return np.uint8(np.floor(v * F255 + F_HALF))


@njit(cache=True, error_model="numpy")
def widen_bloom_row(bloom, r, cols, wide_row):
    """Interpolate bloom row ``r`` across to the output's columns: the first (horizontal)
    step of the linear fetch, ``a * (1 - fx) + b * fx`` as in ``lerp2``, all 4 channels."""
    cx0, cx1, cfx = cols
    row = bloom[r]
    for x in range(cx0.shape[0]):
        x0 = cx0[x]
        x1 = cx1[x]
        fx = cfx[x]
        gx = F1 - fx
        for ch in range(4):
            wide_row[4 * x + ch] = row[x0, ch] * gx + row[x1, ch] * fx


@njit(cache=True, error_model="numpy")
def composite_row(crow, y, bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash, orow):
    """Composite one row: ``crow`` (W, 4) float32 colour of GL row ``y`` -> ``orow`` (W, 3)
    uint8.  ``wide`` holds the rows of a scaled bloom interpolated to W columns."""
    composite_span(crow, y, 0, crow.shape[0], bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash, orow)


@njit(cache=True, error_model="numpy")
def composite_span(crow, y, x0, x1, bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash, orow):
    """``composite_row`` for the columns [x0, x1) of the row only.

    Works on the span as flat float32 runs (contiguous loops that vectorise); alpha lanes
    are carried along and dropped when packing to RGB.  ``to8`` is computed as
    ``int32(clamp(v) * 255 + 0.5)``: the argument is >= 0.5, so truncation is the floor.
    """
    w = crow.shape[0]
    x0 = np.int64(x0)
    x1 = np.int64(x1)
    lo, hi = 4 * x0, 4 * x1
    n = hi - lo
    y = np.int64(y)
    c = crow.reshape(4 * w)[lo:hi]
    acc = np.empty(n, dtype=np.float32)
    if bloom_mode == BLOOM_SCALED:
        # rows of the bloom already interpolated across (``widen_bloom_row``): what is
        # left of the linear fetch is the blend between the two rows, lerp2's last step
        by0, by1, fy = bilinear_coord(y, bloom_sy, bloom.shape[0])
        h0 = wide[by0][lo:hi]
        h1 = wide[by1][lo:hi]
        gy = F1 - fy
        for i in range(n):
            acc[i] = c[i] + (h0[i] * gy + h1[i] * fy)
    elif bloom_mode == BLOOM_SAME:
        b = bloom[y].reshape(4 * w)[lo:hi]
        for i in range(n):
            acc[i] = c[i] + b[i]
    else:
        for i in range(n):
            acc[i] = c[i]
    if has_vig:
        v = vig[y].reshape(4 * w)[lo:hi]
        for x in range(x1 - x0):
            va = v[4 * x + 3]
            for ch in range(3):
                acc[4 * x + ch] = acc[4 * x + ch] + (v[4 * x + ch] * va) * flash
    q = np.empty(n, dtype=np.uint8)
    for i in range(n):
        q[i] = np.uint8(np.int32(min(F1, max(F0, acc[i])) * F255 + F_HALF))
    o = orow.reshape(3 * w)[3 * x0:3 * x1]
    for x in range(x1 - x0):
        o[3 * x] = q[4 * x]
        o[3 * x + 1] = q[4 * x + 1]
        o[3 * x + 2] = q[4 * x + 2]


@kernel(parallel=True)
def _widen_bloom_kernel(bloom, bloom_sx, w, wide):
    """Fill ``wide`` (bloom rows, W * 4): the bloom interpolated across to W columns.
    Each bloom row is widened once, then shared by the output rows that sample it."""
    cols = column_table(w, bloom_sx, bloom.shape[1])
    for r in prange(bloom.shape[0]):
        widen_bloom_row(bloom, r, cols, wide[r])


@kernel(parallel=True)
def _composite_kernel(color, bloom, bloom_mode, wide, bloom_sy, vig, has_vig, flash, out):
    h = color.shape[0]
    for y in prange(h):
        composite_row(color[y], y, bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash,
                      out[h - 1 - y])


@kernel(parallel=True)
def _fxaa_composite_kernel(color, luma, bloom, bloom_mode, wide, bloom_sy, vig, has_vig,
                           flash, out, quality, edge_threshold, edge_threshold_min, subpix,
                           steps, stride):
    h, w = color.shape[0], color.shape[1]
    for i in prange(h):
        y = (np.int64(i) * stride) % h
        row = np.empty((w, 4), dtype=np.float32)
        flags = np.empty(w, dtype=np.uint8)
        if quality:
            fxaa_quality_row(color, luma, y, row, flags, edge_threshold, edge_threshold_min,
                             subpix, steps)
        else:
            fxaa_console_row(color, luma, y, row, flags)
        composite_row(row, y, bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash,
                      out[h - 1 - y])


@kernel(parallel=True)
def _fxaa_history_composite_kernel(color, luma, codes, offsets, far_x, far_y, replan, redo, bloom,
                                   bloom_mode, wide, bloom_sy, vig, has_vig, flash, out,
                                   edge_threshold, edge_threshold_min, subpix, steps, stride):
    """``_fxaa_composite_kernel`` (quality) through an ``FxaaHistory``: rows plan again the
    blocks marked in ``replan``, then apply the plans and composite the blocks marked in
    ``redo`` (the others keep what ``out`` holds; each row writes only its own plans and reads
    only the luma).  Rows are visited in ``spread_stride`` order, as in the kernel without history:
    the rows to redo cluster where things moved, and in image order one thread got most of them
    (measured at 806x453: 1.46x from 2 threads in order, 1.9x spread)."""
    h, w = color.shape[0], color.shape[1]
    n_cols = redo.shape[1]
    for i in prange(h):
        y = (np.int64(i) * stride) % h
        br = y >> BLOCK_SHIFT
        any_block = False
        for bc in range(n_cols):
            any_block |= redo[br, bc] != 0
        if not any_block:
            continue
        row = np.empty((w, 4), dtype=np.float32)
        flags = np.empty(w, dtype=np.uint8)
        plan_row(luma, y, codes[y], offsets[y], far_x[y], far_y[y], replan[br], flags,
                 edge_threshold, edge_threshold_min, subpix, steps)
        bc = 0
        while bc < n_cols:
            if redo[br, bc] == 0:
                bc += 1
                continue
            first = bc
            while bc < n_cols and redo[br, bc] != 0:
                bc += 1
            x0 = first << BLOCK_SHIFT
            x1 = min(bc << BLOCK_SHIFT, w)
            apply_plan_span(color, y, codes[y], offsets[y], row, x0, x1)
            composite_span(row, y, x0, x1, bloom, bloom_mode, bloom_sy, wide, vig, has_vig, flash,
                           out[h - 1 - y])


# --------------------------------------------------------------------------------------
# argument handling
# --------------------------------------------------------------------------------------

def _dummy_image():
    return np.zeros((1, 1, 4), dtype=np.float32)


_DUMMY_WIDE = np.zeros((1, 4), dtype=np.float32)


def _bloom_args(bloom, h, w):
    """-> (bloom array, mode, widened rows, sy) for the kernels."""
    if bloom is None or (isinstance(bloom, np.ndarray) and bloom.size == 0):
        return _dummy_image(), BLOOM_NONE, _DUMMY_WIDE, np.float32(1.0)
    bh, bw = validate_image("bloom", bloom)
    if (bh, bw) == (h, w):
        return bloom, BLOOM_SAME, _DUMMY_WIDE, np.float32(1.0)
    wide = np.empty((bh, 4 * w), dtype=np.float32)
    _widen_bloom_kernel(bloom, scale_factor(bw, w), w, wide)
    return bloom, BLOOM_SCALED, wide, scale_factor(bh, h)


def _vignette_args(vignette, color, flash):
    """-> (array, has_vig).  With ``flash == 0`` the vignette term is zero and not read."""
    if vignette is None:
        return _dummy_image(), False
    validate_image("vignette", vignette)
    require_same_size("color", color, "vignette", vignette)
    return vignette, bool(flash != 0)


def _flash_arg(flash_alpha):
    if isinstance(flash_alpha, bool) or not isinstance(
            flash_alpha, (int, float, np.integer, np.floating)):
        raise TypeError(f"flash_alpha must be a number, got {type(flash_alpha).__name__}")
    if not np.isfinite(flash_alpha):
        raise ValueError(f"flash_alpha must be finite, got {flash_alpha}")
    return np.float32(flash_alpha)


def _out_arg(out, color):
    validate_image("out", out, channels=3, dtype=np.uint8, writeable=True)
    require_same_size("color", color, "out", out)
    require_distinct("color", color, "out", out)


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------

def composite_to_rgb8(color, bloom, vignette, flash_alpha, out):
    """Composite ``color`` (H, W, 4) + ``bloom`` + ``vignette`` x ``flash_alpha`` into
    ``out`` (H, W, 3) uint8, top row first.  Returns ``out``.

    ``bloom``: (h, w, 4) float32 at any resolution, or None / empty; ``vignette``: (H, W, 4)
    float32 (its RGB is weighted by its alpha and by ``flash_alpha``) or None.  With
    ``flash_alpha == 0`` the vignette is not read (its term is zero for finite values).
    """
    h, w = validate_image("color", color)
    _out_arg(out, color)
    bl, mode, wide, sy = _bloom_args(bloom, h, w)
    flash = _flash_arg(flash_alpha)
    vig, has_vig = _vignette_args(vignette, color, flash)
    _composite_kernel(color, bl, mode, wide, sy, vig, has_vig, flash, out)
    return out


def fxaa_composite(color, luma_tmp, bloom, vignette, flash_alpha, out, quality=True, *,
                   edge_threshold=EDGE_THRESHOLD, edge_threshold_min=EDGE_THRESHOLD_MIN,
                   subpix=SUBPIX, steps=QUALITY_STEPS, history=None, written=None,
                   bloom_written=None):
    """FXAA of ``color`` then the composite into ``out`` (H, W, 3) uint8, in one pass.

    Bit-identical to ``fxaa_quality(color, tmp, ...)`` (``quality=True``) or
    ``fxaa_console(color, tmp)`` (``quality=False``) followed by
    ``composite_to_rgb8(tmp, bloom, vignette, flash_alpha, out)``, without the
    full-size intermediate.  ``luma_tmp``: (H, W) float32 scratch for the luma plane
    (overwritten; allocated if None).  The keyword arguments tune the quality variant as
    in ``fxaa_quality``.  ``history``: an ``FxaaHistory`` of this stream of frames (quality
    only, instead of ``luma_tmp``): FXAA decides again only where the luma changed since the
    last frame, with the same result (see ``softgfx.post.fxaa_history``); ``written``: with a
    history, optionally the uint8 8x8-block mask of where ``color`` may have changed since the
    history's last frame (``FxaaHistory.update``), and ``bloom_written`` the blocks of ``out``
    whose bloom sample may have changed: given both (or no bloom), ``out`` the array of the last
    call, unchanged since, the same ``flash_alpha`` and a read-only (or no) vignette, only the
    blocks where the result can differ are composited again.  Returns ``out``.
    """
    h, w = validate_image("color", color)
    _out_arg(out, color)
    bl, mode, wide, sy = _bloom_args(bloom, h, w)
    flash = _flash_arg(flash_alpha)
    vig, has_vig = _vignette_args(vignette, color, flash)
    thr, thr_min, sub, st = check_quality_params(edge_threshold, edge_threshold_min, subpix, steps)
    if history is not None:
        if not isinstance(history, FxaaHistory):
            raise TypeError(f"history must be an FxaaHistory, got {type(history).__name__}")
        if not quality:
            raise ValueError("history works with FXAA quality only (quality=True)")
        if luma_tmp is not None:
            raise ValueError("pass luma_tmp or history, not both (the history keeps its own luma)")
        for name, arr in (("bloom", bloom), ("vignette", vignette), ("out", out)):
            if isinstance(arr, np.ndarray):
                require_distinct("the history's luma", history.luma, name, arr)
        history.update(color, (thr, thr_min, sub, st), written)
        redo = history.output_blocks(out, written, bloom_written if mode != BLOOM_NONE else NO_BLOOM,
                                     (mode, bl.shape, float(flash), vig if has_vig else None))
        _fxaa_history_composite_kernel(color, history.luma, history.codes, history.offsets,
                                       history.far_x, history.far_y, history.replan, redo, bl, mode,
                                       wide, sy, vig, has_vig, flash, out, thr, thr_min, sub, st,
                                       spread_stride(h))
        return out
    luma = luma_buffer(color, luma_tmp)
    for name, arr in (("bloom", bloom), ("vignette", vignette)):
        if isinstance(arr, np.ndarray):
            require_distinct("luma_tmp", luma, name, arr)
    _luma_kernel(color, luma)
    _fxaa_composite_kernel(color, luma, bl, mode, wide, sy, vig, has_vig, flash, out,
                           bool(quality), thr, thr_min, sub, st, spread_stride(h))
    return out


def to_rgb8(color):
    """``color`` (H, W, 4) float32 -> a new (H, W, 3) uint8 image, top row first, with
    ``to8`` per channel (no bloom, no vignette)."""
    h, w = validate_image("color", color)
    out = np.empty((h, w, 3), dtype=np.uint8)
    _composite_kernel(color, _dummy_image(), BLOOM_NONE, _DUMMY_WIDE, np.float32(1.0),
                      _dummy_image(), False, np.float32(0.0), out)
    return out
