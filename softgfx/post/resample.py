"""Texel addressing and resampling of RGBA float32 images (the bloom chain's scaling).

Images in ``softgfx.post`` are C-contiguous ``float32`` arrays of shape ``(H, W, 4)``;
row 0 is the bottom row of the screen (GL convention).  This module owns the two things
every post kernel shares:

* the argument checks (``validate_image`` and friends), so that every public function
  rejects a wrong dtype, shape, size or memory layout with a clear message before any
  kernel runs, and
* GL-style bilinear addressing (``bilinear_coord``): pixel centres at ``i + 0.5``,
  ``CLAMP_TO_EDGE`` at the borders.  ``upsample_bilinear`` and the bloom fetch of
  ``softgfx.post.composite`` call the same helper, so a low-resolution bloom sampled
  during the composite is bit-identical to upsampling it first.

``downsample_box2`` halves an image with a 2x2 box average and ``upsample_bilinear``
scales to any size, so the bloom chain can run at full, 1/2 or 1/4 resolution.
"""

import numpy as np
from numba import njit, prange

from ..jit import inlined, kernel

F0 = np.float32(0.0)
F_HALF = np.float32(0.5)
F_QUARTER = np.float32(0.25)
F1 = np.float32(1.0)


# --------------------------------------------------------------------------------------
# argument checks (shared by every module of softgfx.post)
# --------------------------------------------------------------------------------------

def validate_image(name, a, channels=4, dtype=np.float32, writeable=False):
    """Check that ``a`` is a C-contiguous ``dtype`` array of shape (H, W, channels)
    (and writeable, when ``writeable``: outputs).

    Returns ``(H, W)``.  Raises ``TypeError`` for a non-array or a wrong dtype and
    ``ValueError`` for a wrong shape, an empty image or a non-contiguous layout.
    """
    if not isinstance(a, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(a).__name__}")
    if a.dtype != dtype:
        raise TypeError(f"{name} must have dtype {np.dtype(dtype).name}, got {a.dtype.name}")
    if a.ndim != 3 or a.shape[2] != channels:
        raise ValueError(f"{name} must have shape (H, W, {channels}), got {a.shape}")
    if a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"{name} must not be empty, got shape {a.shape}")
    if not a.flags.c_contiguous:
        raise ValueError(f"{name} must be C-contiguous (use np.ascontiguousarray)")
    if writeable and not a.flags.writeable:
        raise ValueError(f"{name} must be writeable")
    return a.shape[0], a.shape[1]


def validate_plane(name, a, shape):
    """Check that ``a`` is a writeable C-contiguous float32 array of exactly ``shape``."""
    if not isinstance(a, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(a).__name__}")
    if a.dtype != np.float32:
        raise TypeError(f"{name} must have dtype float32, got {a.dtype.name}")
    if a.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {a.shape}")
    if not a.flags.c_contiguous:
        raise ValueError(f"{name} must be C-contiguous (use np.ascontiguousarray)")
    if not a.flags.writeable:
        raise ValueError(f"{name} must be writeable")


def require_same_size(name_a, a, name_b, b):
    """Raise ValueError unless images ``a`` and ``b`` have the same (H, W)."""
    if a.shape[:2] != b.shape[:2]:
        raise ValueError(
            f"{name_a} and {name_b} must have the same size, got {a.shape[:2]} and {b.shape[:2]}")


def require_distinct(name_a, a, name_b, b):
    """Raise ValueError if ``a`` and ``b`` may overlap in memory (kernels read one while
    writing the other, so in-place use would corrupt the result)."""
    if np.may_share_memory(a, b):
        raise ValueError(f"{name_a} and {name_b} must not share memory")


# --------------------------------------------------------------------------------------
# GL-style bilinear addressing
# --------------------------------------------------------------------------------------

def scale_factor(n_src, n_dst):
    """The float32 ratio src/dst used to map destination pixel centres onto the source."""
    return np.float32(n_src / n_dst)


@inlined
def bilinear_coord(i, scale, n_src):
    """Map destination pixel index ``i`` to the source texels and weight of a GL linear fetch.

    The destination pixel centre ``i + 0.5`` lands at ``u = (i + 0.5) * scale - 0.5`` in
    source texel units.  Returns ``(i0, i1, f)``: the two texel indices, clamped to
    ``[0, n_src - 1]`` (CLAMP_TO_EDGE), and the weight ``f`` of ``i1``.  All float32.
    """
    u = (np.float32(i) + F_HALF) * scale - F_HALF
    fl = np.floor(u)
    f = u - fl
    i0 = np.int64(fl)
    i1 = i0 + 1
    if i0 < 0:
        i0 = 0
    elif i0 > n_src - 1:
        i0 = n_src - 1
    if i1 < 0:
        i1 = 0
    elif i1 > n_src - 1:
        i1 = n_src - 1
    return i0, i1, f


@njit(cache=True, error_model="numpy")
def column_table(n_dst, scale, n_src):
    """``bilinear_coord`` for every destination column: arrays (i0, i1, f) of length n_dst.

    Kernels build it once per call (outside their row loop) instead of per pixel."""
    i0 = np.empty(n_dst, dtype=np.int64)
    i1 = np.empty(n_dst, dtype=np.int64)
    f = np.empty(n_dst, dtype=np.float32)
    for i in range(n_dst):
        a, b, c = bilinear_coord(i, scale, n_src)
        i0[i] = a
        i1[i] = b
        f[i] = c
    return i0, i1, f


@inlined
def lerp2(a, b, c, d, fx, fy):
    """Bilinear blend of the texels a (x0,y0), b (x1,y0), c (x0,y1), d (x1,y1).

    The one summation order used everywhere in softgfx.post: rows first, then columns.
    """
    gx = F1 - fx
    return (a * gx + b * fx) * (F1 - fy) + (c * gx + d * fx) * fy


# --------------------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------------------

@kernel(parallel=True)
def _downsample_box2_kernel(src, dst):
    h, w = src.shape[0], src.shape[1]
    dh, dw = dst.shape[0], dst.shape[1]
    for y in prange(dh):
        y0 = 2 * y
        y1 = min(2 * y + 1, h - 1)
        for x in range(dw):
            x0 = 2 * x
            x1 = min(2 * x + 1, w - 1)
            for c in range(4):
                dst[y, x, c] = ((src[y0, x0, c] + src[y0, x1, c])
                                + (src[y1, x0, c] + src[y1, x1, c])) * F_QUARTER


@kernel(parallel=True)
def _upsample_bilinear_kernel(src, dst, sx, sy):
    h, w = src.shape[0], src.shape[1]
    dh, dw = dst.shape[0], dst.shape[1]
    cx0, cx1, cfx = column_table(dw, sx, w)
    for y in prange(dh):
        y0, y1, fy = bilinear_coord(y, sy, h)
        row0 = src[y0]
        row1 = src[y1]
        d = dst[y]
        for x in range(dw):
            x0 = cx0[x]
            x1 = cx1[x]
            fx = cfx[x]
            for c in range(4):
                d[x, c] = lerp2(row0[x0, c], row0[x1, c], row1[x0, c], row1[x1, c], fx, fy)


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------

def half_size(h, w):
    """The (H, W) of ``downsample_box2``'s output for an (h, w) input: ceil(h/2), ceil(w/2)."""
    return (h + 1) // 2, (w + 1) // 2


def downsample_box2(src, dst):
    """Average 2x2 blocks of ``src`` (H, W, 4) into ``dst`` (ceil(H/2), ceil(W/2), 4).

    ``dst[y, x] = ((s[2y, 2x] + s[2y, 2x+1]) + (s[2y+1, 2x] + s[2y+1, 2x+1])) * 0.25``,
    where a row or column index past the border is clamped to the last one (so an odd
    size's last output averages the edge texels with themselves).  All four channels are
    averaged.  Returns ``dst``.
    """
    h, w = validate_image("src", src)
    validate_image("dst", dst, writeable=True)
    expect = half_size(h, w)
    if dst.shape[:2] != expect:
        raise ValueError(f"dst must have size {expect} for a src of size {(h, w)}, "
                         f"got {dst.shape[:2]}")
    require_distinct("src", src, "dst", dst)
    _downsample_box2_kernel(src, dst)
    return dst


def upsample_bilinear(src, dst):
    """Resample ``src`` (h, w, 4) to the size of ``dst`` (H, W, 4) with GL linear filtering.

    Each destination pixel centre maps to ``u = (x + 0.5) * (w / W) - 0.5`` (and likewise
    in y) in source texels; the four nearest texels are blended bilinearly with
    CLAMP_TO_EDGE addressing.  Any sizes are accepted (it also downsamples, without
    prefiltering).  Returns ``dst``.
    """
    h, w = validate_image("src", src)
    dh, dw = validate_image("dst", dst, writeable=True)
    require_distinct("src", src, "dst", dst)
    _upsample_bilinear_kernel(src, dst, scale_factor(w, dw), scale_factor(h, dh))
    return dst
