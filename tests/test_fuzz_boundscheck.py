"""Random and extreme geometry through every raster path with numba's bounds checks on.

The same script runs twice, in fresh processes: once with NUMBA_BOUNDSCHECK=1 (its own cache:
checked machine code) and once without. Every case prints a digest of its colour and depth
targets; the two runs must print the same digests (a bounds check that fires raises, and checked
code that computed something else would show), and every depth must be a number.

The cases reach: the forward raster in one pass and in pieces (raster.ONE_PASS_MAX_FRAGMENTS set
to 0, checked against the one-pass picture in the same run), the visibility buffer, alpha and
additive blending, scissors of random blocks, the guard band (coordinates up to 1e30 and
3.4e38), NaN and Inf, w <= 0, degenerate and huge triangles, framebuffers from 1x1 to 300x200
and tiles from 4 to 64 pixels.
"""
from __future__ import annotations

import tempfile

import pytest

from conftest import run_python

FUZZ_SCRIPT = r'''
import hashlib, sys
import numpy as np
sys.path.insert(0, "tests")
from raster_helpers import COUNTING, passthrough_mesh
from softgfx import raster
from softgfx.blocks import BLOCK
from softgfx.pipeline import DrawState, Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer

ONE_PASS = raster.ONE_PASS_MAX_FRAGMENTS
STATES = (COUNTING, DrawState(cull="none"), DrawState(blend="alpha", depth_write=False),
          DrawState(), DrawState(cull="front", depth_test="less"), DrawState(blend="add", depth_test="lequal"))
specials = np.array([0.0, -0.0, 1e-30, -1e-30, 1e30, -1e30, 3.4e38, -3.4e38, np.nan, np.inf, -np.inf,
                     1.0, -1.0, 2e4, -2e4])


def geometry(rng, kind):
    if kind == "random":
        n = int(rng.integers(3, 60))
        clip = rng.normal(0, [1.5, 1.5, 1.5, 1.0], (n, 4))
        clip[:, 3] = np.abs(clip[:, 3]) + 0.01
        m = rng.random((n, 4)) < 0.15
        clip[m] = rng.choice(specials, m.sum())
        idx = rng.integers(0, n, (int(rng.integers(1, 120)), 3))
    elif kind == "huge":          # big triangles, many fragments: past the one-pass limit when it is 0
        n = int(rng.integers(3, 30))
        clip = np.c_[rng.uniform(-3, 3, (n, 2)), rng.uniform(-0.9, 0.9, n), np.ones(n)]
        clip[rng.random(n) < 0.2, 0] *= 1e5                      # far past the guard band
        clip[rng.random(n) < 0.1, 3] = rng.choice([0.0, -0.5])   # at / behind the eye
        idx = rng.integers(0, n, (int(rng.integers(1, 40)), 3))
    else:                         # degenerate: repeated vertices, collinear points, slivers
        n = int(rng.integers(3, 20))
        base = rng.uniform(-1.2, 1.2, (n, 2))
        clip = np.c_[base, rng.uniform(-1, 1, n), np.ones(n)]
        clip[1::3, :2] = clip[0::3, :2][:len(clip[1::3])]        # a repeated position
        clip[2::3, :2] = clip[0::3, :2][:len(clip[2::3])] + 1e-7
        idx = np.c_[rng.integers(0, n, 40), rng.integers(0, n, 40), rng.integers(0, n, 40)]
        idx[::4, 1] = idx[::4, 0]                                  # a repeated index
    colors = rng.uniform(0, 1, (n, 4))
    return clip, idx, colors


def run_case(rng, case, kind, pieces):
    w, h = (int(rng.integers(1, 300)), int(rng.integers(1, 200))) if kind == "huge" else \
        (int(rng.integers(1, 70)), int(rng.integers(1, 50)))
    clip, idx, colors = geometry(rng, kind)
    tile = int(rng.choice([4, 8, 16, 64]))
    scissor = None
    if case % 2:   # half the cases scissored to random blocks
        cols, rows = -(-w // BLOCK), -(-h // BLOCK)
        scissor = (rng.random((rows, cols)) < 0.5).astype(np.uint8)
    states = [STATES[i] for i in rng.permutation(len(STATES))[:int(rng.integers(2, len(STATES) + 1))]]
    outs = []
    for limit in ((0, ONE_PASS) if pieces else (ONE_PASS,)):
        raster.ONE_PASS_MAX_FRAGMENTS = limit
        fb = Framebuffer.create(w, h, colors=2)
        fb.clear(color=(0.1, 0.2, 0.3, 0.5), depth=1.0)
        fb.scissor = scissor
        fb.clear(color=(0.0, 0.0, 0.0, 0.0), depth=1.0)
        pipe = Pipeline(tile_size=tile)
        for state in states:
            pipe.draw(fb, PASSTHROUGH, passthrough_mesh(clip, idx, colors), state=state)
        pipe.finish(fb)
        raster.ONE_PASS_MAX_FRAGMENTS = ONE_PASS
        assert not np.isnan(fb.depth.data).any(), case
        d = hashlib.sha256()
        for t in fb.colors:
            d.update(t.data.tobytes())
        d.update(fb.depth.data.tobytes())
        outs.append((d.hexdigest()[:16], pipe.stats.fragments_passed))
    if pieces:   # the piecewise raster gives the one-pass picture
        assert outs[0] == outs[1], (case, outs)
    return outs[0]


rng = np.random.default_rng(20240521)
fragments = 0
for case in range(CASES):
    kind = ("random", "huge", "degenerate")[case % 3]
    digest, passed = run_case(rng, case, kind, pieces=(case % 4 < 2))
    fragments += passed
    print(case, kind, digest)
print("fragments", fragments)
'''

CASES = 90


def run(env, cases=CASES):
    return run_python(FUZZ_SCRIPT.replace("CASES", str(cases)), env=env, timeout=2400)


@pytest.mark.slow
def test_fuzzed_geometry_under_numba_boundscheck_matches_the_unchecked_run():
    with tempfile.TemporaryDirectory() as cache:
        checked = run({"NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": cache})
    unchecked = run({"NUMBA_BOUNDSCHECK": "0"})
    lines = checked.strip().splitlines()
    assert len(lines) == CASES + 1
    assert int(lines[-1].split()[1]) > 100_000, "the fuzz drew too few fragments to mean much"
    assert checked == unchecked


def test_the_fuzz_script_runs_a_few_cases_unchecked():
    """The script itself, a few cases, in the default suite (so that a change that breaks it shows
    before the slow run)."""
    out = run({}, cases=6)
    assert len(out.strip().splitlines()) == 7
