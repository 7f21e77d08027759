"""softgfx's coverage against an exact reference rasterizer (tests/coverage_oracle.py).

Two paths are compared with the oracle pixel for pixel:
- the forward (blended) raster: additive blending of alpha 1 counts the triangles at each pixel;
- the deferred (visibility buffer) raster: opaque triangles at strictly increasing depths, each
  with its index as its colour, so each pixel shows the first triangle that covers it.

Test inputs are on a 1/1024-pixel lattice (finer than the 1/256 snapping grid, so snapping and
its ties decide), with w a power of two (so the viewport transform is exact in float64 and the
oracle's exact positions are everyone's), reaching far outside the screen but inside the guard
band (no clipping: tests/test_clipping.py covers that).
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

import coverage_oracle as oracle
from raster_helpers import coverage_counts, passthrough_mesh
from softgfx.pipeline import DrawState, Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer

LATTICE = 1024          # test coordinates are multiples of 1/LATTICE pixel
W_CHOICES = (1.0, 2.0, 0.5, 4.0, 0.25)
TILES = (4, 7, 16, 64)

# How many triangles each oracle comparison saw (printed at the end of the module, for the record).
CASES: dict[str, int] = {}


def to_clip(window_units: np.ndarray, width: int, height: int, w=None, z=None) -> np.ndarray:
    """(N, 2) window positions in 1/LATTICE pixel to float32-exact clip positions (N, 4)."""
    xy = np.asarray(window_units, np.float64) / LATTICE
    n = len(xy)
    w = np.ones(n) if w is None else np.asarray(w, np.float64)
    z = np.zeros(n) if z is None else np.asarray(z, np.float64)
    clip = np.empty((n, 4), np.float64)
    clip[:, 0] = (xy[:, 0] / width * 2.0 - 1.0).astype(np.float32) * w
    clip[:, 1] = (xy[:, 1] / height * 2.0 - 1.0).astype(np.float32) * w
    clip[:, 2] = (z * w).astype(np.float32)
    clip[:, 3] = w
    return clip.astype(np.float32)


def exact_inputs(clip, width, height) -> bool:
    return all(oracle.float64_projection_is_exact(v, width, height) for v in clip)


def count(name: str, n: int) -> None:
    CASES[name] = CASES.get(name, 0) + n


def check_counts(name, clip, idx, width, height, tile):
    """The forward raster's counts equal the oracle's, everywhere."""
    want = oracle.coverage(oracle.snapped_triangles(clip, idx, width, height), width, height)
    got = coverage_counts(clip, idx, width, height, tile=tile)
    bad = np.argwhere(got != want)
    assert bad.size == 0, (f"{name}: {len(bad)} pixels differ from the oracle, e.g. (row, col) "
                           f"{bad[:6].tolist()}: got {[got[tuple(b)] for b in bad[:6]]}, "
                           f"expected {[want[tuple(b)] for b in bad[:6]]}")
    count(name, len(idx))
    return want


def check_first_cover(name, clip, idx, width, height, tile):
    """The deferred raster: each triangle its own vertices, colour = its index + 1, depth rising
    with its index (LESS: the first one that covers a pixel keeps it), against the oracle."""
    idx = np.asarray(idx).reshape(-1, 3)
    n = len(idx)
    verts = clip[idx.ravel()].astype(np.float64)
    w = verts[:, 3]
    z_ndc = np.repeat(-0.9 + 1.8 * (np.arange(n) + 0.5) / max(n, 1), 3)
    verts[:, 2] = z_ndc * w
    colors = np.zeros((3 * n, 4), np.float32)
    colors[:, 0] = np.repeat(np.arange(n) + 1, 3)
    colors[:, 3] = 1.0
    fb = Framebuffer.create(width, height, colors=1)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    pipe = Pipeline(tile_size=tile)
    pipe.draw(fb, PASSTHROUGH, passthrough_mesh(verts.astype(np.float32), np.arange(3 * n).reshape(-1, 3), colors),
              state=DrawState(depth_test="less", cull="none"))
    pipe.finish(fb)
    got = np.rint(fb.colors[0].data[:, :, 0]).astype(np.int64) - 1
    want = oracle.first_cover(oracle.snapped_triangles(verts.astype(np.float32), np.arange(3 * n), width, height),
                              width, height)
    bad = np.argwhere(got != want)
    assert bad.size == 0, (f"{name} (opaque): {len(bad)} pixels differ, e.g. (row, col) {bad[:6].tolist()}: "
                           f"got {[got[tuple(b)] for b in bad[:6]]}, expected {[want[tuple(b)] for b in bad[:6]]}")
    count(name + " (opaque)", n)


# ------------------------------------------------------------------------------------ strategies

sizes = st.tuples(st.integers(1, 72), st.integers(1, 56))


@st.composite
def random_triangles(draw):
    """Triangles of both windings anywhere from far off screen to inside it, sub-pixel vertices."""
    width, height = draw(sizes)
    n = draw(st.integers(1, 14))
    spread = draw(st.sampled_from([2, 20, 400, 3000]))   # pixels beyond the screen a vertex may be
    xs = st.integers(-spread * LATTICE, (width + spread) * LATTICE)
    ys = st.integers(-spread * LATTICE, (height + spread) * LATTICE)
    pts = np.array(draw(st.lists(st.tuples(xs, ys), min_size=3 * n, max_size=3 * n)), np.int64)
    w = np.array(draw(st.lists(st.sampled_from(W_CHOICES), min_size=3 * n, max_size=3 * n)))
    return width, height, to_clip(pts, width, height, w), np.arange(3 * n).reshape(-1, 3)


@st.composite
def rectangles_on_centres(draw):
    """Axis-aligned rectangles whose corners are pixel centres, split by either diagonal, either
    winding, overlapping one another: every covered centre on their edges is a tie."""
    width, height = draw(st.integers(2, 40)), draw(st.integers(2, 40))
    pts, tris = [], []
    for _ in range(draw(st.integers(1, 6))):
        i0, i1 = sorted(draw(st.tuples(st.integers(-3, width + 2), st.integers(-3, width + 2))))
        j0, j1 = sorted(draw(st.tuples(st.integers(-3, height + 2), st.integers(-3, height + 2))))
        corners = [(i0, j0), (i1, j0), (i1, j1), (i0, j1)]
        base = len(pts)
        pts += [((2 * i + 1) * LATTICE // 2, (2 * j + 1) * LATTICE // 2) for i, j in corners]
        a, b, c, d = range(base, base + 4)
        halves = [(a, b, c), (a, c, d)] if draw(st.booleans()) else [(a, b, d), (b, c, d)]
        if draw(st.booleans()):
            halves = [(t[0], t[2], t[1]) for t in halves]
        tris += halves
    return width, height, to_clip(np.array(pts), width, height), np.array(tris)


@st.composite
def edges_near_centres(draw):
    """Triangles with an edge through, or 1/1024, 1/512 (a snapping tie) or 3/1024 px beside, a
    pixel centre: the snapping to 1/256 decides whether the centre is on the edge."""
    width, height = draw(st.integers(4, 40)), draw(st.integers(4, 40))
    pts = []
    for _ in range(draw(st.integers(1, 8))):
        cx = (2 * draw(st.integers(0, width - 1)) + 1) * LATTICE // 2
        cy = (2 * draw(st.integers(0, height - 1)) + 1) * LATTICE // 2
        # Direction of the edge through the centre: axis-aligned, diagonal, or some lattice slope.
        dx, dy = draw(st.sampled_from([(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 3), (-3, 2)]))
        t0, t1 = draw(st.integers(1, 6)), draw(st.integers(1, 6))
        off = draw(st.sampled_from([-3, -2, -1, 0, 1, 2, 3]))          # 1/1024 px
        ox, oy = draw(st.sampled_from([(off, 0), (0, off), (off, off)]))
        p = (cx + t0 * dx * LATTICE + ox, cy + t0 * dy * LATTICE + oy)
        q = (cx - t1 * dx * LATTICE + ox, cy - t1 * dy * LATTICE + oy)
        side = draw(st.sampled_from([1, -1])) * draw(st.integers(1, 5)) * LATTICE
        r = (cx + side * -dy // max(abs(dx), abs(dy), 1) + draw(st.integers(-900, 900)),
             cy + side * dx // max(abs(dx), abs(dy), 1) + draw(st.integers(-900, 900)))
        pts += [p, q, r] if draw(st.booleans()) else [q, p, r]
    n = len(pts) // 3
    return width, height, to_clip(np.array(pts), width, height), np.arange(3 * n).reshape(-1, 3)


@st.composite
def slivers(draw):
    """Long thin triangles: the third vertex within a few 1/1024 px of the line of the other two."""
    width, height = draw(st.integers(4, 64)), draw(st.integers(4, 48))
    pts = []
    for _ in range(draw(st.integers(1, 10))):
        a = (draw(st.integers(-20 * LATTICE, (width + 20) * LATTICE)),
             draw(st.integers(-20 * LATTICE, (height + 20) * LATTICE)))
        b = (draw(st.integers(-20 * LATTICE, (width + 20) * LATTICE)),
             draw(st.integers(-20 * LATTICE, (height + 20) * LATTICE)))
        k = draw(st.integers(1, 15))
        m = (a[0] + (b[0] - a[0]) * k // 16 + draw(st.integers(-6, 6)),
             a[1] + (b[1] - a[1]) * k // 16 + draw(st.integers(-6, 6)))
        pts += [a, b, m]
    n = len(pts) // 3
    return width, height, to_clip(np.array(pts), width, height), np.arange(3 * n).reshape(-1, 3)


# ------------------------------------------------------------------------------------ property tests

@settings(max_examples=150)
@given(random_triangles(), st.sampled_from(TILES))
def test_random_triangles_match_the_oracle(case, tile):
    width, height, clip, idx = case
    assume(exact_inputs(clip, width, height))
    check_counts("random triangles", clip, idx, width, height, tile)


@settings(max_examples=60)
@given(random_triangles(), st.sampled_from(TILES))
def test_random_triangles_first_cover_matches_the_oracle(case, tile):
    width, height, clip, idx = case
    assume(exact_inputs(clip, width, height))
    check_first_cover("random triangles", clip, idx, width, height, tile)


@settings(max_examples=120)
@given(rectangles_on_centres(), st.sampled_from(TILES))
def test_rectangles_with_corners_on_centres_match_the_oracle(case, tile):
    width, height, clip, idx = case
    want = check_counts("rectangles on centres", clip, idx, width, height, tile)
    # (a premise check of the oracle itself: two halves of a rectangle never cover a centre twice)
    assert want.max() <= len(idx) // 2
    check_first_cover("rectangles on centres", clip, idx, width, height, tile)


@settings(max_examples=150)
@given(edges_near_centres(), st.sampled_from(TILES))
def test_edges_within_a_512th_of_a_centre_match_the_oracle(case, tile):
    width, height, clip, idx = case
    check_counts("edges near centres", clip, idx, width, height, tile)
    check_first_cover("edges near centres", clip, idx, width, height, tile)


@settings(max_examples=100)
@given(slivers(), st.sampled_from(TILES))
def test_slivers_match_the_oracle(case, tile):
    width, height, clip, idx = case
    check_counts("slivers", clip, idx, width, height, tile)


# ------------------------------------------------------------------------------------ seeded bulk cases

def jittered_mesh(rng, width, height, nx, ny):
    """A grid of shared-edge triangles over and beyond the screen, inner vertices jittered on the
    1/1024 lattice, diagonals and windings mixed."""
    xs = np.linspace(-4 * LATTICE, (width + 4) * LATTICE, nx + 1).round().astype(np.int64)
    ys = np.linspace(-4 * LATTICE, (height + 4) * LATTICE, ny + 1).round().astype(np.int64)
    X, Y = np.meshgrid(xs, ys)
    step = min(xs[1] - xs[0], ys[1] - ys[0])
    inner = np.zeros(X.shape, bool)
    inner[1:-1, 1:-1] = True
    jitter = int(step * 0.3)
    X = X + np.where(inner, rng.integers(-jitter, jitter + 1, X.shape), 0)
    Y = Y + np.where(inner, rng.integers(-jitter, jitter + 1, Y.shape), 0)
    # Some inner vertices exactly on a pixel centre or corner: edges through many centres.
    on_grid = inner & (rng.random(X.shape) < 0.3)
    X = np.where(on_grid, (X // (LATTICE // 2)) * (LATTICE // 2), X)
    Y = np.where(on_grid, (Y // (LATTICE // 2)) * (LATTICE // 2), Y)
    idx = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            pair = [[a, b, d], [a, d, c]] if (i + j) % 2 else [[a, b, c], [c, b, d]]
            idx += [t if rng.random() < 0.5 else [t[0], t[2], t[1]] for t in pair]
    return np.stack([X.ravel(), Y.ravel()], 1), np.array(idx)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_jittered_shared_edge_mesh_matches_the_oracle(seed):
    rng = np.random.default_rng(seed)
    width, height = 97, 61
    pts, idx = jittered_mesh(rng, width, height, 19, 13)
    w = rng.choice(W_CHOICES, len(pts))
    clip = to_clip(pts, width, height, w)
    assert exact_inputs(clip, width, height)
    want = check_counts("jittered mesh", clip, idx, width, height, tile=int(rng.choice(TILES)))
    assert (want == 1).all(), "the oracle itself: a tiling covers every centre once"
    check_first_cover("jittered mesh", clip, idx, width, height, tile=16)


@pytest.mark.parametrize("seed", [10, 11])
def test_many_random_triangles_match_the_oracle(seed):
    """Bulk: 1,500 random triangles per seed in one draw, both windings, sub-pixel vertices."""
    rng = np.random.default_rng(seed)
    width, height = 83, 57
    n = 1500
    centre = rng.uniform([-10, -10], [width + 10, height + 10], (n, 1, 2))
    size = rng.choice([0.3, 2.0, 8.0, 40.0], (n, 1, 1))
    pts = np.rint((centre + rng.normal(0, 1, (n, 3, 2)) * size) * LATTICE).astype(np.int64).reshape(-1, 2)
    clip = to_clip(pts, width, height, rng.choice(W_CHOICES, 3 * n))
    assert exact_inputs(clip, width, height)
    check_counts("bulk random", clip, np.arange(3 * n).reshape(-1, 3), width, height, tile=int(rng.choice(TILES)))


def test_the_oracle_counts_are_reported():
    """Runs last in the module (pytest keeps file order): prints how many triangles each oracle
    comparison above saw (pytest -s shows it)."""
    print("\ncoverage oracle cases (triangles compared):", CASES)
    assert all(v > 0 for v in CASES.values())
