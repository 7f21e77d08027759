"""Separable gaussian blur of RGBA float32 images: the bloom blur.

The bloom of the original program blurs its bright target with a 9-tap gaussian
(centre +- 4, weights ``BLOOM_WEIGHTS``, centre first), a horizontal pass into a second
target and a vertical pass back, repeated ``iterations`` times (ping-pong).  Texels past
the border repeat the edge texel, as sampling a GL texture with CLAMP_TO_EDGE does.

Determinism: every output value is computed in float32 as

    acc = w[0] * s[0]
    acc = acc + w[k] * (s[-k] + s[+k])      for k = 1 .. R, in that order

with the clamped neighbours ``s[-k]``, ``s[+k]``, in the interior and at the borders,
horizontally and vertically alike.  ``prange`` runs over rows, each row is written by one
thread only, so the result does not depend on the thread count.

All four channels are blurred (alpha too): with the interleaved RGBA layout a row is one
contiguous float32 run in which a neighbour ``k`` pixels away is ``4 k`` floats away, so
blurring four channels costs the same as three and keeps the inner loops contiguous.
The composite only reads RGB.
"""

from functools import lru_cache

import numpy as np
from numba import prange

from ..blocks import BLOCK, BLOCK_SHIFT
from ..jit import allocating, inlined, kernel
from ..work_order import spread_stride
from .resample import (downsample_box2, half_size, require_distinct, require_same_size,
                       validate_image)

#: The bloom kernel of the reference, centre weight first (9 taps: centre +- 4).
BLOOM_WEIGHTS = np.array(
    [0.2270270270, 0.1945945946, 0.1216216216, 0.0540540541, 0.0162162162],
    dtype=np.float32)
BLOOM_WEIGHTS.flags.writeable = False


@inlined
def _clamped_pixels(s, d, x0, x1, width, weights):
    """Pixels [x0, x1) of a row whose taps may fall off the row: neighbours clamped to it, in the
    same order of operations as the interior."""
    r = weights.shape[0] - 1
    for x in range(x0, x1):
        for c in range(4):
            acc = weights[0] * s[4 * x + c]
            for k in range(1, r + 1):
                xl = max(x - k, 0)
                xr = min(x + k, width - 1)
                acc = acc + weights[k] * (s[4 * xl + c] + s[4 * xr + c])
            d[4 * x + c] = acc


@inlined
def _taps9(dm, c, l1, r1, l2, r2, l3, r3, l4, r4, weights):
    """dm[i] = the 9-tap sum over the centre run c and its neighbour runs at distance 1 to 4, in
    `_blur_horizontal`'s order of operations (all taps in one contiguous loop)."""
    w0, w1, w2, w3, w4 = weights[0], weights[1], weights[2], weights[3], weights[4]
    for i in range(dm.shape[0]):
        acc = w0 * c[i]
        acc = acc + w1 * (l1[i] + r1[i])
        acc = acc + w2 * (l2[i] + r2[i])
        acc = acc + w3 * (l3[i] + r3[i])
        acc = acc + w4 * (l4[i] + r4[i])
        dm[i] = acc


@kernel(parallel=True)
def _blur_horizontal(src, dst, width, weights):
    """One horizontal pass; ``src`` and ``dst`` are (H, W*4) views of RGBA images."""
    height = src.shape[0]
    r = weights.shape[0] - 1
    w0 = weights[0]
    left_end = min(r, width)                # pixels [0, left_end) clamp on the left
    right_start = max(left_end, width - r)  # pixels [right_start, W) clamp on the right
    lo = 4 * left_end
    hi = 4 * right_start
    for y in prange(height):
        s = src[y]
        d = dst[y]
        # interior: every tap inside the row, one contiguous vectorisable loop per tap
        # (shifted slices keep the indices non-negative loop counters: no wraparound
        # checks, so the loops vectorise)
        dm = d[lo:hi]
        sm = s[lo:hi]
        for i in range(hi - lo):
            dm[i] = w0 * sm[i]
        for k in range(1, r + 1):
            wk = weights[k]
            o = 4 * k
            sl = s[lo - o:hi - o]
            sr = s[lo + o:hi + o]
            for i in range(hi - lo):
                dm[i] = dm[i] + wk * (sl[i] + sr[i])
        # borders: same order of operations, neighbours clamped to the row
        _clamped_pixels(s, d, 0, left_end, width, weights)
        _clamped_pixels(s, d, right_start, width, width, weights)


# ----------------------------------------------------------------------------- zero spans
# A bright target is black (+0.0) almost everywhere: only the glowing things are not. Each image
# the blur reads or writes carries, per row, a pixel span [a, b) outside of which every float is
# +0.0 (bit pattern 0). A 9-tap output whose taps are all +0.0 is +0.0 (the weights are >= 0), so
# the passes compute only inside the spans, widened by the kernel radius, and write +0.0 where an
# old span is left: the same bits as blurring every pixel, at the cost of the glowing part.


@kernel(parallel=True)
def row_spans(bits, width, with_alpha, spans, rows, stride):
    """spans[y] = [first, last + 1) of the pixels of row y with a non-zero bit in R, G, B (and A if
    `with_alpha`) (bits: (H, W*4) uint32 view of an RGBA float32 image); [0, 0) for none. Only the
    rows y with rows[y] != 0 are scanned; the others keep their spans. Rows are visited in
    `stride` order (softgfx.work_order: the rows that changed cluster)."""
    amask = np.uint32(0xFFFFFFFF) if with_alpha else np.uint32(0)
    h = bits.shape[0]
    for i in prange(h):
        y = (np.int64(i) * stride) % h
        if rows[y] == 0:
            continue
        row = bits[y]
        a = 0
        while a < width and (row[4 * a] | row[4 * a + 1] | row[4 * a + 2] | (row[4 * a + 3] & amask)) == 0:
            a += 1
        if a == width:
            spans[y, 0] = 0
            spans[y, 1] = 0
            continue
        b = width
        while (row[4 * b - 4] | row[4 * b - 3] | row[4 * b - 2] | (row[4 * b - 1] & amask)) == 0:
            b -= 1
        spans[y, 0] = a
        spans[y, 1] = b


# `block_row_spans` keeps, for each row, what it found in each BLOCK-pixel piece of it (the
# blocks of softgfx.blocks: those of a frame's damage).
NO_PIXEL = BLOCK   # a piece's `first` when none of its pixels is non-zero


@kernel(parallel=True)
def block_row_spans(bits, width, spans, first, last, blocks, stride):
    """`row_spans` (R, G, B) through a record of each row's BLOCK-pixel pieces: first[y, c]
    and last[y, c] are where piece c of row y starts and ends being non-zero (offsets in the
    piece: [first, last), first = NO_PIXEL for none). Only the pieces of the BLOCK x
    BLOCK blocks marked in `blocks` (block rows x block columns, uint8) are scanned again;
    the rows of a block row with a marked block then get their span from their pieces. A frame
    whose damage is a few blocks scans those instead of every pixel of every row they touch.
    Block rows are visited in `stride` order (softgfx.work_order)."""
    h = bits.shape[0]
    n_rows, n_cols = blocks.shape[0], blocks.shape[1]
    for i in prange(n_rows):
        br = (np.int64(i) * stride) % n_rows
        marked = False
        for bc in range(n_cols):
            marked |= blocks[br, bc] != 0
        if not marked:
            continue
        for y in range(br << BLOCK_SHIFT, min((br + 1) << BLOCK_SHIFT, h)):
            row = bits[y]
            for bc in range(n_cols):
                if blocks[br, bc] == 0:
                    continue
                x0 = bc << BLOCK_SHIFT
                f = NO_PIXEL
                e = 0
                for x in range(x0, min(x0 + BLOCK, width)):
                    if (row[4 * x] | row[4 * x + 1] | row[4 * x + 2]) != 0:
                        if f == NO_PIXEL:
                            f = x - x0
                        e = x - x0 + 1
                first[y, bc] = f
                last[y, bc] = e
            a = -1
            for bc in range(n_cols):
                if first[y, bc] != NO_PIXEL:
                    a = (bc << BLOCK_SHIFT) + first[y, bc]
                    break
            if a < 0:
                spans[y, 0] = 0
                spans[y, 1] = 0
                continue
            b = a + 1
            for bc in range(n_cols - 1, -1, -1):
                if first[y, bc] != NO_PIXEL:
                    b = (bc << BLOCK_SHIFT) + last[y, bc]
                    break
            spans[y, 0] = a
            spans[y, 1] = b


# The passes split the rows into ROW_RUNS contiguous runs of about equal work, a row's work being
# the widths of its source span and of the destination span it replaces, plus ROW_COST pixels for
# the row itself: the glow clusters (the lasers, the engine, the hologram), and numba's equal shares
# of the rows left one thread most of it. Runs keep the rows in image order, so a vertical pass
# still finds the rows it reads in the cache. Each row is computed the same way in any run.
ROW_RUNS = 16
ROW_COST = 16


@inlined
def _row_work(src_spans, dst_spans, y):
    return max(src_spans[y, 1] - src_spans[y, 0], 0) + max(dst_spans[y, 1] - dst_spans[y, 0], 0) + ROW_COST


@allocating
def _balanced_row_runs(src_spans, dst_spans):
    """Bounds (ROW_RUNS + 1,) of ROW_RUNS contiguous runs of rows of about equal work."""
    h = src_spans.shape[0]
    total = 0
    for y in range(h):
        total += _row_work(src_spans, dst_spans, y)
    bounds = np.empty(ROW_RUNS + 1, np.int64)
    bounds[0] = 0
    run = 1
    acc = 0
    for y in range(h):
        acc += _row_work(src_spans, dst_spans, y)
        while run < ROW_RUNS and acc * ROW_RUNS >= total * run:
            bounds[run] = y + 1
            run += 1
    while run <= ROW_RUNS:
        bounds[run] = h
        run += 1
    return bounds


@inlined
def _zero_outside(d, old_a, old_b, a, b):
    """+0.0 over the pixels of [old_a, old_b) outside [a, b) (row d is (W*4,))."""
    for x in range(old_a, min(old_b, a)):
        for c in range(4):
            d[4 * x + c] = np.float32(0.0)
    for x in range(max(old_a, b), old_b):
        for c in range(4):
            d[4 * x + c] = np.float32(0.0)


@kernel(parallel=True)
def _blur_horizontal9_spans(src, dst, width, weights, src_spans, dst_spans, zero_alpha):
    """The horizontal pass of the 9-tap kernel inside the spans (see above); dst_spans: dst's
    spans in, its new ones out. With `zero_alpha` the output's alpha is +0.0 (the spans then
    describe R, G, B only)."""
    left_end = min(4, width)
    right_start = max(left_end, width - 4)
    bounds = _balanced_row_runs(src_spans, dst_spans)
    for run in prange(ROW_RUNS):
        for y in range(bounds[run], bounds[run + 1]):
            s = src[y]
            d = dst[y]
            a, b = 0, 0
            if src_spans[y, 1] > src_spans[y, 0]:
                a = max(src_spans[y, 0] - 4, 0)
                b = min(src_spans[y, 1] + 4, width)
            _zero_outside(d, dst_spans[y, 0], dst_spans[y, 1], a, b)
            dst_spans[y, 0] = a
            dst_spans[y, 1] = b
            if a >= b:
                continue
            lo = 4 * max(a, left_end)
            hi = 4 * min(b, right_start)
            if hi > lo:
                _taps9(d[lo:hi], s[lo:hi], s[lo - 4:hi - 4], s[lo + 4:hi + 4], s[lo - 8:hi - 8], s[lo + 8:hi + 8],
                       s[lo - 12:hi - 12], s[lo + 12:hi + 12], s[lo - 16:hi - 16], s[lo + 16:hi + 16], weights)
            _clamped_pixels(s, d, a, min(b, left_end), width, weights)
            _clamped_pixels(s, d, max(a, right_start), b, width, weights)
            if zero_alpha:
                for x in range(a, b):
                    d[4 * x + 3] = np.float32(0.0)


@kernel(parallel=True)
def _blur_vertical9_spans(src, dst, weights, src_spans, dst_spans):
    """The vertical pass of the 9-tap kernel inside the union of the spans of the 9 rows read."""
    height = src.shape[0]
    last = height - 1
    bounds = _balanced_row_runs(src_spans, dst_spans)
    for run in prange(ROW_RUNS):
        for y in range(bounds[run], bounds[run + 1]):
            a, b = 0, 0
            for k in range(-4, 5):
                r = min(max(y + k, 0), last)
                if src_spans[r, 1] > src_spans[r, 0]:
                    if b == 0:
                        a, b = src_spans[r, 0], src_spans[r, 1]
                    else:
                        a, b = min(a, src_spans[r, 0]), max(b, src_spans[r, 1])
            d = dst[y]
            _zero_outside(d, dst_spans[y, 0], dst_spans[y, 1], a, b)
            dst_spans[y, 0] = a
            dst_spans[y, 1] = b
            if a >= b:
                continue
            lo, hi = 4 * a, 4 * b
            _taps9(d[lo:hi], src[y, lo:hi], src[max(y - 1, 0), lo:hi], src[min(y + 1, last), lo:hi],
                   src[max(y - 2, 0), lo:hi], src[min(y + 2, last), lo:hi], src[max(y - 3, 0), lo:hi],
                   src[min(y + 3, last), lo:hi], src[max(y - 4, 0), lo:hi], src[min(y + 4, last), lo:hi], weights)


@lru_cache(maxsize=8)
def _all_rows(height: int) -> np.ndarray:
    rows = np.ones(height, np.uint8)
    rows.flags.writeable = False
    return rows


def span_blocks(height: int, width: int) -> tuple[int, int]:
    """(block rows, block columns) of an image's BLOCK-pixel blocks."""
    return -(-height // BLOCK), -(-width // BLOCK)


@lru_cache(maxsize=8)
def _all_blocks(height: int, width: int) -> np.ndarray:
    blocks = np.ones(span_blocks(height, width), np.uint8)
    blocks.flags.writeable = False
    return blocks


def _empty_pieces(height: int, width: int) -> np.ndarray:
    """(first, last) piece records for `block_row_spans` (every piece is scanned before it is read)."""
    return np.zeros((2, height, span_blocks(height, width)[1]), np.int8)


def full_spans(height: int, width: int) -> np.ndarray:
    """Spans that claim nothing (every pixel may be non-zero): for an image of unknown contents."""
    spans = np.empty((height, 2), np.int64)
    spans[:, 0] = 0
    spans[:, 1] = width
    return spans


def _pass(s2, d2, width, weights, horizontal):
    """One pass on (H, W*4) views of whole images (the bloom itself goes through the spans)."""
    if horizontal:
        _blur_horizontal(s2, d2, width, weights)
    else:
        _blur_vertical(s2, d2, weights)


@kernel(parallel=True)
def _blur_vertical(src, dst, weights):
    """One vertical pass; ``src`` and ``dst`` are (H, W*4) views of RGBA images."""
    height, n = src.shape[0], src.shape[1]
    r = weights.shape[0] - 1
    w0 = weights[0]
    for y in prange(height):
        d = dst[y]
        s0 = src[y]
        for i in range(n):
            d[i] = w0 * s0[i]
        for k in range(1, r + 1):
            wk = weights[k]
            below = src[max(y - k, 0)]
            above = src[min(y + k, height - 1)]
            for i in range(n):
                d[i] = d[i] + wk * (below[i] + above[i])


def _check_weights(weights):
    w = np.ascontiguousarray(weights, dtype=np.float32)
    if w.ndim != 1 or w.shape[0] < 1:
        raise ValueError(f"weights must be a non-empty 1-D sequence (centre first), got shape {w.shape}")
    if not np.all(np.isfinite(w)):
        raise ValueError("weights must be finite")
    return w


def blur_pass(src, dst, horizontal, weights=BLOOM_WEIGHTS):
    """One separable pass of the gaussian from ``src`` into ``dst`` (both (H, W, 4) float32).

    ``horizontal`` selects the axis.  Returns ``dst``.
    """
    h, w = validate_image("src", src)
    validate_image("dst", dst, writeable=True)
    require_same_size("src", src, "dst", dst)
    require_distinct("src", src, "dst", dst)
    wts = _check_weights(weights)
    s2 = src.reshape(h, w * 4)
    d2 = dst.reshape(h, w * 4)
    _pass(s2, d2, w, wts, horizontal)
    return dst


def gaussian_blur(src, tmp, iterations=3, weights=BLOOM_WEIGHTS):
    """Blur ``src`` in place with ``iterations`` rounds of a horizontal pass (src -> tmp)
    and a vertical pass (tmp -> src); ``tmp`` is scratch of the same shape.

    ``weights`` are the one-sided taps, centre first (default ``BLOOM_WEIGHTS``: 9 taps);
    they are used as float32.  Borders clamp to the edge texel.  All four channels are
    blurred.  Returns ``src``.
    """
    h, w = validate_image("src", src, writeable=True)
    validate_image("tmp", tmp, writeable=True)
    require_same_size("src", src, "tmp", tmp)
    require_distinct("src", src, "tmp", tmp)
    wts = _check_weights(weights)
    if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)):
        raise TypeError(f"iterations must be an int, got {type(iterations).__name__}")
    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations}")
    _blur_rounds(src, tmp, int(iterations), wts, None)
    return src


def _blur_rounds(src, tmp, iterations, weights, tmp_spans, rgb_only=False, dst=None, dst_spans=None,
                 read_spans=None, read_pieces=None, changed_blocks=None):
    """The ping-pong rounds; with the 9-tap kernel and weights >= 0, through the zero spans
    (`tmp_spans`: what is known of tmp's zeros, None for nothing). `rgb_only`: blur R, G, B and
    leave alpha +0.0 (the glow has no coverage), so that an opaque alpha does not count as glow.

    With `dst` (rgb_only, the 9-tap kernel, iterations >= 1; `dst_spans` what is known of its
    zeros) src is left alone: the first vertical pass writes dst, and the later rounds blur dst
    in place; dst then holds exactly what src would have held. `read_spans` and `read_pieces` (with
    dst; the spans' (first, last) pieces of `block_row_spans`): src's R, G, B spans as the last call
    left them, brought up to date here where `changed_blocks` (BLOCK-pixel blocks, uint8) marks
    that src may have changed since (None: every block); None: computed afresh."""
    if dst is not None:
        if not (rgb_only and iterations >= 1 and weights.shape[0] == 5 and np.all(weights >= 0)):
            raise ValueError("a separate destination needs rgb_only, iterations >= 1 and the 9-tap kernel")
        h, w = src.shape[:2]
        s2 = src.reshape(h, w * 4)
        t2 = tmp.reshape(h, w * 4)
        d2 = dst.reshape(h, w * 4)
        if read_spans is None or read_pieces is None:
            read_spans, changed_blocks = np.empty((h, 2), np.int64), None
            read_pieces = _empty_pieces(h, w)
        blocks = _all_blocks(h, w) if changed_blocks is None else changed_blocks
        if blocks.flags.writeable:   # (read-only like _all_blocks': numba compiles a kernel once per flavour)
            blocks = blocks.view()
            blocks.flags.writeable = False
        block_row_spans(s2.view(np.uint32), w, read_spans, read_pieces[0], read_pieces[1], blocks,
                        spread_stride(blocks.shape[0]))
        read = read_spans
        if tmp_spans is None:
            tmp_spans = full_spans(h, w)
        _blur_horizontal9_spans(s2, t2, w, weights, read, tmp_spans, rgb_only)
        _blur_vertical9_spans(t2, d2, weights, tmp_spans, dst_spans)
        for _ in range(iterations - 1):   # dst_spans: now exactly dst's non-zero extent
            _blur_horizontal9_spans(d2, t2, w, weights, dst_spans, tmp_spans, rgb_only)
            _blur_vertical9_spans(t2, d2, weights, tmp_spans, dst_spans)
        return
    h, w = src.shape[:2]
    s2 = src.reshape(h, w * 4)
    t2 = tmp.reshape(h, w * 4)
    if iterations == 0:
        return
    if weights.shape[0] != 5 or not np.all(weights >= 0):
        for _ in range(iterations):
            _pass(s2, t2, w, weights, True)
            _pass(t2, s2, w, weights, False)
        if rgb_only:
            src[:, :, 3] = np.float32(0.0)
        if tmp_spans is not None:
            tmp_spans[:, 0], tmp_spans[:, 1] = 0, w  # tmp now holds anything
        return
    # read: what the first horizontal pass blurs; src_spans: every non-zero bit of src, which the
    # vertical passes write back (they differ by the alpha an rgb_only blur clears).
    src_spans = np.empty((h, 2), np.int64)
    every_row = _all_rows(h)
    row_spans(s2.view(np.uint32), w, True, src_spans, every_row, spread_stride(h))
    read = src_spans
    if rgb_only:
        read = np.empty((h, 2), np.int64)
        row_spans(s2.view(np.uint32), w, False, read, every_row, spread_stride(h))
    if tmp_spans is None:
        tmp_spans = full_spans(h, w)
    for _ in range(iterations):
        _blur_horizontal9_spans(s2, t2, w, weights, read, tmp_spans, rgb_only)
        _blur_vertical9_spans(t2, s2, weights, tmp_spans, src_spans)
        read = src_spans


class BloomChain:
    """Preallocated buffers for blurring a bright target at full, 1/2 or 1/4 resolution.

    ``levels`` is the number of 2x2 box halvings before the blur (0: full resolution,
    1: half, 2: quarter).  ``run(bright)`` returns the blurred image at the reduced size;
    pass it to ``composite_to_rgb8`` / ``fxaa_composite``, which sample it bilinearly.
    The 9-tap kernel is in texels of the reduced image, so at 1/2 resolution it spans
    twice as many screen pixels (a wider glow, at a quarter of the cost).

    The glow is R, G, B: with iterations >= 1 the result's alpha is 0 (the composite reads only
    R, G, B), so an opaque alpha in the bright target is not taken for glow and the blur only
    works where something glows (see the zero spans above), with the same bits as blurring all.
    """

    def __init__(self, height, width, levels=0, iterations=3, weights=BLOOM_WEIGHTS):
        for name, val in (("height", height), ("width", width), ("levels", levels),
                          ("iterations", iterations)):
            if isinstance(val, bool) or not isinstance(val, (int, np.integer)):
                raise TypeError(f"{name} must be an int, got {type(val).__name__}")
        if height < 1 or width < 1:
            raise ValueError(f"height and width must be >= 1, got {(height, width)}")
        if levels < 0:
            raise ValueError(f"levels must be >= 0, got {levels}")
        if iterations < 0:
            raise ValueError(f"iterations must be >= 0, got {iterations}")
        self.size = (int(height), int(width))
        self.iterations = int(iterations)
        self.weights = _check_weights(weights)
        self.levels = []
        h, w = self.size
        for _ in range(int(levels)):
            h, w = half_size(h, w)
            self.levels.append(np.zeros((h, w, 4), dtype=np.float32))
        self.tmp = np.zeros((h, w, 4), dtype=np.float32)
        self.tmp_spans = np.zeros((h, 2), np.int64)  # tmp is all +0.0 (kept up to date by the passes)
        self.glow = None          # the result buffer of run(keep_input=True) at full size
        self.glow_spans = None
        self.input_spans = None   # the R, G, B spans of that run's input (see run's changed_blocks)
        self.input_pieces = None  # ... and what block_row_spans found in each piece of its rows

    def reach(self) -> int:
        """How far (in full-resolution pixels, either way) a change in the bright target can move
        the glow ``run`` returns, as sampled at full resolution: the taps of every pass, the box
        halvings and the final linear fetch (a bound)."""
        scale = 1 << len(self.levels)
        return scale * ((self.weights.shape[0] - 1) * self.iterations + 2)

    def _changed_blocks(self, changed_rows, changed_blocks):
        """run's changed_rows / changed_blocks as one block mask (None: every block)."""
        h, w = self.size
        if changed_blocks is not None:
            if changed_rows is not None:
                raise ValueError("give changed_rows or changed_blocks, not both")
            blocks = np.ascontiguousarray(changed_blocks, dtype=np.uint8)
            if blocks.shape != span_blocks(h, w):
                raise ValueError(f"changed_blocks must have one entry per {BLOCK}x{BLOCK}-pixel block "
                                 f"{span_blocks(h, w)}, got shape {blocks.shape}")
            return blocks
        if changed_rows is None:
            return None
        rows = np.ascontiguousarray(changed_rows, dtype=np.uint8)
        if rows.shape != (h,):
            raise ValueError(f"changed_rows must have one entry per row ({h}), got shape {rows.shape}")
        by_block_row = np.zeros(span_blocks(h, w)[0] * BLOCK, np.uint8)
        by_block_row[:h] = rows != 0
        marked = by_block_row.reshape(-1, BLOCK).any(axis=1)
        return np.repeat(marked[:, None], span_blocks(h, w)[1], axis=1).astype(np.uint8)

    @property
    def output_size(self):
        """(H, W) of the blurred image ``run`` returns."""
        return self.tmp.shape[:2]

    def run(self, bright, keep_input=False, changed_rows=None, changed_blocks=None):
        """Downsample ``bright`` (H, W, 4) ``levels`` times, blur, and return the result.

        At ``levels == 0`` ``bright`` itself is blurred in place and returned, unless
        ``keep_input``: then the result goes to an internal buffer (the same bits). Otherwise
        ``bright`` is left untouched and an internal buffer is returned (valid until the
        next ``run``).

        ``changed_blocks`` (uint8, one per BLOCK x BLOCK pixels: ``span_blocks(H, W)``,
        with ``keep_input`` at full size): the blocks where ``bright`` may differ from what the last
        such run read; the others are not scanned for glow again. ``changed_rows`` (uint8 (H,)) says
        the same by rows (every block of a row that changed). None for both: anything may have changed.
        """
        validate_image("bright", bright, writeable=not (self.levels or keep_input))
        if bright.shape[:2] != self.size:
            raise ValueError(f"bright must have size {self.size}, got {bright.shape[:2]}")
        if keep_input and not self.levels and self.iterations >= 1 and self.weights.shape[0] == 5 \
                and np.all(self.weights >= 0):
            if self.glow is None or self.glow_spans is None:
                self.glow = np.zeros_like(self.tmp)
                self.glow_spans = np.zeros((self.size[0], 2), np.int64)   # all +0.0
            blocks = self._changed_blocks(changed_rows, changed_blocks)
            if self.input_spans is None or self.input_pieces is None:
                self.input_spans = np.empty((self.size[0], 2), np.int64)
                self.input_pieces = _empty_pieces(*self.size)
                blocks = None
            _blur_rounds(bright, self.tmp, self.iterations, self.weights, self.tmp_spans, rgb_only=True,
                         dst=self.glow, dst_spans=self.glow_spans, read_spans=self.input_spans,
                         read_pieces=self.input_pieces, changed_blocks=blocks)
            return self.glow
        self.input_spans = self.input_pieces = None
        if keep_input and not self.levels:
            if self.glow is None:
                self.glow = np.zeros_like(self.tmp)
            self.glow[...] = bright
            bright = self.glow
            self.glow_spans = None
        img = bright
        for level in self.levels:
            downsample_box2(img, level)
            img = level
        _blur_rounds(img, self.tmp, self.iterations, self.weights, self.tmp_spans, rgb_only=True)
        return img
