"""FXAA (fast approximate anti-aliasing) of an RGBA float32 colour target.

Two variants, both reading a luma plane computed once per frame by ``compute_luma``
(luma = 0.299 R + 0.587 G + 0.114 B of the colour clamped to [0, 1], NaN as 0):

``fxaa_quality``
    The algorithm of Timothy Lottes' FXAA whitepaper / FXAA 3.11 "PC quality", as the
    write-up describes it: local contrast test with early exit, horizontal/vertical edge
    classification from the 3x3 neighbourhood, choice of the highest-contrast pixel pair
    90 degrees to the edge, a search along the edge in both directions for its ends
    (linear luma fetches half-way between the pair, steps from a quality preset), the
    sub-pixel shift from the position between the two ends, the sub-pixel low-pass
    blend from the 3x3 average contrast, and a final linear re-sample of the colour at
    the shifted position.  The arithmetic follows FXAA 3.11's order of operations and
    naming (N is row y - 1, the shader's offset (0, -1); W is column x - 1), so ties
    break as they do there.  One deliberate difference: the final re-sample blends the
    centre and the pair texel with the exact weight, not through a rounded coordinate.

``fxaa_console``
    The simpler variant the original program ran (the classic shader with the four
    diagonal neighbours rgbNW/NE/SW/SE at whole-pixel offsets, a blur direction ``dir``
    scaled by FXAA_REDUCE_MUL / FXAA_REDUCE_MIN and clamped to FXAA_SPAN_MAX, and the
    two-tap / four-tap averages along it).  Differences from the program's copy: lumaM
    is the centre (the copy read the NW sample, a typo), and all lumas are of the colour
    clamped to [0, 1] (the program took them of the HDR colour).

Coordinates: texel (x, y) has its centre at (x, y) here (GL's (x + 0.5, y + 0.5) less
the half texel); every fetch is a GL linear fetch with CLAMP_TO_EDGE.

Output alpha is always the centre pixel's alpha; only RGB is anti-aliased.  Pixels that
the algorithm leaves alone (quality: the early exit; console: a zero blur direction) are
copied bit for bit.

The row functions ``fxaa_quality_row`` and ``fxaa_console_row`` are shared with the
fused FXAA + composite kernel of ``softgfx.post.composite``: that is how the fused path
stays bit-identical to running FXAA into an image first.
"""

import numpy as np
from numba import njit, prange

from ..jit import inlined, kernel, refcount_free
from ..work_order import spread_stride
from .resample import (lerp2, require_distinct, require_same_size, validate_image,
                       validate_plane)

F0 = np.float32(0.0)
F_QUARTER = np.float32(0.25)
F_HALF = np.float32(0.5)
F1 = np.float32(1.0)
F2 = np.float32(2.0)
F3 = np.float32(3.0)
F_TWELFTH = np.float32(1.0 / 12.0)

LUMA_R = np.float32(0.299)
LUMA_G = np.float32(0.587)
LUMA_B = np.float32(0.114)

#: Search steps (in pixels along the edge) of FXAA 3.11's quality presets.
FXAA_PRESETS = {
    10: (1.5, 3.0, 12.0),
    12: (1.0, 1.5, 2.0, 4.0, 12.0),
    15: (1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 12.0),
    20: (1.5, 2.0, 8.0),
    25: (1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0),
    29: (1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0),
    39: (1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0),
}

#: Default search: preset 29 (12 steps: 1, 1.5, 2 x 8, 4, 8; reaches 27.5 px each way).
QUALITY_STEPS = np.array(FXAA_PRESETS[29], dtype=np.float32)
QUALITY_STEPS.flags.writeable = False

EDGE_THRESHOLD = 1.0 / 8.0
EDGE_THRESHOLD_MIN = 1.0 / 24.0
SUBPIX = 0.75

#: What FXAA quality does to a pixel (``fxaa_quality_plan``): keep it, or blend toward a neighbour.
PLAN_COPY, PLAN_N, PLAN_S, PLAN_W, PLAN_E = 0, 1, 2, 3, 4

SPAN_MAX = np.float32(8.0)
REDUCE_MUL = np.float32(1.0 / 8.0)
REDUCE_MIN = np.float32(1.0 / 128.0)
# the shader's constants as a GLSL compiler folds them in float32: 1/3 - 0.5, 2/3 - 0.5
F_THIRD_M = np.float32(np.float32(1.0 / 3.0) - np.float32(0.5))
F_TWO_THIRDS_M = np.float32(np.float32(2.0 / 3.0) - np.float32(0.5))


# --------------------------------------------------------------------------------------
# luma
# --------------------------------------------------------------------------------------

@inlined
def clamp01(v):
    """Clamp to [0, 1]; NaN becomes 0 (so garbage in a target never propagates)."""
    return min(F1, max(F0, v))  # (this order maps NaN to 0, and vectorises)


@inlined
def luma_of(r, g, b):
    """The FXAA luma of one colour: 0.299 R + 0.587 G + 0.114 B of the colour clamped to [0, 1].

    The final ``+ 0`` turns a -0 into +0, so two lumas are equal exactly when their bits are
    (``softgfx.post.fxaa_history`` compares frames' lumas)."""
    return ((LUMA_R * clamp01(r) + LUMA_G * clamp01(g)) + LUMA_B * clamp01(b)) + F0


@kernel(parallel=True)
def _luma_kernel(src, luma):
    h, w = src.shape[0], src.shape[1]
    for y in prange(h):
        for x in range(w):
            luma[y, x] = luma_of(src[y, x, 0], src[y, x, 1], src[y, x, 2])


@refcount_free
def _walk_rows(luma, row_lo, row_hi, x, direction, steps, pair_avg, gradient_scaled):
    """Search along rows ``row_lo``/``row_hi`` (the pair of a horizontal edge) from column
    ``x`` in ``direction`` (-1 or +1) for the end of the edge.

    The fetch at column ``x + direction * dist`` is a GL linear fetch half-way between
    the two rows (dist is a multiple of 0.5, so it blends two or four texels).  Returns
    ``(dist, end, far)``: the distance reached, the last fetched luma minus ``pair_avg``, and how
    many columns from ``x`` the farthest texel read lies (``FxaaHistory`` keeps it: the plan
    depends on no luma beyond).
    The step schedule is FXAA 3.11's: fetch, and if the end was not found advance by the
    next step; the last step is taken without a fetch (an estimate past the search range).
    """
    w = luma.shape[1]
    n_steps = steps.shape[0]
    fdir = np.float32(direction)
    base = np.float32(x)
    dist = steps[0]
    i = 1
    while True:
        u = base + fdir * dist
        fu = np.floor(u)
        fx = u - fu
        x0 = np.int64(fu)
        x1 = min(max(x0 + 1, 0), w - 1)
        x0 = min(max(x0, 0), w - 1)
        end = lerp2(luma[row_lo, x0], luma[row_lo, x1], luma[row_hi, x0], luma[row_hi, x1],
                    fx, F_HALF) - pair_avg
        far = x1 - x if direction > 0 else x - x0   # (dist only grows: the last fetch is the farthest)
        if abs(end) >= gradient_scaled or i >= n_steps:
            return dist, end, far
        dist += steps[i]
        if i == n_steps - 1:
            return dist, end, far
        i += 1


@refcount_free
def _walk_cols(luma, col_lo, col_hi, y, direction, steps, pair_avg, gradient_scaled):
    """``_walk_rows`` for a vertical edge: search along columns ``col_lo``/``col_hi``."""
    h = luma.shape[0]
    n_steps = steps.shape[0]
    fdir = np.float32(direction)
    base = np.float32(y)
    dist = steps[0]
    i = 1
    while True:
        v = base + fdir * dist
        fv = np.floor(v)
        fy = v - fv
        y0 = np.int64(fv)
        y1 = min(max(y0 + 1, 0), h - 1)
        y0 = min(max(y0, 0), h - 1)
        end = lerp2(luma[y0, col_lo], luma[y0, col_hi], luma[y1, col_lo], luma[y1, col_hi],
                    F_HALF, fy) - pair_avg
        far = y1 - y if direction > 0 else y - y0
        if abs(end) >= gradient_scaled or i >= n_steps:
            return dist, end, far
        dist += steps[i]
        if i == n_steps - 1:
            return dist, end, far
        i += 1


@refcount_free
def fxaa_quality_plan(luma, x, y, edge_threshold, edge_threshold_min, subpix, steps):
    """Steps 1 to 6 of FXAA 3.11 quality for pixel (x, y): what the pixel becomes, decided from
    the luma alone, as ``(code, offset, far)``: ``PLAN_COPY`` (and 0) to keep the pixel, otherwise
    the pair texel it blends toward (``PLAN_N``/``PLAN_S``: row y -/+ 1, ``PLAN_W``/``PLAN_E``:
    column x -/+ 1) and the blend weight.  ``apply_plan`` does step 7 with the colours.  The plan
    read no luma outside rows y -/+ 1 and columns x -/+ ``far`` (a horizontal edge: N or S), or
    columns x -/+ 1 and rows y -/+ ``far`` (a vertical one; ``far`` >= 1, 1 for a copy)."""
    x = np.int64(x)  # (prange indices may be unsigned: keep index arithmetic signed)
    y = np.int64(y)
    h, w = luma.shape[0], luma.shape[1]
    # FXAA's names: N is the row y - 1, S the row y + 1, W the column x - 1, E x + 1.
    # The arithmetic follows FXAA 3.11's order of operations.
    xm = max(x - 1, 0)
    xp = min(x + 1, w - 1)
    ym = max(y - 1, 0)
    yp = min(y + 1, h - 1)
    lum_m = luma[y, x]
    lum_n = luma[ym, x]
    lum_s = luma[yp, x]
    lum_w = luma[y, xm]
    lum_e = luma[y, xp]

    # 1. local contrast on the '+' pattern; low contrast (or dark) -> leave the pixel alone
    range_max = max(max(lum_n, lum_w), max(lum_e, max(lum_s, lum_m)))
    range_min = min(min(lum_n, lum_w), min(lum_e, min(lum_s, lum_m)))
    contrast = range_max - range_min
    if contrast < max(edge_threshold_min, range_max * edge_threshold):
        return PLAN_COPY, F0, np.int64(1)

    lum_nw = luma[ym, xm]
    lum_ne = luma[ym, xp]
    lum_sw = luma[yp, xm]
    lum_se = luma[yp, xp]

    # 2. edge orientation: second differences across the rows (a horizontal edge) against
    #    across the columns (a vertical edge), the centre line weighted twice
    edge_horz = (abs((lum_nw + lum_sw) - F2 * lum_w)
                 + (abs((lum_n + lum_s) - F2 * lum_m) * F2 + abs((lum_ne + lum_se) - F2 * lum_e)))
    edge_vert = (abs((lum_sw + lum_se) - F2 * lum_s)
                 + (abs((lum_w + lum_e) - F2 * lum_m) * F2 + abs((lum_nw + lum_ne) - F2 * lum_n)))
    horizontal = edge_horz >= edge_vert

    # 3. of the two neighbours 90 degrees to the edge, the one with the larger gradient
    #    forms the pair with the centre ("side": -1 toward N/W, +1 toward S/E)
    if horizontal:
        lum_neg = lum_n
        lum_pos = lum_s
    else:
        lum_neg = lum_w
        lum_pos = lum_e
    grad_neg = abs(lum_neg - lum_m)
    grad_pos = abs(lum_pos - lum_m)
    if grad_neg >= grad_pos:
        side = -1
        lum_pair = lum_neg
        gradient = grad_neg
    else:
        side = 1
        lum_pair = lum_pos
        gradient = grad_pos
    pair_avg = (lum_pair + lum_m) * F_HALF
    gradient_scaled = gradient * F_QUARTER
    centre_below_avg = (lum_m - pair_avg) < F0

    # 4. sub-pixel aliasing amount: the 3x3 low-pass (1 2 1 / 2 . 2 / 1 2 1) / 12 minus the
    #    centre, over the local contrast, through a smoothstep, squared
    lowpass = (((lum_n + lum_s) + (lum_w + lum_e)) * F2
               + ((lum_nw + lum_sw) + (lum_ne + lum_se))) * F_TWELFTH
    sub_c = clamp01(abs(lowpass - lum_m) * (F1 / contrast))
    sub_f = (F3 - F2 * sub_c) * (sub_c * sub_c)
    sub_h = (sub_f * sub_f) * subpix

    # 5. walk along the edge, half-way between the pair (so every luma fetch blends the
    #    pair), in each direction until the pair average changes by a quarter of the
    #    gradient or the step table runs out
    if horizontal:
        lo = min(y, min(max(y + side, 0), h - 1))    # the two rows of the pair
        hi = max(y, min(max(y + side, 0), h - 1))
        dist_n, end_n, far_n = _walk_rows(luma, lo, hi, x, np.int64(-1), steps, pair_avg, gradient_scaled)
        dist_p, end_p, far_p = _walk_rows(luma, lo, hi, x, np.int64(1), steps, pair_avg, gradient_scaled)
    else:
        lo = min(x, min(max(x + side, 0), w - 1))    # the two columns of the pair
        hi = max(x, min(max(x + side, 0), w - 1))
        dist_n, end_n, far_n = _walk_cols(luma, lo, hi, y, np.int64(-1), steps, pair_avg, gradient_scaled)
        dist_p, end_p, far_p = _walk_cols(luma, lo, hi, y, np.int64(1), steps, pair_avg, gradient_scaled)

    # 6. shift toward the pair by how far the pixel is from the nearer end, when that end
    #    bends the right way; otherwise only the sub-pixel blend applies
    span = dist_n + dist_p
    if dist_n < dist_p:
        nearest = dist_n
        good = (end_n < F0) != centre_below_avg
    else:
        nearest = dist_p
        good = (end_p < F0) != centre_below_avg
    offset = F0
    if good:
        offset = nearest * (-(F1 / span)) + F_HALF
    offset = max(offset, sub_h)

    far = max(np.int64(1), max(far_n, far_p))
    if horizontal:
        return (PLAN_N if side < 0 else PLAN_S), offset, far
    return (PLAN_W if side < 0 else PLAN_E), offset, far


@inlined
def apply_plan(src, x, y, code, offset):
    """Step 7 of FXAA quality: the linear fetch at the shifted position, which blends the centre
    and the pair texel of ``code`` by ``offset`` (``PLAN_COPY``: the pixel itself, bit for bit).

    Without a branch on the code (the codes of neighbouring pixels follow the picture, and a
    mispredicted branch cost more than the blend): the pair texel's step comes from comparisons,
    and a copy selects the centre over the blend it computed with a step of zero."""
    x = np.int64(x)
    y = np.int64(y)
    h, w = src.shape[0], src.shape[1]
    dx = np.int64(code == PLAN_E) - np.int64(code == PLAN_W)
    dy = np.int64(code == PLAN_S) - np.int64(code == PLAN_N)
    px = min(max(x + dx, 0), w - 1)
    py = min(max(y + dy, 0), h - 1)
    keep = F1 - offset
    c0, c1, c2, c3 = src[y, x, 0], src[y, x, 1], src[y, x, 2], src[y, x, 3]
    r = c0 * keep + src[py, px, 0] * offset
    g = c1 * keep + src[py, px, 1] * offset
    b = c2 * keep + src[py, px, 2] * offset
    copy = code == PLAN_COPY
    return (c0 if copy else r), (c1 if copy else g), (c2 if copy else b), c3


@refcount_free
def fxaa_quality_pixel(src, luma, x, y, edge_threshold, edge_threshold_min, subpix, steps):
    """FXAA 3.11 quality for pixel (x, y); returns the new (r, g, b, a) as float32."""
    code, offset, _ = fxaa_quality_plan(luma, x, y, edge_threshold, edge_threshold_min, subpix, steps)
    return apply_plan(src, x, y, code, offset)


@njit(cache=True, error_model="numpy")
def contrast_flags(luma, y, flags, edge_threshold, edge_threshold_min):
    """flags[x] = 1 where pixel (x, y) passes FXAA quality's local contrast test (step 1, the same
    arithmetic as ``fxaa_quality_plan``), 0 where it exits early; a vectorisable loop over the
    row.  The two border pixels are always flagged: they run the full test themselves."""
    h, w = luma.shape[0], luma.shape[1]
    y = np.int64(y)
    row_m = luma[y]
    row_s = luma[max(y - 1, 0)]
    row_n = luma[min(y + 1, h - 1)]
    if w > 2:
        inner = flags[1:w - 1]
        for i in range(w - 2):
            lum_m = row_m[i + 1]
            lum_s = row_s[i + 1]
            lum_n = row_n[i + 1]
            lum_w = row_m[i]
            lum_e = row_m[i + 2]
            range_max = max(max(lum_m, lum_s), max(max(lum_e, lum_n), lum_w))
            range_min = min(min(lum_m, lum_s), min(min(lum_e, lum_n), lum_w))
            contrast = range_max - range_min
            inner[i] = contrast >= max(edge_threshold_min, range_max * edge_threshold)
    flags[0] = 1
    flags[w - 1] = 1


@njit(cache=True, error_model="numpy")
def fxaa_quality_row(src, luma, y, out, flags, edge_threshold, edge_threshold_min, subpix,
                     steps):
    """FXAA quality of row ``y`` of ``src`` into ``out`` ((W, 4) float32; ``flags``: (W,)
    uint8 scratch).

    A vectorisable pre-pass evaluates the early-exit test for the whole row (the same
    arithmetic as ``fxaa_quality_pixel``) and copies the row; only the pixels that pass
    the contrast test then run the full per-pixel algorithm.
    """
    w = luma.shape[1]
    y = np.int64(y)
    srow = src[y]
    for x in range(w):
        for c in range(4):
            out[x, c] = srow[x, c]
    contrast_flags(luma, y, flags, edge_threshold, edge_threshold_min)
    for x in range(w):
        if flags[x]:
            r, g, b, a = fxaa_quality_pixel(src, luma, x, y, edge_threshold,
                                            edge_threshold_min, subpix, steps)
            out[x, 0] = r
            out[x, 1] = g
            out[x, 2] = b
            out[x, 3] = a


@kernel(parallel=True)
def _fxaa_quality_kernel(src, luma, dst, edge_threshold, edge_threshold_min, subpix, steps,
                         stride):
    h, w = src.shape[0], src.shape[1]
    for i in prange(h):
        y = (np.int64(i) * stride) % h
        flags = np.empty(w, dtype=np.uint8)
        fxaa_quality_row(src, luma, y, dst[y], flags, edge_threshold, edge_threshold_min,
                         subpix, steps)


# --------------------------------------------------------------------------------------
# FXAA console (the original program's shader)
# --------------------------------------------------------------------------------------

@refcount_free
def _fetch_rgb(src, u, v):
    """GL linear fetch of the RGB of ``src`` at texel coordinates (u, v), CLAMP_TO_EDGE."""
    h, w = src.shape[0], src.shape[1]
    fu = np.floor(u)
    fv = np.floor(v)
    fx = u - fu
    fy = v - fv
    x0 = np.int64(fu)
    y0 = np.int64(fv)
    x1 = min(max(x0 + 1, 0), w - 1)
    y1 = min(max(y0 + 1, 0), h - 1)
    x0 = min(max(x0, 0), w - 1)
    y0 = min(max(y0, 0), h - 1)
    r = lerp2(src[y0, x0, 0], src[y0, x1, 0], src[y1, x0, 0], src[y1, x1, 0], fx, fy)
    g = lerp2(src[y0, x0, 1], src[y0, x1, 1], src[y1, x0, 1], src[y1, x1, 1], fx, fy)
    b = lerp2(src[y0, x0, 2], src[y0, x1, 2], src[y1, x0, 2], src[y1, x1, 2], fx, fy)
    return r, g, b


@refcount_free
def fxaa_console_pixel(src, luma, x, y):
    """The classic FXAA console shader for pixel (x, y); returns (r, g, b, a) as float32."""
    x = np.int64(x)  # (prange indices may be unsigned: keep index arithmetic signed)
    y = np.int64(y)
    h, w = luma.shape[0], luma.shape[1]
    xm = max(x - 1, 0)
    xp = min(x + 1, w - 1)
    ym = max(y - 1, 0)
    yp = min(y + 1, h - 1)
    lum_nw = luma[ym, xm]      # the shader's offsets (-1, -1), (1, -1), (-1, 1), (1, 1)
    lum_ne = luma[ym, xp]
    lum_sw = luma[yp, xm]
    lum_se = luma[yp, xp]
    lum_m = luma[y, x]

    dir_x = -((lum_nw + lum_ne) - (lum_sw + lum_se))
    dir_y = (lum_nw + lum_sw) - (lum_ne + lum_se)
    if dir_x == F0 and dir_y == F0:
        # every tap would land on the centre: the result is the centre itself
        return src[y, x, 0], src[y, x, 1], src[y, x, 2], src[y, x, 3]

    dir_reduce = max((((lum_nw + lum_ne) + lum_sw) + lum_se) * (F_QUARTER * REDUCE_MUL),
                     REDUCE_MIN)
    rcp_dir_min = F1 / (min(abs(dir_x), abs(dir_y)) + dir_reduce)
    dir_x = min(SPAN_MAX, max(-SPAN_MAX, dir_x * rcp_dir_min))
    dir_y = min(SPAN_MAX, max(-SPAN_MAX, dir_y * rcp_dir_min))

    u = np.float32(x)
    v = np.float32(y)
    r1, g1, b1 = _fetch_rgb(src, u + dir_x * F_THIRD_M, v + dir_y * F_THIRD_M)
    r2, g2, b2 = _fetch_rgb(src, u + dir_x * F_TWO_THIRDS_M, v + dir_y * F_TWO_THIRDS_M)
    ra = F_HALF * (r1 + r2)
    ga = F_HALF * (g1 + g2)
    ba = F_HALF * (b1 + b2)
    r3, g3, b3 = _fetch_rgb(src, u + dir_x * (-F_HALF), v + dir_y * (-F_HALF))
    r4, g4, b4 = _fetch_rgb(src, u + dir_x * F_HALF, v + dir_y * F_HALF)
    rb = ra * F_HALF + F_QUARTER * (r3 + r4)
    gb = ga * F_HALF + F_QUARTER * (g3 + g4)
    bb = ba * F_HALF + F_QUARTER * (b3 + b4)

    luma_min = min(lum_m, min(min(lum_nw, lum_ne), min(lum_sw, lum_se)))
    luma_max = max(lum_m, max(max(lum_nw, lum_ne), max(lum_sw, lum_se)))
    luma_b = luma_of(rb, gb, bb)
    if luma_b < luma_min or luma_b > luma_max:
        return ra, ga, ba, src[y, x, 3]
    return rb, gb, bb, src[y, x, 3]


@njit(cache=True, error_model="numpy")
def fxaa_console_row(src, luma, y, out, flags):
    """The console FXAA of row ``y`` of ``src`` into ``out`` ((W, 4) float32; ``flags``:
    (W,) uint8 scratch).  A vectorisable pre-pass finds the pixels whose blur direction
    is zero (same arithmetic as ``fxaa_console_pixel``); those keep the copied value."""
    h, w = luma.shape[0], luma.shape[1]
    y = np.int64(y)
    row_m = luma[max(y - 1, 0)]     # the shader's "-1" row
    row_p = luma[min(y + 1, h - 1)]  # the shader's "+1" row
    srow = src[y]
    for x in range(w):
        for c in range(4):
            out[x, c] = srow[x, c]
    if w > 2:
        inner = flags[1:w - 1]
        for i in range(w - 2):
            lum_nw = row_m[i]
            lum_ne = row_m[i + 2]
            lum_sw = row_p[i]
            lum_se = row_p[i + 2]
            dir_x = -((lum_nw + lum_ne) - (lum_sw + lum_se))
            dir_y = (lum_nw + lum_sw) - (lum_ne + lum_se)
            inner[i] = (dir_x != F0) | (dir_y != F0)
    flags[0] = 1
    flags[w - 1] = 1
    for x in range(w):
        if flags[x]:
            r, g, b, a = fxaa_console_pixel(src, luma, x, y)
            out[x, 0] = r
            out[x, 1] = g
            out[x, 2] = b
            out[x, 3] = a


@kernel(parallel=True)
def _fxaa_console_kernel(src, luma, dst, stride):
    h, w = src.shape[0], src.shape[1]
    for i in prange(h):
        y = (np.int64(i) * stride) % h
        flags = np.empty(w, dtype=np.uint8)
        fxaa_console_row(src, luma, y, dst[y], flags)


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------

def check_quality_params(edge_threshold, edge_threshold_min, subpix, steps):
    """Validate the FXAA quality tuning knobs; returns them as float32 (steps as an array).

    Python floats and a float32 steps array (the defaults, every frame) are looked up by value
    among the tunings checked before (the kernels only read the steps array returned)."""
    key = None
    if (type(edge_threshold) is float and type(edge_threshold_min) is float and type(subpix) is float
            and type(steps) is np.ndarray and steps.dtype == np.float32 and steps.ndim == 1):
        key = (edge_threshold, edge_threshold_min, subpix, steps.tobytes())
        checked = _CHECKED_TUNINGS.get(key)
        if checked is not None:
            return checked
    checked = _check_quality_params(edge_threshold, edge_threshold_min, subpix, steps)
    if key is not None and len(_CHECKED_TUNINGS) < 64:
        _CHECKED_TUNINGS[key] = checked
    return checked


_CHECKED_TUNINGS: dict = {}


def _check_quality_params(edge_threshold, edge_threshold_min, subpix, steps):
    for name, val in (("edge_threshold", edge_threshold),
                      ("edge_threshold_min", edge_threshold_min), ("subpix", subpix)):
        if isinstance(val, bool) or not isinstance(val, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name} must be a number, got {type(val).__name__}")
        if not np.isfinite(val) or val < 0:
            raise ValueError(f"{name} must be finite and >= 0, got {val}")
    st = np.ascontiguousarray(steps, dtype=np.float32)
    if st.ndim != 1 or st.shape[0] < 1:
        raise ValueError(f"steps must be a non-empty 1-D sequence, got shape {st.shape}")
    if not np.all(np.isfinite(st)) or np.any(st <= 0):
        raise ValueError("steps must be finite and > 0")
    return np.float32(edge_threshold), np.float32(edge_threshold_min), np.float32(subpix), st


def luma_buffer(src, luma_tmp):
    """Return a (H, W) float32 plane for the luma of ``src``: ``luma_tmp`` checked, or a new one."""
    h, w = src.shape[0], src.shape[1]
    if luma_tmp is None:
        return np.empty((h, w), dtype=np.float32)
    validate_plane("luma_tmp", luma_tmp, (h, w))
    require_distinct("luma_tmp", luma_tmp, "src", src)
    return luma_tmp


def compute_luma(src, luma):
    """Write the FXAA luma of ``src`` (H, W, 4) into ``luma`` (H, W) and return ``luma``.

    luma = 0.299 R + 0.587 G + 0.114 B of the colour clamped to [0, 1] (NaN counts as 0).
    """
    validate_image("src", src)
    validate_plane("luma", luma, src.shape[:2])
    require_distinct("luma", luma, "src", src)
    _luma_kernel(src, luma)
    return luma


def fxaa_quality(src, dst, edge_threshold=EDGE_THRESHOLD, edge_threshold_min=EDGE_THRESHOLD_MIN,
                 subpix=SUBPIX, steps=QUALITY_STEPS, luma_tmp=None):
    """FXAA 3.11 quality of ``src`` (H, W, 4) float32 into ``dst`` (same shape); returns ``dst``.

    ``edge_threshold``: minimum local contrast relative to the local maximum luma
    (1/8 = high quality); ``edge_threshold_min``: absolute minimum contrast, skips darks;
    ``subpix``: amount of sub-pixel aliasing removal (0 = off, 1 = softest);
    ``steps``: the search step table (default preset 29, see ``FXAA_PRESETS``);
    ``luma_tmp``: optional (H, W) float32 scratch for the luma plane (allocated if None).
    Low-contrast pixels are copied unchanged; alpha is copied.
    """
    validate_image("src", src)
    validate_image("dst", dst, writeable=True)
    require_same_size("src", src, "dst", dst)
    require_distinct("src", src, "dst", dst)
    thr, thr_min, sub, st = check_quality_params(edge_threshold, edge_threshold_min, subpix, steps)
    luma = luma_buffer(src, luma_tmp)
    require_distinct("luma_tmp", luma, "dst", dst)
    _luma_kernel(src, luma)
    _fxaa_quality_kernel(src, luma, dst, thr, thr_min, sub, st, spread_stride(src.shape[0]))
    return dst


def fxaa_console(src, dst, luma_tmp=None):
    """The classic FXAA console shader (span max 8, reduce mul 1/8, reduce min 1/128) of
    ``src`` (H, W, 4) float32 into ``dst`` (same shape); returns ``dst``.

    ``luma_tmp``: optional (H, W) float32 scratch for the luma plane.  Pixels whose four
    diagonal neighbours give a zero blur direction are copied unchanged; alpha is copied.
    """
    validate_image("src", src)
    validate_image("dst", dst, writeable=True)
    require_same_size("src", src, "dst", dst)
    require_distinct("src", src, "dst", dst)
    luma = luma_buffer(src, luma_tmp)
    require_distinct("luma_tmp", luma, "dst", dst)
    _luma_kernel(src, luma)
    _fxaa_console_kernel(src, luma, dst, spread_stride(src.shape[0]))
    return dst
