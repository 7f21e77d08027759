"""FXAA quality through an FxaaHistory: the same bytes as FXAA from scratch, frame after frame.

The history re-plans only the 8x8 blocks whose plans read luma near a change
(softgfx.post.fxaa_history); these tests drive sequences of frames with changes of every kind
(moving shapes and edge ends, single pixels at the end of the edge search's reach, the whole
image, nothing) and compare every frame with ``fxaa_composite`` run without history.
"""
import tempfile

import numpy as np
import pytest

from softgfx.post import FXAA_PRESETS, QUALITY_STEPS, FxaaHistory, fxaa_composite
from softgfx.blocks import BLOCK

from conftest import run_python

f32 = np.float32


def fresh(color, bloom=None, vignette=None, flash=0.0, **tuning):
    h, w = color.shape[:2]
    return fxaa_composite(color, None, bloom, vignette, flash, np.empty((h, w, 3), np.uint8), **tuning)


def with_history(history, color, bloom=None, vignette=None, flash=0.0, **tuning):
    h, w = color.shape[:2]
    return fxaa_composite(color, None, bloom, vignette, flash, np.empty((h, w, 3), np.uint8),
                          history=history, **tuning)


def textured(h, w, seed):
    """A noisy ground with hard-edged discs: most pixels pass FXAA's contrast test somewhere."""
    rng = np.random.default_rng(seed)
    img = np.empty((h, w, 4), np.float32)
    img[..., :3] = rng.random((h, w, 3), dtype=np.float32) * f32(0.3) + f32(0.2)
    img[..., 3] = 1
    yy, xx = np.mgrid[0:h, 0:w]
    for _ in range(5):
        cx, cy, r = rng.random() * w, rng.random() * h, 2 + rng.random() * h / 3
        img[(xx - cx) ** 2 + (yy - cy) ** 2 < r * r, :3] = rng.random(3) * 2
    return img


def moving_frames(h, w, seed, n=8):
    """A sequence: a bright square crossing a textured image, one-pixel flips, a still frame."""
    rng = np.random.default_rng(seed + 1)
    base = textured(h, w, seed)
    for k in range(n):
        img = base.copy()
        x0, y0 = (3 * k) % max(w, 1), (2 * k) % max(h, 1)
        img[y0:y0 + 6, x0:x0 + 9, :3] = 1.7
        if k % 3 == 1:
            img[rng.integers(0, h), rng.integers(0, w), :3] = 0.0
        yield img
        if k == 4:
            yield img.copy()   # nothing changed at all


@pytest.mark.parametrize("size", [(1, 1), (2, 3), (7, 9), (45, 61), (64, 64), (83, 130)])
def test_history_gives_the_bytes_of_fxaa_from_scratch(size):
    h, w = size
    history = FxaaHistory(h, w)
    rng = np.random.default_rng(5)
    vig = rng.random((h, w, 4), dtype=np.float32)
    for k, color in enumerate(moving_frames(h, w, seed=11)):
        bloom = rng.random((h, w, 4), dtype=np.float32) * f32(0.3) if k % 2 else None
        flash = 0.6 if k == 3 else 0.0
        assert np.array_equal(with_history(history, color, bloom, vig, flash),
                              fresh(color, bloom, vig, flash)), f"frame {k}"


def test_a_still_frame_plans_nothing_and_a_new_one_everything():
    h, w = 40, 56
    history = FxaaHistory(h, w)
    color = textured(h, w, 3)
    with_history(history, color)
    assert history.blocks_planned == history.blocks          # the first frame
    with_history(history, color)
    assert history.blocks_planned == 0
    other = textured(h, w, 4)
    assert np.array_equal(with_history(history, other), fresh(other))
    assert history.blocks_planned == history.blocks


def search_reach(steps) -> int:
    """The farthest any FXAA quality search can read, in pixels either side: the fetch at distance
    d reads the texels at floor(d) and floor(d) + 1, and the last step fetches nothing."""
    st = np.asarray(steps, np.float64)
    return int(np.floor(np.sum(st[:max(len(st) - 1, 1)]))) + 1


def cross(changed, radius_x, radius_y):
    """The blocks whose cross holds a changed block: (per block) radius_x blocks along a row and one
    across, or radius_y along a column and one across."""
    n_rows, n_cols = changed.shape
    rx = np.broadcast_to(radius_x, changed.shape)
    ry = np.broadcast_to(radius_y, changed.shape)
    want = np.zeros_like(changed)
    for br in range(n_rows):
        for bc in range(n_cols):
            a, b = int(rx[br, bc]), int(ry[br, bc])
            want[br, bc] = (changed[max(br - 1, 0):br + 2, max(bc - a, 0):bc + a + 1].any()
                            or changed[max(br - b, 0):br + b + 1, max(bc - 1, 0):bc + 2].any())
    return want


def block_radii(history):
    """Per block: how many blocks its pixels' plans read along a row and along a column."""
    def radius(far):
        h, n_cols = far.shape
        padded = np.ones((-(-h // BLOCK) * BLOCK, n_cols), np.int64)
        padded[:h] = np.maximum(far, 1)
        return -(-padded.reshape(-1, BLOCK, n_cols).max(axis=1) // BLOCK)
    return radius(history.far_x), radius(history.far_y)


def test_one_changed_block_replans_exactly_the_blocks_that_read_it():
    h, w = 12 * BLOCK, 16 * BLOCK
    history = FxaaHistory(h, w)
    color = textured(h, w, 8)
    with_history(history, color)
    rx, ry = block_radii(history)
    assert max(rx.max(), ry.max()) <= -(-search_reach(QUALITY_STEPS) // BLOCK)
    changed = color.copy()
    changed[5 * BLOCK + 3, 7 * BLOCK + 2, :3] += 0.5     # one pixel, in block (5, 7)
    assert np.array_equal(with_history(history, changed), fresh(changed))
    one = np.zeros_like(history.replan)
    one[5, 7] = 1
    np.testing.assert_array_equal(history.replan, cross(one, rx, ry))
    # fewer blocks than a cross as long as the longest search, and at least the 3 x 3 one's
    widest = (search_reach(QUALITY_STEPS) + BLOCK - 1) // BLOCK
    assert history.blocks_planned < cross(one, widest, widest).sum()
    assert history.blocks_planned >= cross(one, 1, 1).sum()


def test_a_plan_depends_on_no_luma_beyond_its_far():
    """Every luma outside a plan's cross (rows y -/+ 1 out to `far` columns for a horizontal edge,
    columns x -/+ 1 out to `far` rows for a vertical one) set to new values: the same plan."""
    from softgfx.post.fxaa import PLAN_N, PLAN_S, fxaa_quality_plan
    rng = np.random.default_rng(17)
    thr, thr_min, sub = f32(0.166), f32(0.0833), f32(0.75)
    checked = {"h": 0, "v": 0}
    for trial in range(60):
        h, w = int(rng.integers(3, 40)), int(rng.integers(3, 40))
        luma = rng.random((h, w), dtype=np.float32)
        if trial % 2:   # a long edge with a step in it: searches that run far
            rows, cols = np.arange(h)[:, None], np.arange(w)[None, :]
            r, c, d = int(rng.integers(1, h)), int(rng.integers(1, w)), int(rng.integers(1, 3))
            inside = (cols < c + d * (rows > r)) if trial % 4 == 1 else (rows < r + d * (cols > c))
            luma = np.where(inside, f32(0.8), f32(0.1)) + rng.random((h, w), dtype=np.float32) * f32(0.02)
            luma = luma.astype(np.float32)
        steps = FXAA_PRESETS[(10, 29, 39)[trial % 3]]
        st = np.asarray(steps, np.float32)
        for _ in range(20):
            x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
            code, offset, far = fxaa_quality_plan(luma, x, y, thr, thr_min, sub, st)
            keep = np.zeros((h, w), bool)
            if code in (PLAN_N, PLAN_S):
                keep[max(y - 1, 0):y + 2, max(x - far, 0):x + far + 1] = True
                checked["h"] += 1
            else:
                keep[max(y - far, 0):y + far + 1, max(x - 1, 0):x + 2] = True
                checked["v"] += code != 0
            other = np.where(keep, luma, rng.random((h, w), dtype=np.float32))
            assert fxaa_quality_plan(other, x, y, thr, thr_min, sub, st) == (code, offset, far), (trial, x, y)
    assert min(checked.values()) > 50


def test_every_plan_reads_no_farther_than_the_search_can():
    h, w = 48, 72
    for steps in FXAA_PRESETS.values():
        history = FxaaHistory(h, w)
        for color in moving_frames(h, w, seed=2, n=3):
            with_history(history, color, steps=steps)
            assert 1 <= history.far_x.min() and history.far_x.max() <= search_reach(steps)
            assert 1 <= history.far_y.min() and history.far_y.max() <= search_reach(steps)


@pytest.mark.parametrize("vertical", [False, True])
def test_a_change_at_the_end_of_the_search_reaches_the_far_pixel(vertical):
    """A long edge whose far end moves: the pixel where the search starts, `reach` pixels away,
    changes its blend, and the history re-plans it (its block's plans read that far)."""
    reach = search_reach(QUALITY_STEPS)
    assert reach == 23       # preset 29 fetches out to 22.5 pixels
    h, w = 16, 80
    img = np.full((h, w, 4), 0.1, np.float32)
    img[..., 3] = 1
    img[8:, :, :3] = 0.9                         # a horizontal edge between rows 7 and 8
    img[7, 40:, :3] = 0.9                        # ... with a step in it at x = 40
    moved = img.copy()
    moved[7, 40 - 12:40, :3] = 0.9               # the step moves 12 pixels to the left
    if vertical:
        img, moved = (np.ascontiguousarray(a.transpose(1, 0, 2)) for a in (img, moved))
    history = FxaaHistory(*img.shape[:2])
    with_history(history, img)
    assert (history.far_y if vertical else history.far_x).max() >= 13
    a, b = fresh(img), fresh(moved)
    assert (a != b).any(axis=2).sum() > 12       # pixels beyond the moved ones changed as well
    assert np.array_equal(with_history(history, moved), b)


def edge_frames(h, w, seed, n=10):
    """Long horizontal and vertical edges over a noisy ground whose steps move by a few pixels a
    frame (the searches' far ends), and a small bright square wandering across."""
    rng = np.random.default_rng(seed)
    base = textured(h, w, seed) * f32(0.2)
    base[..., 3] = 1
    rows = rng.integers(2, h - 2, 3)
    cols = rng.integers(2, w - 2, 3)
    for k in range(n):
        img = base.copy()
        for r in rows:
            img[r:, :, :3] += f32(0.25)
            img[r - 1, int((r * 7 + 5 * k) % w):, :3] += f32(0.25)
        for c in cols:
            img[:, c:, :3] += f32(0.2)
            img[int((c * 3 + 4 * k) % h):, c - 1, :3] += f32(0.2)
        x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
        img[y:y + 3, x:x + 5, :3] = 1.5
        yield img


@pytest.mark.parametrize("preset", [10, 29, 39])
@pytest.mark.parametrize("size", [(37, 53), (64, 96), (100, 41)])
def test_moving_edge_ends_give_the_bytes_of_fxaa_from_scratch(preset, size):
    h, w = size
    steps = FXAA_PRESETS[preset]
    history = FxaaHistory(h, w)
    planned = []
    for k, color in enumerate(edge_frames(h, w, seed=preset + h)):
        got = with_history(history, color, steps=steps)
        assert np.array_equal(got, fresh(color, steps=steps)), f"frame {k}"
        planned.append(history.blocks_planned)
    assert 0 < max(planned[1:]) and min(planned[1:]) < history.blocks


def test_a_tuning_change_replans_every_block():
    h, w = 30, 40
    history = FxaaHistory(h, w)
    color = textured(h, w, 9)
    with_history(history, color)
    tuned = dict(edge_threshold=0.2, subpix=0.4, steps=FXAA_PRESETS[12])
    assert np.array_equal(with_history(history, color, **tuned), fresh(color, **tuned))
    assert history.blocks_planned == history.blocks
    history.invalidate()
    with_history(history, color, **tuned)
    assert history.blocks_planned == history.blocks


def test_history_misuse_raises_clear_errors():
    color = np.zeros((8, 10, 4), np.float32)
    out = np.zeros((8, 10, 3), np.uint8)
    history = FxaaHistory(8, 10)
    with pytest.raises(ValueError, match="quality only"):
        fxaa_composite(color, None, None, None, 0.0, out, quality=False, history=history)
    with pytest.raises(ValueError, match="not both"):
        fxaa_composite(color, np.zeros((8, 10), np.float32), None, None, 0.0, out, history=history)
    with pytest.raises(TypeError, match="FxaaHistory"):
        fxaa_composite(color, None, None, None, 0.0, out, history=object())
    with pytest.raises(ValueError, match="10x8 frames"):
        fxaa_composite(np.zeros((9, 10, 4), np.float32), None, None, None, 0.0,
                       np.zeros((9, 10, 3), np.uint8), history=history)
    with pytest.raises(ValueError, match="positive size"):
        FxaaHistory(0, 5)


HISTORY_SCRIPT = r"""
import hashlib, sys, numba, numpy as np
sys.path.insert(0, "tests")
from test_fxaa_history import moving_frames, fresh, with_history
from softgfx.post import FxaaHistory
rng = np.random.default_rng(17)
digest = hashlib.sha256()
for case in range(CASES):
    h, w = int(rng.integers(1, 50)), int(rng.integers(1, 70))
    history = FxaaHistory(h, w)
    for color in moving_frames(h, w, seed=case, n=4):
        out = with_history(history, color)
        assert np.array_equal(out, fresh(color))
        digest.update(out.tobytes())
print(numba.get_num_threads(), digest.hexdigest())
"""


def test_history_bytes_do_not_depend_on_the_thread_count():
    one = run_python(HISTORY_SCRIPT.replace("CASES", "6"), env={"NUMBA_NUM_THREADS": "1"}).split()
    two = run_python(HISTORY_SCRIPT.replace("CASES", "6"), env={"NUMBA_NUM_THREADS": "2"}).split()
    assert (one[0], two[0]) == ("1", "2") and one[1] == two[1]


@pytest.mark.slow
def test_history_under_numba_boundscheck():
    """Random sizes from 1x1 up, every array access checked (a separate cache: checked code)."""
    with tempfile.TemporaryDirectory() as cache:
        out = run_python(HISTORY_SCRIPT.replace("CASES", "25"), env={"NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": cache},
                         timeout=1500)
    assert out.split()[0] in ("1", "2")


def test_the_composite_redoes_only_what_can_change_and_keeps_the_bytes():
    """With `written` and `bloom_written`, only blocks near a change are composited again into
    the same output array; everything else already holds the bytes FXAA from scratch gives."""
    h, w = 48, 72
    rng = np.random.default_rng(2)
    history = FxaaHistory(h, w)
    out = np.empty((h, w, 3), np.uint8)
    vig = rng.random((h, w, 4), dtype=np.float32)
    vig.flags.writeable = False
    base = textured(h, w, 6)
    bloom = rng.random((h, w, 4), dtype=np.float32) * f32(0.2)
    last = None
    for k in range(6):
        color = base.copy()
        color[10:16, 4 + 6 * k:12 + 6 * k, :3] = 1.5          # a moving square
        glow = bloom.copy()
        glow[20:24, 8 * k:8 * k + 4, :3] += 0.5                # a moving glow
        written = np.zeros(history.changed.shape, np.uint8)
        written[1:2, :] = 1 if last is not None else 0         # the rows the square touches
        bloom_written = np.zeros(history.changed.shape, np.uint8)
        bloom_written[2:4, :] = 1                              # the glow's rows
        if last is None:
            written = None
        fxaa_composite(color, None, glow, vig, 0.25, out, history=history, written=written,
                       bloom_written=bloom_written)
        assert np.array_equal(out, fresh(color, glow, vig, 0.25)), k
        if k:
            assert history.blocks_composited < history.blocks
        last = color
    # another flash, a writable vignette or another output array: everything again
    for flash, v, o in ((0.5, vig, out), (0.5, vig.copy(), out), (0.5, vig, out.copy())):
        fxaa_composite(last, None, glow, v, flash, o, history=history, written=np.zeros_like(written),
                       bloom_written=np.zeros_like(written))
        assert history.blocks_composited == history.blocks
        assert np.array_equal(o, fresh(last, glow, v, flash))


def test_replan_marks_the_blocks_whose_cross_holds_a_changed_block():
    """_replan_kernel (separable) against the cross it stands for, with each block's own radii: as
    many blocks along a row (a column) as its pixel rows' plans read along theirs, one across."""
    from softgfx.post.fxaa_history import _replan_kernel
    rng = np.random.default_rng(0)
    for shape in ((1, 1), (3, 7), (57, 101), (2, 300)):
        h = shape[0] * BLOCK - int(rng.integers(0, BLOCK))   # a last block row cut short
        for p in (0.0, 0.01, 0.1, 0.5):
            for top in (1, 9, 30, 10_000):
                changed = (rng.random(shape) < p).astype(np.uint8)
                far_x = rng.integers(1, top + 1, (h, shape[1])).astype(np.int32)
                far_y = rng.integers(1, top + 1, (h, shape[1])).astype(np.int32)
                history = FxaaHistory(h, shape[1] * BLOCK)
                history.far_x[...], history.far_y[...] = far_x, far_y
                rx, ry = block_radii(history)
                out = np.full_like(changed, 7)
                _replan_kernel(changed, far_x, far_y, out)
                assert np.array_equal(out, cross(changed, rx, ry)), (shape, p, top)
