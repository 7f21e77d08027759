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

from ..jit import kernel
from .fxaa import (EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, QUALITY_STEPS, SUBPIX, _luma_kernel,
                   check_quality_params, fxaa_console_row, fxaa_quality_row, luma_buffer)
from .resample import (bilinear_coord, column_table, lerp2, require_distinct,
                       require_same_size, scale_factor, validate_image)

F0 = np.float32(0.0)
F_HALF = np.float32(0.5)
F1 = np.float32(1.0)
F255 = np.float32(255.0)

BLOOM_NONE = 0      # no bloom term
BLOOM_SAME = 1      # bloom at the colour's resolution: read directly
BLOOM_SCALED = 2    # bloom at another resolution: GL linear fetch


@njit(cache=True, inline="always")
def to8(v):
    """float32 -> uint8: floor(clamp(v, 0, 1) * 255 + 0.5); NaN -> 0."""
    v = min(F1, max(F0, v))
    return np.uint8(np.floor(v * F255 + F_HALF))


@njit(cache=True)
def composite_row(crow, y, bloom, bloom_mode, bloom_sy, cols, vig, has_vig, flash, orow):
    """Composite one row: ``crow`` (W, 4) float32 colour of GL row ``y`` -> ``orow`` (W, 3)
    uint8.  ``cols`` is the ``column_table`` of a scaled bloom."""
    w = crow.shape[0]
    y = np.int64(y)
    if bloom_mode == BLOOM_SCALED:
        cx0, cx1, cfx = cols
        by0, by1, fy = bilinear_coord(y, bloom_sy, bloom.shape[0])
        brow0 = bloom[by0]
        brow1 = bloom[by1]
        for x in range(w):
            bx0 = cx0[x]
            bx1 = cx1[x]
            fx = cfx[x]
            r = crow[x, 0] + lerp2(brow0[bx0, 0], brow0[bx1, 0], brow1[bx0, 0], brow1[bx1, 0], fx, fy)
            g = crow[x, 1] + lerp2(brow0[bx0, 1], brow0[bx1, 1], brow1[bx0, 1], brow1[bx1, 1], fx, fy)
            b = crow[x, 2] + lerp2(brow0[bx0, 2], brow0[bx1, 2], brow1[bx0, 2], brow1[bx1, 2], fx, fy)
            if has_vig:
                va = vig[y, x, 3]
                r = r + (vig[y, x, 0] * va) * flash
                g = g + (vig[y, x, 1] * va) * flash
                b = b + (vig[y, x, 2] * va) * flash
            orow[x, 0] = to8(r)
            orow[x, 1] = to8(g)
            orow[x, 2] = to8(b)
    elif bloom_mode == BLOOM_SAME:
        brow = bloom[y]
        for x in range(w):
            r = crow[x, 0] + brow[x, 0]
            g = crow[x, 1] + brow[x, 1]
            b = crow[x, 2] + brow[x, 2]
            if has_vig:
                va = vig[y, x, 3]
                r = r + (vig[y, x, 0] * va) * flash
                g = g + (vig[y, x, 1] * va) * flash
                b = b + (vig[y, x, 2] * va) * flash
            orow[x, 0] = to8(r)
            orow[x, 1] = to8(g)
            orow[x, 2] = to8(b)
    else:
        for x in range(w):
            r = crow[x, 0]
            g = crow[x, 1]
            b = crow[x, 2]
            if has_vig:
                va = vig[y, x, 3]
                r = r + (vig[y, x, 0] * va) * flash
                g = g + (vig[y, x, 1] * va) * flash
                b = b + (vig[y, x, 2] * va) * flash
            orow[x, 0] = to8(r)
            orow[x, 1] = to8(g)
            orow[x, 2] = to8(b)


@kernel(parallel=True)
def _composite_kernel(color, bloom, bloom_mode, bloom_sx, bloom_sy, vig, has_vig, flash, out):
    h, w = color.shape[0], color.shape[1]
    cols = column_table(w, bloom_sx, bloom.shape[1])
    for y in prange(h):
        composite_row(color[y], y, bloom, bloom_mode, bloom_sy, cols, vig, has_vig, flash,
                      out[h - 1 - y])


@kernel(parallel=True)
def _fxaa_composite_kernel(color, luma, bloom, bloom_mode, bloom_sx, bloom_sy, vig, has_vig,
                           flash, out, quality, edge_threshold, edge_threshold_min, subpix,
                           steps):
    h, w = color.shape[0], color.shape[1]
    cols = column_table(w, bloom_sx, bloom.shape[1])
    for y in prange(h):
        row = np.empty((w, 4), dtype=np.float32)
        flags = np.empty(w, dtype=np.uint8)
        if quality:
            fxaa_quality_row(color, luma, y, row, flags, edge_threshold, edge_threshold_min,
                             subpix, steps)
        else:
            fxaa_console_row(color, luma, y, row, flags)
        composite_row(row, y, bloom, bloom_mode, bloom_sy, cols, vig, has_vig, flash,
                      out[h - 1 - y])


# --------------------------------------------------------------------------------------
# argument handling
# --------------------------------------------------------------------------------------

def _dummy_image():
    return np.zeros((1, 1, 4), dtype=np.float32)


def _bloom_args(bloom, h, w):
    """-> (array, mode, sx, sy) for the kernels."""
    if bloom is None or (isinstance(bloom, np.ndarray) and bloom.size == 0):
        return _dummy_image(), BLOOM_NONE, np.float32(1.0), np.float32(1.0)
    bh, bw = validate_image("bloom", bloom)
    if (bh, bw) == (h, w):
        return bloom, BLOOM_SAME, np.float32(1.0), np.float32(1.0)
    return bloom, BLOOM_SCALED, scale_factor(bw, w), scale_factor(bh, h)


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
    bl, mode, sx, sy = _bloom_args(bloom, h, w)
    flash = _flash_arg(flash_alpha)
    vig, has_vig = _vignette_args(vignette, color, flash)
    _composite_kernel(color, bl, mode, sx, sy, vig, has_vig, flash, out)
    return out


def fxaa_composite(color, luma_tmp, bloom, vignette, flash_alpha, out, quality=True, *,
                   edge_threshold=EDGE_THRESHOLD, edge_threshold_min=EDGE_THRESHOLD_MIN,
                   subpix=SUBPIX, steps=QUALITY_STEPS):
    """FXAA of ``color`` then the composite into ``out`` (H, W, 3) uint8, in one pass.

    Bit-identical to ``fxaa_quality(color, tmp, ...)`` (``quality=True``) or
    ``fxaa_console(color, tmp)`` (``quality=False``) followed by
    ``composite_to_rgb8(tmp, bloom, vignette, flash_alpha, out)``, without the
    full-size intermediate.  ``luma_tmp``: (H, W) float32 scratch for the luma plane
    (overwritten; allocated if None).  The keyword arguments tune the quality variant as
    in ``fxaa_quality``.  Returns ``out``.
    """
    h, w = validate_image("color", color)
    _out_arg(out, color)
    bl, mode, sx, sy = _bloom_args(bloom, h, w)
    flash = _flash_arg(flash_alpha)
    vig, has_vig = _vignette_args(vignette, color, flash)
    thr, thr_min, sub, st = check_quality_params(edge_threshold, edge_threshold_min, subpix, steps)
    luma = luma_buffer(color, luma_tmp)
    for name, arr in (("bloom", bloom), ("vignette", vignette)):
        if isinstance(arr, np.ndarray):
            require_distinct("luma_tmp", luma, name, arr)
    _luma_kernel(color, luma)
    _fxaa_composite_kernel(color, luma, bl, mode, sx, sy, vig, has_vig, flash, out,
                           bool(quality), thr, thr_min, sub, st)
    return out


def to_rgb8(color):
    """``color`` (H, W, 4) float32 -> a new (H, W, 3) uint8 image, top row first, with
    ``to8`` per channel (no bloom, no vignette)."""
    h, w = validate_image("color", color)
    out = np.empty((h, w, 3), dtype=np.uint8)
    _composite_kernel(color, _dummy_image(), BLOOM_NONE, np.float32(1.0), np.float32(1.0),
                      _dummy_image(), False, np.float32(0.0), out)
    return out
