"""Tests of softgfx.post: bloom blur, resampling, FXAA (quality and console), composite.

The references here are written independently of the kernels: numpy array code for the
blur, the resampling and the composite, and per-pixel transcriptions of FXAA 3.11's
quality path and of the classic console shader in their published structure (UV-style
positions, the nested search blocks, general bilinear fetches), evaluated with numpy
float32 scalars in the shaders' order of operations, so they can be compared bit for bit.
"""
import numpy as np
import pytest

from softgfx.post import (BLOOM_WEIGHTS, FXAA_PRESETS, QUALITY_STEPS, BloomChain, blur_pass,
                          composite_to_rgb8, compute_luma, downsample_box2, fxaa_composite,
                          fxaa_console, fxaa_quality, gaussian_blur, half_size, to_rgb8,
                          upsample_bilinear)

from conftest import run_python

f32 = np.float32
REFERENCE_WEIGHTS = [0.2270270270, 0.1945945946, 0.1216216216, 0.0540540541, 0.0162162162]


def rng_image(h, w, seed, scale=1.0):
    return (np.random.default_rng(seed).random((h, w, 4), dtype=np.float32) * f32(scale))


def grey(mask, lo=0.0, hi=1.0):
    """An RGBA image, colour lo where mask is False and hi where True, alpha 1."""
    img = np.empty(mask.shape + (4,), np.float32)
    img[..., :3] = np.where(mask, f32(hi), f32(lo))[..., None]
    img[..., 3] = 1
    return img


def staircase(h, w, slope, offset):
    """A hard black/white edge: white where the pixel centre lies below y = slope x + offset."""
    yy, xx = np.mgrid[0:h, 0:w]
    return grey((yy + 0.5) < slope * (xx + 0.5) + offset), (slope, offset)


def coverage(h, w, slope, offset, n=16):
    """The exact-ish fraction of each pixel below the line (n x n supersampling)."""
    yy, xx = np.mgrid[0:h * n, 0:w * n]
    inside = ((yy + 0.5) / n) < slope * ((xx + 0.5) / n) + offset
    return inside.reshape(h, n, w, n).mean(axis=(1, 3))


# ------------------------------------------------------------------------------------
# blur
# ------------------------------------------------------------------------------------

def kernel_1d(weights):
    w = np.asarray(weights, np.float64)
    return np.concatenate([w[:0:-1], w])


def ref_blur_pass(img, weights, axis):
    """numpy float32 reference of one pass (axis 1: horizontal, 0: vertical), edge clamp,
    in the documented order acc = w0 s0; acc = acc + wk (s-k + s+k)."""
    r = len(weights) - 1
    pad = [(0, 0)] * 3
    pad[axis] = (r, r)
    p = np.pad(img, pad, mode="edge")
    n = img.shape[axis]

    def shifted(k):
        return np.take(p, np.arange(r + k, r + k + n), axis=axis)

    acc = weights[0] * shifted(0)
    for k in range(1, r + 1):
        acc = acc + weights[k] * (shifted(-k) + shifted(k))
    return acc


def test_bloom_weights_are_the_reference_and_sum_to_one():
    assert BLOOM_WEIGHTS.dtype == np.float32
    assert np.array_equal(BLOOM_WEIGHTS, np.array(REFERENCE_WEIGHTS, np.float32))
    total = float(BLOOM_WEIGHTS[0]) + 2 * float(BLOOM_WEIGHTS[1:].astype(np.float64).sum())
    assert abs(total - 1.0) < 1e-7          # the 9-tap kernel
    assert kernel_1d(BLOOM_WEIGHTS).size == 9


def test_impulse_one_iteration_is_outer_product_of_weights():
    n = 41
    img = np.zeros((n, n, 4), np.float32)
    img[20, 20, :] = 1
    gaussian_blur(img, np.empty_like(img), iterations=1)
    k = kernel_1d(BLOOM_WEIGHTS)
    expect = np.zeros((n, n))
    expect[16:25, 16:25] = np.outer(k, k)
    for c in range(4):                       # all four channels are blurred, alpha too
        assert np.abs(img[..., c] - expect).max() < 2e-8


def test_impulse_three_iterations_is_kernel_convolved_three_times():
    n = 41
    img = np.zeros((n, n, 4), np.float32)
    img[20, 20, :3] = 1
    gaussian_blur(img, np.empty_like(img), iterations=3)
    k = kernel_1d(BLOOM_WEIGHTS)
    k3 = np.convolve(np.convolve(k, k), k)   # 25 taps
    expect = np.zeros((n, n))
    expect[8:33, 8:33] = np.outer(k3, k3)
    assert np.abs(img[..., 0] - expect).max() < 1e-7
    assert np.abs(img[..., 2] - expect).max() < 1e-7
    assert np.all(img[..., 3] == 0)
    assert abs(img[..., 0].astype(np.float64).sum() - 1.0) < 1e-5


@pytest.mark.parametrize("shape", [(37, 53), (9, 9), (5, 3), (1, 1), (2, 7), (12, 1)])
def test_blur_matches_numpy_reference_bit_for_bit(shape):
    img = rng_image(*shape, seed=3, scale=4.0)
    expect = img.copy()
    for _ in range(3):
        expect = ref_blur_pass(ref_blur_pass(expect, BLOOM_WEIGHTS, 1), BLOOM_WEIGHTS, 0)
    out = gaussian_blur(img, np.empty_like(img), iterations=3)
    assert out is img
    assert np.array_equal(img, expect)


def test_blur_pass_axes_and_custom_weights():
    img = rng_image(16, 21, seed=4)
    weights = np.array([0.4, 0.2, 0.1], np.float32)
    h = blur_pass(img, np.empty_like(img), True, weights)
    v = blur_pass(img, np.empty_like(img), False, weights)
    assert np.array_equal(h, ref_blur_pass(img, weights, 1))
    assert np.array_equal(v, ref_blur_pass(img, weights, 0))


def test_constant_image_stays_constant():
    # bound: 2 ulp of the constant after 3 iterations (6 passes); measured: at most 1 ulp,
    # the float32 weights sum to 1 + 3.7e-9
    rng = np.random.default_rng(5)
    for c in list(rng.random(6) * 10) + [1.0, 1e-3, 250.0]:
        c = f32(c)
        img = np.full((23, 31, 4), c, np.float32)
        gaussian_blur(img, np.empty_like(img), iterations=3)
        assert np.abs(img.astype(np.float64) - float(c)).max() <= 2 * np.spacing(c)


def test_borders_clamp_to_edge():
    w = BLOOM_WEIGHTS
    img = np.zeros((6, 20, 4), np.float32)
    img[:, 0, :] = 1                          # a bright left column
    out = blur_pass(img, np.empty_like(img), True)
    # at x = 0 the left taps all read the (bright) edge texel
    assert out[0, 0, 0] == pytest.approx(float(w[0] + w[1] + w[2] + w[3] + w[4]), abs=1e-7)
    assert out[0, 1, 0] == pytest.approx(float(w[1] + w[2] + w[3] + w[4]), abs=1e-7)
    assert out[0, 5, 0] == 0
    img = np.zeros((20, 6, 4), np.float32)
    img[19, :, :] = 1                         # a bright top row, vertical pass
    out = blur_pass(img, np.empty_like(img), False)
    assert out[19, 0, 1] == pytest.approx(float(w[0] + w[1] + w[2] + w[3] + w[4]), abs=1e-7)
    assert out[15, 0, 1] == pytest.approx(float(w[4]), abs=1e-8)
    assert out[14, 0, 1] == 0


def test_zero_iterations_is_identity():
    img = rng_image(8, 8, seed=6)
    before = img.copy()
    gaussian_blur(img, np.empty_like(img), iterations=0)
    assert np.array_equal(img, before)


# ------------------------------------------------------------------------------------
# resampling
# ------------------------------------------------------------------------------------

def ref_downsample(img):
    h, w = img.shape[:2]
    p = np.pad(img, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    a, b = p[0::2, 0::2], p[0::2, 1::2]
    c, d = p[1::2, 0::2], p[1::2, 1::2]
    return ((a + b) + (c + d)) * f32(0.25)


def ref_bilinear(src, dh, dw):
    """float64 GL linear filtering at destination pixel centres, CLAMP_TO_EDGE."""
    h, w = src.shape[:2]

    def axis(n_dst, n_src):
        u = (np.arange(n_dst) + 0.5) * (n_src / n_dst) - 0.5
        i0 = np.floor(u).astype(int)
        f = u - i0
        return np.clip(i0, 0, n_src - 1), np.clip(i0 + 1, 0, n_src - 1), f

    y0, y1, fy = axis(dh, h)
    x0, x1, fx = axis(dw, w)
    s = src.astype(np.float64)
    fx = fx[None, :, None]
    fy = fy[:, None, None]
    top = s[y0][:, x0] * (1 - fx) + s[y0][:, x1] * fx
    bot = s[y1][:, x0] * (1 - fx) + s[y1][:, x1] * fx
    return top * (1 - fy) + bot * fy


@pytest.mark.parametrize("shape", [(8, 10), (7, 9), (1, 1), (1, 6), (5, 1)])
def test_downsample_box2(shape):
    img = rng_image(*shape, seed=7, scale=3.0)
    dst = np.empty(half_size(*shape) + (4,), np.float32)
    downsample_box2(img, dst)
    assert np.array_equal(dst, ref_downsample(img))
    if shape == (7, 9):                       # the odd last column averages the edge with itself
        assert dst[0, 4, 0] == pytest.approx((img[0, 8, 0] + img[1, 8, 0]) / 2, rel=1e-6)


@pytest.mark.parametrize("src_shape,dst_shape", [((4, 5), (8, 10)), ((3, 7), (12, 28)),
                                                 ((10, 10), (10, 10)), ((6, 9), (4, 5)),
                                                 ((1, 1), (3, 4))])
def test_upsample_bilinear_matches_gl_filtering(src_shape, dst_shape):
    src = rng_image(*src_shape, seed=8, scale=2.0)
    dst = np.empty(dst_shape + (4,), np.float32)
    upsample_bilinear(src, dst)
    assert np.abs(dst - ref_bilinear(src, *dst_shape)).max() < 2e-6
    if src_shape == dst_shape:
        assert np.array_equal(dst, src)


def test_upsample_2x_weights_and_clamp():
    src = np.zeros((1, 2, 4), np.float32)
    src[0, 1] = 1
    dst = np.empty((2, 4, 4), np.float32)
    upsample_bilinear(src, dst)
    # centres at u = -0.25 (clamped: texel 0), 0.25, 0.75, 1.25 (clamped: texel 1)
    assert np.allclose(dst[0, :, 0], [0.0, 0.25, 0.75, 1.0], atol=1e-7)
    assert np.array_equal(dst[0], dst[1])


def test_bloom_chain_levels():
    bright = rng_image(21, 30, seed=9)
    for levels, size in ((0, (21, 30)), (1, (11, 15)), (2, (6, 8))):
        chain = BloomChain(21, 30, levels=levels, iterations=2)
        src = bright.copy()
        out = chain.run(src)
        assert out.shape[:2] == size == chain.output_size
        expect = bright.copy()
        for _ in range(levels):
            expect = ref_downsample(expect)
        for _ in range(2):
            expect = ref_blur_pass(ref_blur_pass(expect, BLOOM_WEIGHTS, 1), BLOOM_WEIGHTS, 0)
        assert np.array_equal(out[..., :3], expect[..., :3])
        assert not out[..., 3].view(np.uint32).any()   # the glow's alpha is +0.0
        if levels:
            assert np.array_equal(src, bright)   # the input is left alone


def sparse_image(h, w, seed):
    """Mostly +0.0, a few glowing blobs, some -0.0 and an opaque alpha on half the rows."""
    rng = np.random.default_rng(seed)
    img = np.zeros((h, w, 4), np.float32)
    for _ in range(3):
        y, x = rng.integers(0, h), rng.integers(0, w)
        img[max(y - 2, 0):y + 3, max(x - 3, 0):x + 4, :3] = rng.random(3, dtype=np.float32) * 2
    img[rng.integers(0, h, 5), rng.integers(0, w, 5), 1] = np.float32(-0.0)
    img[::2, :, 3] = 1.0
    img[0, w - 1, 0] = 0.5   # a corner, to exercise the clamped borders
    return img


@pytest.mark.parametrize("shape", [(37, 53), (9, 6), (1, 1), (5, 40)])
def test_zero_span_blur_is_bit_identical(shape):
    h, w = shape
    img = sparse_image(h, w, seed=h * w)
    got = img.copy()
    gaussian_blur(got, np.full_like(img, np.nan), iterations=3)   # scratch of unknown contents
    expect = img.copy()
    for _ in range(3):
        expect = ref_blur_pass(ref_blur_pass(expect, BLOOM_WEIGHTS, 1), BLOOM_WEIGHTS, 0)
    assert np.array_equal(got.view(np.uint32), expect.view(np.uint32))


def test_blur_rows_are_split_into_runs_of_about_equal_work():
    from softgfx.post.blur import ROW_COST, ROW_RUNS, _balanced_row_runs
    rng = np.random.default_rng(3)

    def spans_of(widths):
        s = np.zeros((len(widths), 2), np.int64)
        s[:, 0] = 5
        s[:, 1] = 5 + np.asarray(widths, np.int64)
        return s

    cases = [rng.integers(0, 300, 453), np.zeros(453, np.int64), np.r_[np.zeros(400, np.int64), np.full(53, 800)],
             [0] * 200 + [5000] + [0] * 200, rng.integers(0, 9, 7), [3], []]
    for widths in cases:
        src = spans_of(widths)
        dst = spans_of(rng.integers(0, 50, len(src)))
        bounds = _balanced_row_runs(src, dst)
        work = (src[:, 1] - src[:, 0]) + (dst[:, 1] - dst[:, 0]) + ROW_COST
        assert bounds.shape == (ROW_RUNS + 1,) and bounds[0] == 0 and bounds[-1] == len(src)
        assert np.all(np.diff(bounds) >= 0)
        if len(src):
            per_run = [work[a:b].sum() for a, b in zip(bounds[:-1], bounds[1:])]
            assert max(per_run) <= work.sum() / ROW_RUNS + work.max()


def test_blur_of_glow_in_a_few_rows_is_bit_identical():
    """Glow in one band of a tall image: the runs of rows the passes split by work are uneven."""
    h, w = 160, 48
    img = np.zeros((h, w, 4), np.float32)
    img[120:131, 10:30] = sparse_image(11, 20, seed=8)
    got = img.copy()
    gaussian_blur(got, np.full_like(img, np.nan), iterations=3)
    expect = img.copy()
    for _ in range(3):
        expect = ref_blur_pass(ref_blur_pass(expect, BLOOM_WEIGHTS, 1), BLOOM_WEIGHTS, 0)
    assert np.array_equal(got.view(np.uint32), expect.view(np.uint32))


BLUR_BOUNDS_SCRIPT = r"""
import numpy as np
from softgfx.blocks import BLOCK
from softgfx.post import BloomChain, gaussian_blur
rng = np.random.default_rng(77)
for case in range(40):
    h, w = int(rng.integers(1, 90)), int(rng.integers(1, 60))
    img = np.zeros((h, w, 4), np.float32)
    for _ in range(int(rng.integers(0, 4))):   # a few glowing boxes, some touching the borders
        y0, x0 = int(rng.integers(0, h)), int(rng.integers(0, w))
        img[y0:y0 + int(rng.integers(1, 12)), x0:x0 + int(rng.integers(1, 12))] = rng.random(4)
    gaussian_blur(img.copy(), np.full_like(img, np.nan), iterations=int(rng.integers(1, 4)))
    chain = BloomChain(h, w, levels=int(rng.integers(0, 3)), iterations=int(rng.integers(1, 4)))
    for step in range(3):
        rows = (rng.random(h) < 0.3).astype(np.uint8)
        img[rows.astype(bool)] *= np.float32(0.5)
        chain.run(img, keep_input=True, changed_rows=rows if step else None)
    blocks = np.ones((-(-h // BLOCK), -(-w // BLOCK)), np.uint8)
    chain.run(img, keep_input=True, changed_blocks=blocks)
print("ok")
"""


@pytest.mark.slow
def test_blur_under_numba_boundscheck():
    """Random sizes and glow, with every bounds check on (a separate cache: checked code)."""
    import tempfile
    with tempfile.TemporaryDirectory() as cache:
        out = run_python(BLUR_BOUNDS_SCRIPT, env={"NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": cache}, timeout=900)
    assert out.startswith("ok")


def test_bloom_chain_keeps_its_scratch_spans_across_runs():
    h, w = 41, 67
    chain = BloomChain(h, w, levels=0, iterations=3)
    for seed in (1, 2, 3, 3, 4):   # each run clears what the last one left in the scratch image
        img = sparse_image(h, w, seed)
        out = chain.run(img.copy())
        expect = img.copy()
        for _ in range(3):
            expect = ref_blur_pass(ref_blur_pass(expect, BLOOM_WEIGHTS, 1), BLOOM_WEIGHTS, 0)
        assert np.array_equal(out[..., :3].view(np.uint32), expect[..., :3].view(np.uint32)), seed
        assert not out[..., 3].view(np.uint32).any()


def test_bloom_chain_rescans_only_the_rows_it_is_told_changed():
    h, w = 41, 67
    told, full = BloomChain(h, w, levels=0, iterations=3), BloomChain(h, w, levels=0, iterations=3)
    img = sparse_image(h, w, 5)
    rng = np.random.default_rng(9)
    for step in range(6):
        rows = np.zeros(h, np.uint8)
        if step:   # change a band of rows (glow appears, moves or goes), and say which
            y0 = int(rng.integers(0, h - 6))
            rows[y0:y0 + 6] = 1
            img[y0:y0 + 6] = sparse_image(h, w, 10 + step)[y0:y0 + 6]
        got = told.run(img, keep_input=True, changed_rows=rows if step else None)
        expect = full.run(img, keep_input=True)
        assert np.array_equal(got.view(np.uint32), expect.view(np.uint32)), step
    # rows said unchanged are not looked at: glow the caller kept quiet about is missed
    dark = int(np.flatnonzero(~img[..., :3].view(np.uint32).any(axis=(1, 2)))[0])
    img[dark, w // 2, :3] = 4.0
    stale = told.run(img, keep_input=True, changed_rows=np.zeros(h, np.uint8))
    assert not np.array_equal(stale.view(np.uint32), full.run(img, keep_input=True).view(np.uint32))
    with pytest.raises(ValueError, match="one entry per row"):
        told.run(img, keep_input=True, changed_rows=np.zeros(h + 1, np.uint8))


def test_bloom_chain_rescans_only_the_blocks_it_is_told_changed():
    """changed_blocks: glow appears, moves and goes inside a few 8x8 blocks (sizes that are not
    multiples of 8); the result is the same as a chain that scans everything every time."""
    from softgfx.blocks import BLOCK
    from softgfx.post.blur import span_blocks
    h, w = 43, 69
    told, full = BloomChain(h, w, levels=0, iterations=3), BloomChain(h, w, levels=0, iterations=3)
    img = sparse_image(h, w, 5)
    rng = np.random.default_rng(19)
    for step in range(12):
        blocks = np.zeros(span_blocks(h, w), np.uint8)
        if step:
            for _ in range(int(rng.integers(1, 4))):
                by, bx = int(rng.integers(0, blocks.shape[0])), int(rng.integers(0, blocks.shape[1]))
                blocks[by, bx] = 1
                y0, x0 = by * BLOCK, bx * BLOCK
                piece = img[y0:y0 + BLOCK, x0:x0 + BLOCK]
                piece[...] = sparse_image(h, w, 30 + step)[y0:y0 + BLOCK, x0:x0 + BLOCK] \
                    if step % 3 else 0.0   # new glow, or the block goes dark
        got = told.run(img, keep_input=True, changed_blocks=blocks if step else None)
        expect = full.run(img, keep_input=True)
        assert np.array_equal(got.view(np.uint32), expect.view(np.uint32)), step
    with pytest.raises(ValueError, match="one entry per 8x8-pixel block"):
        told.run(img, keep_input=True, changed_blocks=np.zeros((h, w), np.uint8))
    with pytest.raises(ValueError, match="not both"):
        told.run(img, keep_input=True, changed_rows=np.zeros(h, np.uint8), changed_blocks=blocks)


@pytest.mark.parametrize("size", [(1, 1), (8, 8), (17, 30), (40, 801)])
def test_block_row_spans_match_a_scan_of_every_row(size):
    """block_row_spans, fed random blocks to rescan after random changes there, keeps the same
    spans as row_spans scanning every row (R, G, B; an alpha-only pixel is not glow)."""
    from softgfx.post.blur import block_row_spans, row_spans, span_blocks, _empty_pieces
    h, w = size
    rng = np.random.default_rng(h * 1000 + w)
    img = np.zeros((h, w, 4), np.float32)
    spans = np.empty((h, 2), np.int64)
    pieces = _empty_pieces(h, w)
    every = np.ones(span_blocks(h, w), np.uint8)
    for step in range(20):
        blocks = every if step == 0 else (rng.random(span_blocks(h, w)) < 0.3).astype(np.uint8)
        for by, bx in zip(*np.nonzero(blocks)):
            part = img[8 * by:8 * by + 8, 8 * bx:8 * bx + 8]
            part[...] = np.where(rng.random(part.shape) < rng.choice([0.0, 0.05, 0.5]), np.float32(1.5), np.float32(0.0))
            if rng.random() < 0.3:
                part[..., 3] = 1.0
        block_row_spans(img.reshape(h, 4 * w).view(np.uint32), w, spans, pieces[0], pieces[1], blocks, 1)
        expect = np.empty((h, 2), np.int64)
        row_spans(img.reshape(h, 4 * w).view(np.uint32), w, False, expect, np.ones(h, np.uint8), 1)
        assert np.array_equal(spans, expect), step


# ------------------------------------------------------------------------------------
# FXAA references (transcriptions of the published shaders, float32 scalars)
# ------------------------------------------------------------------------------------

def ref_luma(img):
    c = img[..., :3]
    c = np.where(c > 0, c, f32(0))           # NaN -> 0
    c = np.where(c < 1, c, f32(1)).astype(np.float32)
    return (f32(0.299) * c[..., 0] + f32(0.587) * c[..., 1]) + f32(0.114) * c[..., 2]


def gl_fetch(tex, u, v):
    """GL linear fetch at texel coordinates (u, v) (texel centres at integers), clamp."""
    h, w = tex.shape[:2]
    fu, fv = np.floor(u), np.floor(v)
    fx, fy = f32(u - fu), f32(v - fv)
    x0, y0 = int(fu), int(fv)
    xa, xb = min(max(x0, 0), w - 1), min(max(x0 + 1, 0), w - 1)
    ya, yb = min(max(y0, 0), h - 1), min(max(y0 + 1, 0), h - 1)
    gx, gy = f32(1) - fx, f32(1) - fy
    return (tex[ya, xa] * gx + tex[ya, xb] * fx) * gy + (tex[yb, xa] * gx + tex[yb, xb] * fx) * fy


def ref_fxaa_quality(img, thr=1 / 8, thr_min=1 / 24, subpix=0.75, steps=QUALITY_STEPS):
    """FXAA 3.11 quality, pixel by pixel, as the published FxaaPixelShader is laid out."""
    thr, thr_min, subpix = f32(thr), f32(thr_min), f32(subpix)
    steps = [f32(s) for s in steps]
    L = ref_luma(img)
    h, w = L.shape
    out = img.copy()

    def lu(x, y):
        return L[min(max(y, 0), h - 1), min(max(x, 0), w - 1)]

    for y in range(h):
        for x in range(w):
            m, n, s, we, e = lu(x, y), lu(x, y - 1), lu(x, y + 1), lu(x - 1, y), lu(x + 1, y)
            range_max = max(max(n, we), max(e, max(s, m)))
            range_min = min(min(n, we), min(e, min(s, m)))
            rng = range_max - range_min
            if rng < max(thr_min, range_max * thr):
                continue
            nw, se, ne, sw = lu(x - 1, y - 1), lu(x + 1, y + 1), lu(x + 1, y - 1), lu(x - 1, y + 1)
            ns, wee = n + s, we + e
            rcp_range = f32(1) / rng
            nswe = ns + wee
            h1 = f32(-2) * m + ns
            v1 = f32(-2) * m + wee
            nese, nwne = ne + se, nw + ne
            h2 = f32(-2) * e + nese
            v2 = f32(-2) * n + nwne
            nwsw, swse = nw + sw, sw + se
            h4 = abs(h1) * f32(2) + abs(h2)
            v4 = abs(v1) * f32(2) + abs(v2)
            h3 = f32(-2) * we + nwsw
            v3 = f32(-2) * s + swse
            edge_h = abs(h3) + h4
            edge_v = abs(v3) + v4
            nwswnese = nwsw + nese
            horz = edge_h >= edge_v
            sub_a = nswe * f32(2) + nwswnese
            if not horz:
                n, s = we, e
            sub_b = sub_a * f32(1 / 12) - m
            grad_n, grad_s = n - m, s - m
            lum_nn, lum_ss = n + m, s + m
            pair_n = abs(grad_n) >= abs(grad_s)
            gradient = max(abs(grad_n), abs(grad_s))
            sign = -1 if pair_n else 1
            sub_c = min(f32(1), max(f32(0), abs(sub_b) * rcp_range))
            pos_b = [f32(x), f32(y)]
            off = (f32(1), f32(0)) if horz else (f32(0), f32(1))
            if horz:
                pos_b[1] += f32(sign * 0.5)
            else:
                pos_b[0] += f32(sign * 0.5)
            pos_n = [pos_b[0] - off[0] * steps[0], pos_b[1] - off[1] * steps[0]]
            pos_p = [pos_b[0] + off[0] * steps[0], pos_b[1] + off[1] * steps[0]]
            sub_d = f32(-2) * sub_c + f32(3)
            end_n = gl_fetch(L, *pos_n)
            sub_e = sub_c * sub_c
            end_p = gl_fetch(L, *pos_p)
            if not pair_n:
                lum_nn = lum_ss
            gradient_scaled = gradient * f32(0.25)
            lum_mm = m - lum_nn * f32(0.5)
            sub_f = sub_d * sub_e
            m_lt_zero = lum_mm < 0
            end_n = end_n - lum_nn * f32(0.5)
            end_p = end_p - lum_nn * f32(0.5)
            done_n = abs(end_n) >= gradient_scaled
            done_p = abs(end_p) >= gradient_scaled
            # the nested blocks: advance by P1; then (fetch, test, advance by Pk) for k >= 2
            for k in range(1, len(steps)):
                if k >= 2:
                    if not (not done_n or not done_p):
                        break
                    if not done_n:
                        end_n = gl_fetch(L, *pos_n) - lum_nn * f32(0.5)
                    if not done_p:
                        end_p = gl_fetch(L, *pos_p) - lum_nn * f32(0.5)
                    done_n = abs(end_n) >= gradient_scaled
                    done_p = abs(end_p) >= gradient_scaled
                if not done_n:
                    pos_n = [pos_n[0] - off[0] * steps[k], pos_n[1] - off[1] * steps[k]]
                if not done_p:
                    pos_p = [pos_p[0] + off[0] * steps[k], pos_p[1] + off[1] * steps[k]]
            dst_n = f32(x) - pos_n[0] if horz else f32(y) - pos_n[1]
            dst_p = pos_p[0] - f32(x) if horz else pos_p[1] - f32(y)
            good_n = (end_n < 0) != m_lt_zero
            span = dst_p + dst_n
            good_p = (end_p < 0) != m_lt_zero
            span_rcp = f32(1) / span
            direction_n = dst_n < dst_p
            dst = min(dst_n, dst_p)
            good = good_n if direction_n else good_p
            sub_g = sub_f * sub_f
            pixel_offset = dst * (-span_rcp) + f32(0.5)
            sub_h = sub_g * subpix
            offset = max(pixel_offset if good else f32(0), sub_h)
            # the re-sample at posM + offset toward the pair blends the two texels
            if horz:
                py, px = min(max(y + sign, 0), h - 1), x
            else:
                py, px = y, min(max(x + sign, 0), w - 1)
            out[y, x, :3] = img[y, x, :3] * (f32(1) - offset) + img[py, px, :3] * offset
    return out


def ref_fxaa_console(img):
    """The classic console shader (span max 8, reduce mul 1/8, reduce min 1/128)."""
    L = ref_luma(img)
    h, w = L.shape
    out = img.copy()
    rgb = np.ascontiguousarray(img[..., :3])
    third, two_thirds = f32(f32(1 / 3) - f32(0.5)), f32(f32(2 / 3) - f32(0.5))

    def lu(x, y):
        return L[min(max(y, 0), h - 1), min(max(x, 0), w - 1)]

    def luma_of(c):
        c = np.where(c > 0, c, f32(0))
        c = np.where(c < 1, c, f32(1)).astype(np.float32)
        return (f32(0.299) * c[0] + f32(0.587) * c[1]) + f32(0.114) * c[2]

    for y in range(h):
        for x in range(w):
            nw, ne, sw, se = lu(x - 1, y - 1), lu(x + 1, y - 1), lu(x - 1, y + 1), lu(x + 1, y + 1)
            m = lu(x, y)
            dx = -((nw + ne) - (sw + se))
            dy = (nw + sw) - (ne + se)
            reduce = max((nw + ne + sw + se) * f32(0.25 / 8), f32(1 / 128))
            rcp = f32(1) / (min(abs(dx), abs(dy)) + reduce)
            dx = min(f32(8), max(f32(-8), dx * rcp))
            dy = min(f32(8), max(f32(-8), dy * rcp))
            u, v = f32(x), f32(y)
            a = f32(0.5) * (gl_fetch(rgb, u + dx * third, v + dy * third)
                            + gl_fetch(rgb, u + dx * two_thirds, v + dy * two_thirds))
            b = a * f32(0.5) + f32(0.25) * (gl_fetch(rgb, u + dx * f32(-0.5), v + dy * f32(-0.5))
                                            + gl_fetch(rgb, u + dx * f32(0.5), v + dy * f32(0.5)))
            lmin = min(m, min(min(nw, ne), min(sw, se)))
            lmax = max(m, max(max(nw, ne), max(sw, se)))
            lb = luma_of(b)
            out[y, x, :3] = a if (lb < lmin or lb > lmax) else b
    return out


def fxaa_test_images():
    rng = np.random.default_rng(11)
    yield "staircase", staircase(20, 26, 0.3, 4.0)[0]
    yield "steep", staircase(18, 14, 2.7, -3.0)[0]
    yield "binary", grey(rng.random((17, 23)) > 0.6)
    levels = rng.integers(0, 3, (19, 21)).astype(np.float32) * f32(0.5)
    img = np.repeat(levels[..., None], 4, axis=2)
    img[..., 0] *= f32(3.0)                   # HDR red, clamped in the luma
    yield "levels", img
    blocks = np.kron(rng.random((5, 6)), np.ones((4, 4))).astype(np.float32)
    yield "blocks", np.repeat(blocks[..., None], 4, axis=2) * f32(1.3)
    yield "noise", rng_image(13, 15, seed=12, scale=1.2)
    rects = np.zeros((24, 30), bool)
    for _ in range(9):                        # bars and bumps: edge ends of either sign
        y0, x0 = rng.integers(0, 22), rng.integers(0, 27)
        rects[y0:y0 + rng.integers(1, 4), x0:x0 + rng.integers(2, 9)] ^= True
    yield "rects", grey(rects)


def early_exit_mask(img, thr=1 / 8, thr_min=1 / 24):
    L = np.pad(ref_luma(img), 1, mode="edge")
    st = np.stack([L[1:-1, 1:-1], L[:-2, 1:-1], L[2:, 1:-1], L[1:-1, :-2], L[1:-1, 2:]])
    mx, mn = st.max(0), st.min(0)
    return (mx - mn) < np.maximum(f32(thr_min), mx * f32(thr))


# ------------------------------------------------------------------------------------
# FXAA tests
# ------------------------------------------------------------------------------------

def test_compute_luma_matches_reference_and_clamps():
    img = rng_image(9, 11, seed=13, scale=2.0) - f32(0.3)
    img[0, 0, 0] = np.nan
    luma = compute_luma(img, np.empty((9, 11), np.float32))
    assert np.array_equal(luma, ref_luma(img))
    assert luma.min() >= 0 and luma.max() <= 1
    white = np.ones((1, 1, 4), np.float32) * 5
    assert compute_luma(white, np.empty((1, 1), np.float32))[0, 0] == 1.0


@pytest.mark.parametrize("name,img", list(fxaa_test_images()))
def test_fxaa_quality_matches_reference_transcription(name, img):
    out = fxaa_quality(img, np.empty_like(img))
    assert np.array_equal(out, ref_fxaa_quality(img)), name


def test_fxaa_quality_other_presets_and_knobs_match_reference():
    img = staircase(21, 40, 0.12, 7.0)[0]
    for preset in (10, 12, 39):
        out = fxaa_quality(img, np.empty_like(img), steps=FXAA_PRESETS[preset])
        assert np.array_equal(out, ref_fxaa_quality(img, steps=FXAA_PRESETS[preset])), preset
    # steps 20 px long, beyond the reach of the searches: the last step is an estimate
    img = staircase(8, 90, 0.05, 2.0)[0]
    for steps in (FXAA_PRESETS[10], FXAA_PRESETS[29], [1.0]):
        out = fxaa_quality(img, np.empty_like(img), steps=steps)
        assert np.array_equal(out, ref_fxaa_quality(img, steps=steps)), steps
    out = fxaa_quality(img, np.empty_like(img), edge_threshold=0.25, edge_threshold_min=0.1,
                       subpix=0.3)
    assert np.array_equal(out, ref_fxaa_quality(img, 0.25, 0.1, 0.3))


@pytest.mark.parametrize("name,img", list(fxaa_test_images()))
def test_fxaa_console_matches_reference_transcription(name, img):
    out = fxaa_console(img, np.empty_like(img))
    assert np.array_equal(out, ref_fxaa_console(img)), name


@pytest.mark.parametrize("slope,offset", [(0.3, 5.0), (0.13, 9.0), (0.7, 2.0), (1.0, 0.5),
                                          (3.1, -40.0)])
def test_fxaa_quality_staircase(slope, offset):
    h, w = 40, 48
    img, _ = staircase(h, w, slope, offset)
    out = fxaa_quality(img, np.empty_like(img))
    flat = early_exit_mask(img)
    # flat pixels are copied bit for bit (alpha everywhere)
    assert np.array_equal(out[flat], img[flat])
    assert np.array_equal(out[..., 3], img[..., 3])
    changed = np.any(out != img, axis=2)
    assert changed.sum() >= 0.5 * min(h, w)          # the edge is worked on ...
    assert not np.any(changed & flat)
    vals = out[changed][:, :3]
    assert np.all((vals > 0) & (vals < 1))           # ... and becomes intermediate greys
    assert np.all(out[..., 0] == out[..., 1])        # grey stays grey
    # and is closer to the true coverage of the pixels than the aliased input
    cov = coverage(h, w, slope, offset)
    band = (cov > 0) & (cov < 1) | changed
    err_in = np.abs(img[..., 0] - cov)[band].mean()
    err_out = np.abs(out[..., 0] - cov)[band].mean()
    assert err_out < 0.8 * err_in, (err_in, err_out)


@pytest.mark.parametrize("slope,offset,improves", [(0.13, 9.0, True), (0.05, 12.0, True),
                                                   (0.7, 2.0, True), (1.0, 0.5, True),
                                                   (0.3, 5.0, False), (3.1, -40.0, False)])
def test_fxaa_console_staircase(slope, offset, improves):
    # The console shader blurs along the edge over a span that grows to 8 px as the edge
    # nears an axis; that matches shallow staircases and 45 degrees, but over-blurs the
    # 3-pixel steps of medium slopes (measured: error x1.36 at slopes 0.3 and 3.1).
    h, w = 40, 48
    img, _ = staircase(h, w, slope, offset)
    out = fxaa_console(img, np.empty_like(img))
    # pixels whose four diagonal neighbours are equal have a zero direction: unchanged
    L = np.pad(ref_luma(img), 1, mode="edge")
    same = ((L[:-2, :-2] == L[:-2, 2:]) & (L[:-2, :-2] == L[2:, :-2]) & (L[:-2, :-2] == L[2:, 2:]))
    assert np.array_equal(out[same], img[same])
    changed = np.any(out != img, axis=2)
    assert changed.sum() >= 0.5 * min(h, w)
    vals = out[changed][:, :3]
    assert np.all((vals > 0) & (vals < 1))
    cov = coverage(h, w, slope, offset)
    band = (cov > 0) & (cov < 1) | changed
    err_in = np.abs(img[..., 0] - cov)[band].mean()
    err_out = np.abs(out[..., 0] - cov)[band].mean()
    if improves:
        assert err_out < 0.8 * err_in, (err_in, err_out)
    # blurring along the edge keeps the amount of white (to a pixel or so along 48 columns)
    assert abs(out[..., 0].sum() - img[..., 0].sum()) < 1.5


def expected_straight_edge_blend():
    """FXAA's sub-pixel blend next to a pixel-aligned straight edge (float64): the 3x3
    low-pass is 1/3 away from the centre over a contrast of 1, so c = 1/3 and the blend
    weight is ((3 - 2c) c^2)^2 * subpix; the edge search finds no end (offset 0)."""
    c = 1.0 / 3.0
    return ((3 - 2 * c) * c * c) ** 2 * 0.75


@pytest.mark.parametrize("vertical", [True, False])
def test_fxaa_quality_pixel_aligned_straight_edge(vertical):
    h, w = 24, 30
    yy, xx = np.mgrid[0:h, 0:w]
    mask = (xx >= 13) if vertical else (yy >= 9)
    img = grey(mask)
    out = fxaa_quality(img, np.empty_like(img))
    blend = expected_straight_edge_blend()
    dark = (xx == 12) if vertical else (yy == 8)
    bright = (xx == 13) if vertical else (yy == 9)
    assert np.allclose(out[dark][:, :3], blend, atol=1e-6)
    assert np.allclose(out[bright][:, :3], 1 - blend, atol=1e-6)
    rest = ~(dark | bright)
    assert np.array_equal(out[rest], img[rest])
    # without the sub-pixel term the search alone leaves the edge as it is (up to the
    # rounding of 0.5 - dst / span, 3e-8)
    out0 = fxaa_quality(img, np.empty_like(img), subpix=0.0)
    assert np.abs(out0 - img).max() < 1e-7


@pytest.mark.parametrize("vertical", [True, False])
def test_fxaa_console_pixel_aligned_straight_edge(vertical):
    # the blur direction runs along the edge, so the taps read the same colours
    h, w = 24, 30
    yy, xx = np.mgrid[0:h, 0:w]
    img = grey((xx >= 13) if vertical else (yy >= 9))
    out = fxaa_console(img, np.empty_like(img))
    assert np.abs(out - img).max() < 1e-6
    assert np.array_equal(out[img[..., 0] == 0], img[img[..., 0] == 0])


def test_fxaa_flat_regions_bit_identical_with_hdr_colours():
    img = np.empty((30, 40, 4), np.float32)
    img[:, :20] = (0.3, 2.5, 0.1, 0.7)
    img[:, 20:] = (0.02, 0.01, 0.03, 0.2)
    for fn in (fxaa_quality, fxaa_console):
        out = fn(img, np.empty_like(img))
        far = np.ones((30, 40), bool)
        far[:, 18:22] = False
        assert np.array_equal(out[far], img[far]), fn.__name__


def test_row_order_visits_every_row_once():
    from softgfx.work_order import spread_stride
    for h in list(range(1, 80)) + [453, 583, 648, 1080]:
        s = spread_stride(h)
        assert sorted((i * s) % h for i in range(h)) == list(range(h))


def test_fxaa_luma_tmp_is_reused_and_filled():
    img = staircase(16, 16, 0.4, 3.0)[0]
    luma = np.full((16, 16), -1, np.float32)
    a = fxaa_quality(img, np.empty_like(img), luma_tmp=luma)
    assert np.array_equal(luma, ref_luma(img))
    assert np.array_equal(a, fxaa_quality(img, np.empty_like(img)))
    b = fxaa_console(img, np.empty_like(img), luma_tmp=luma)
    assert np.array_equal(b, fxaa_console(img, np.empty_like(img)))


# ------------------------------------------------------------------------------------
# composite
# ------------------------------------------------------------------------------------

def ref_to8(v):
    v = np.where(v > 0, v, f32(0))
    v = np.where(v < 1, v, f32(1)).astype(np.float32)
    return np.floor(v * f32(255) + f32(0.5)).astype(np.uint8)


def test_to_rgb8_rounding_clamping_and_flip():
    vals = np.array([-1, 0, 0.5 / 255 - 1e-4, 0.5 / 255 + 1e-4, 1 / 255, 0.5, 127.6 / 255,
                     0.999, 1, 1.5, np.inf, -np.inf, np.nan, 254.49 / 255, 254.51 / 255, 3e-8],
                    np.float32)
    color = np.zeros((2, vals.size, 4), np.float32)
    color[0, :, 0] = vals                    # bottom row (GL row 0)
    color[1, :, 1] = vals                    # top row
    out = to_rgb8(color)
    assert out.dtype == np.uint8 and out.shape == (2, vals.size, 3)
    expect = np.array([0, 0, 0, 1, 1, 128, 128, 255, 255, 255, 255, 0, 0, 254, 255, 0], np.uint8)
    assert np.array_equal(ref_to8(vals), expect)
    assert np.array_equal(out[1, :, 0], expect)   # GL row 0 is the bottom of the image
    assert np.array_equal(out[0, :, 1], expect)
    assert np.all(out[1, :, 1] == 0) and np.all(out[0, :, 0] == 0)


def test_composite_matches_reference():
    h, w = 13, 17
    color = rng_image(h, w, seed=20, scale=1.3)
    bloom = rng_image(h, w, seed=21, scale=0.5)
    vig = rng_image(h, w, seed=22)
    out = np.empty((h, w, 3), np.uint8)
    composite_to_rgb8(color, bloom, vig, 0.6, out)
    v = (color[..., :3] + bloom[..., :3]) + (vig[..., :3] * vig[..., 3:4]) * f32(0.6)
    assert np.array_equal(out, ref_to8(v)[::-1])
    composite_to_rgb8(color, None, vig, 0.6, out)
    v = color[..., :3] + (vig[..., :3] * vig[..., 3:4]) * f32(0.6)
    assert np.array_equal(out, ref_to8(v)[::-1])
    composite_to_rgb8(color, bloom, None, 0.6, out)
    assert np.array_equal(out, ref_to8(color[..., :3] + bloom[..., :3])[::-1])
    composite_to_rgb8(color, np.zeros((0, 0, 4), np.float32), None, 0.0, out)
    assert np.array_equal(out, to_rgb8(color))


def test_composite_red_vignette_flash():
    color = np.full((4, 4, 4), 0.2, np.float32)
    vig = np.zeros((4, 4, 4), np.float32)
    vig[..., 0] = 1
    vig[..., 3] = 0.5
    out = np.empty((4, 4, 3), np.uint8)
    composite_to_rgb8(color, None, vig, 0.8, out)    # 0.2 + 1 * 0.5 * 0.8 = 0.6 -> 153
    assert np.all(out[..., 0] == 153) and np.all(out[..., 1] == 51) and np.all(out[..., 2] == 51)
    composite_to_rgb8(color, None, vig, 0.0, out)
    assert np.all(out == 51)


@pytest.mark.parametrize("bloom_shape", [(7, 9), (4, 5), (14, 17), (1, 1), (20, 40)])
def test_low_resolution_bloom_is_sampled_like_upsample_bilinear(bloom_shape):
    h, w = 14, 17
    color = rng_image(h, w, seed=23, scale=0.8)
    bloom = rng_image(*bloom_shape, seed=24, scale=0.6)
    vig = rng_image(h, w, seed=30)
    up = upsample_bilinear(bloom, np.empty((h, w, 4), np.float32))
    for vignette in (None, vig):
        a = composite_to_rgb8(color, bloom, vignette, 0.9, np.empty((h, w, 3), np.uint8))
        b = composite_to_rgb8(color, up, vignette, 0.9, np.empty((h, w, 3), np.uint8))
        assert np.array_equal(a, b)
    v = (color[..., :3] + up[..., :3]) + (vig[..., :3] * vig[..., 3:4]) * f32(0.9)
    assert np.array_equal(a, ref_to8(v)[::-1])


def scene_image(h, w, seed):
    """Hard-edged discs with HDR colours and a noisy patch: plenty of edges for FXAA."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    img = np.zeros((h, w, 4), np.float32)
    img[..., :3] = 0.05
    img[..., 3] = 1
    for _ in range(6):
        cx, cy, r = rng.random() * w, rng.random() * h, 3 + rng.random() * h / 3
        m = (xx - cx) ** 2 + (yy - cy) ** 2 < r * r
        img[m, :3] = rng.random(3) * 2.5
    img[: h // 4, : w // 4, :3] = rng.random((h // 4, w // 4, 3))
    return img


@pytest.mark.parametrize("quality", [True, False])
def test_fused_fxaa_composite_equals_fxaa_then_composite(quality):
    h, w = 45, 61
    color = scene_image(h, w, seed=25)
    vig = rng_image(h, w, seed=26)
    fxaa = fxaa_quality if quality else fxaa_console
    for bloom in (None, rng_image(h, w, seed=27, scale=0.4), rng_image(23, 31, seed=28),
                  rng_image(12, 16, seed=29, scale=2)):
        for vignette, flash in ((None, 0.0), (vig, 0.7)):
            tmp = fxaa(color, np.empty_like(color))
            a = composite_to_rgb8(tmp, bloom, vignette, flash, np.empty((h, w, 3), np.uint8))
            b = fxaa_composite(color, np.empty((h, w), np.float32), bloom, vignette, flash,
                               np.empty((h, w, 3), np.uint8), quality=quality)
            assert np.array_equal(a, b)
    # the knobs reach the fused path too
    tmp = fxaa_quality(color, np.empty_like(color), edge_threshold=0.2, subpix=0.4,
                       steps=FXAA_PRESETS[12])
    a = composite_to_rgb8(tmp, None, None, 0.0, np.empty((h, w, 3), np.uint8))
    b = fxaa_composite(color, None, None, None, 0.0, np.empty((h, w, 3), np.uint8),
                       edge_threshold=0.2, subpix=0.4, steps=FXAA_PRESETS[12])
    assert np.array_equal(a, b)


# ------------------------------------------------------------------------------------
# determinism across thread counts
# ------------------------------------------------------------------------------------

THREAD_SCRIPT = r"""
import hashlib, numba, numpy as np
from softgfx.post import *
rng = np.random.default_rng(31)
h, w = 157, 203
color = rng.random((h, w, 4), dtype=np.float32) * np.float32(1.5)
yy, xx = np.mgrid[0:h, 0:w]
color[(xx - 90) ** 2 + (yy - 70) ** 2 < 2500, :3] = 2.0
vig = rng.random((h, w, 4), dtype=np.float32)
bright = rng.random((h, w, 4), dtype=np.float32)
res = []
chain = BloomChain(h, w, levels=1)
bloom = chain.run(bright.copy())
res.append(bloom.copy())
full = bright.copy(); gaussian_blur(full, np.empty_like(full), 3); res.append(full)
res.append(upsample_bilinear(bloom, np.empty((h, w, 4), np.float32)))
res.append(fxaa_quality(color, np.empty_like(color)))
res.append(fxaa_console(color, np.empty_like(color)))
for q in (True, False):
    res.append(fxaa_composite(color, None, bloom, vig, 0.5, np.empty((h, w, 3), np.uint8), q))
print(numba.get_num_threads(), hashlib.sha256(b"".join(r.tobytes() for r in res)).hexdigest())
"""


def test_one_and_two_threads_give_identical_bytes():
    one = run_python(THREAD_SCRIPT, env={"NUMBA_NUM_THREADS": "1"}).split()
    two = run_python(THREAD_SCRIPT, env={"NUMBA_NUM_THREADS": "2"}).split()
    assert one[0] == "1" and two[0] == "2"
    assert one[1] == two[1]


# ------------------------------------------------------------------------------------
# argument checks
# ------------------------------------------------------------------------------------

def test_bad_inputs_raise_clear_errors():
    good = np.zeros((8, 10, 4), np.float32)
    tmp = np.zeros_like(good)
    out8 = np.zeros((8, 10, 3), np.uint8)
    cases = [
        (TypeError, "dtype float32", lambda: gaussian_blur(good.astype(np.float64), tmp)),
        (TypeError, "numpy array", lambda: gaussian_blur([[1.0]], tmp)),
        (ValueError, r"shape \(H, W, 4\)", lambda: gaussian_blur(good[..., :3].copy(), tmp)),
        (ValueError, "same size", lambda: gaussian_blur(good, np.zeros((8, 9, 4), np.float32))),
        (ValueError, "C-contiguous", lambda: gaussian_blur(np.zeros((8, 20, 4), np.float32)[:, ::2], tmp)),
        (ValueError, "share memory", lambda: gaussian_blur(good, good)),
        (ValueError, "iterations", lambda: gaussian_blur(good, tmp, iterations=-1)),
        (TypeError, "iterations", lambda: gaussian_blur(good, tmp, iterations=1.5)),
        (ValueError, "weights", lambda: gaussian_blur(good, tmp, weights=[])),
        (ValueError, "must have size", lambda: downsample_box2(good, np.zeros((4, 4, 4), np.float32))),
        (ValueError, "empty", lambda: upsample_bilinear(np.zeros((0, 3, 4), np.float32), good)),
        (ValueError, "same size", lambda: fxaa_quality(good, np.zeros((8, 11, 4), np.float32))),
        (ValueError, "share memory", lambda: fxaa_console(good, good)),
        (TypeError, "dtype float32", lambda: fxaa_console(good.astype(np.float16), tmp)),
        (ValueError, "luma_tmp", lambda: fxaa_quality(good, tmp, luma_tmp=np.zeros((8, 9), np.float32))),
        (ValueError, "subpix", lambda: fxaa_quality(good, tmp, subpix=np.nan)),
        (ValueError, "steps", lambda: fxaa_quality(good, tmp, steps=[1.0, -2.0])),
        (TypeError, "dtype uint8", lambda: composite_to_rgb8(good, None, None, 0.0, out8.astype(np.float32))),
        (ValueError, r"shape \(H, W, 3\)", lambda: composite_to_rgb8(good, None, None, 0.0, np.zeros((8, 10, 4), np.uint8))),
        (ValueError, "same size", lambda: composite_to_rgb8(good, None, None, 0.0, np.zeros((9, 10, 3), np.uint8))),
        (ValueError, "same size", lambda: composite_to_rgb8(good, None, np.zeros((4, 5, 4), np.float32), 1.0, out8)),
        (TypeError, "bloom", lambda: composite_to_rgb8(good, good.astype(np.float64), None, 0.0, out8)),
        (ValueError, "flash_alpha", lambda: composite_to_rgb8(good, None, None, np.inf, out8)),
        (TypeError, "flash_alpha", lambda: composite_to_rgb8(good, None, None, "1", out8)),
        (ValueError, "C-contiguous", lambda: fxaa_composite(np.asfortranarray(good), None, None, None, 0.0, out8)),
        (ValueError, "luma_tmp", lambda: fxaa_composite(good, np.zeros((10, 8), np.float32), None, None, 0.0, out8)),
        (TypeError, "color", lambda: to_rgb8(np.zeros((8, 10, 4), np.int32))),
        (ValueError, "writeable", lambda: fxaa_quality(good, np.broadcast_to(tmp, tmp.shape))),
        (ValueError, "levels", lambda: BloomChain(8, 10, levels=-1)),
        (ValueError, "must have size", lambda: BloomChain(8, 10, levels=1).run(np.zeros((8, 11, 4), np.float32))),
    ]
    for exc, message, call in cases:
        with pytest.raises(exc, match=message):
            call()


def test_checked_fxaa_tunings_are_remembered_by_value():
    """check_quality_params remembers the tunings it passed (Python floats and a float32 steps
    array, the defaults every frame) by value: the same result again, and a steps array changed
    in place, or a bad float, is checked afresh."""
    from softgfx.post.fxaa import EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, QUALITY_STEPS, SUBPIX, check_quality_params
    first = check_quality_params(EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, SUBPIX, QUALITY_STEPS)
    again = check_quality_params(EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, SUBPIX, QUALITY_STEPS.copy())
    assert [np.asarray(v).tobytes() for v in first] == [np.asarray(v).tobytes() for v in again]
    assert first[0].dtype == np.float32 and first[3].dtype == np.float32
    steps = QUALITY_STEPS.copy()
    check_quality_params(0.1, 0.05, 0.5, steps)
    steps[2] = -1.0
    with pytest.raises(ValueError, match="steps"):
        check_quality_params(0.1, 0.05, 0.5, steps)
    with pytest.raises(ValueError, match="subpix"):
        check_quality_params(0.1, 0.05, float("nan"), QUALITY_STEPS)
