"""The top-left fill rule on hand-made cases: pixel centres exactly on edges and vertices."""
from __future__ import annotations

import numpy as np
import pytest

from raster_helpers import coverage_counts, window_to_clip

W, H = 8, 8


def covered(tris_window, tile=4):
    pts = np.array([p for t in tris_window for p in t], np.float64)
    idx = np.arange(len(pts)).reshape(-1, 3)
    return coverage_counts(window_to_clip(pts, W, H), idx, W, H, tile=tile)


def pixels(counts):
    """Set of (x, y) pixels hit, y counted up from the bottom row."""
    return {(int(x), int(y)) for y, x in np.argwhere(counts > 0)}


SQUARE = [(2.5, 2.5), (5.5, 2.5), (5.5, 5.5), (2.5, 5.5)]  # corners on pixel centres


@pytest.mark.parametrize("winding", ["ccw", "cw"])
@pytest.mark.parametrize("diagonal", [0, 1])
def test_square_on_pixel_centres_takes_left_and_top_edges(winding, diagonal):
    a, b, c, d = SQUARE
    tris = [(a, b, c), (a, c, d)] if diagonal == 0 else [(a, b, d), (b, c, d)]
    if winding == "cw":
        tris = [(t[0], t[2], t[1]) for t in tris]
    counts = covered(tris)
    # Left edge x = 2.5 and top edge y = 5.5 are in; right edge x = 5.5 and bottom edge y = 2.5 are out.
    expected = {(x, y) for x in (2, 3, 4) for y in (3, 4, 5)}
    assert pixels(counts) == expected
    assert counts.max() == 1, "the diagonal through pixel centres was drawn twice"


def test_horizontal_edges_top_in_bottom_out():
    # A triangle with a horizontal top edge on the row of centres y = 4.5, apex below.
    counts = covered([((1.0, 0.2), (6.5, 4.5), (1.5, 4.5))])
    assert any(y == 4 for _, y in pixels(counts)), "pixels on a top edge must be drawn"
    # The same edge as a bottom edge (apex above): the row y = 4.5 is not drawn.
    counts = covered([((1.5, 4.5), (6.5, 4.5), (1.0, 7.9))])
    assert not any(y == 4 for _, y in pixels(counts)), "pixels on a bottom edge must not be drawn"


def test_vertical_edges_left_in_right_out():
    counts = covered([((3.5, 0.5), (7.9, 4.0), (3.5, 7.5))])  # vertical left edge on x = 3.5
    assert any(x == 3 for x, _ in pixels(counts))
    counts = covered([((3.5, 0.5), (3.5, 7.5), (0.1, 4.0))])  # vertical right edge on x = 3.5
    assert not any(x == 3 for x, _ in pixels(counts))


def test_vertex_on_a_pixel_centre_shared_by_four_triangles_is_drawn_once():
    c = (4.5, 4.5)
    ring = [(4.5, 1.0), (8.0, 4.5), (4.5, 8.0), (1.0, 4.5)]
    tris = [(c, ring[k], ring[(k + 1) % 4]) for k in range(4)]
    counts = covered(tris)
    assert counts[4, 4] == 1
    assert counts.max() == 1


def test_thin_triangle_between_centres_draws_nothing():
    counts = covered([((0.6, 0.6), (7.4, 0.6), (7.4, 0.9))])
    assert counts.sum() == 0


def test_degenerate_triangles_draw_nothing():
    counts = covered([((1.0, 1.0), (5.0, 5.0), (3.0, 3.0)), ((2.5, 2.5), (2.5, 2.5), (6.0, 1.0))])
    assert counts.sum() == 0


@pytest.mark.parametrize("offset,column_in", [(0.0, True), (1 / 1024, True), (-1 / 1024, True),
                                              (-1 / 512, True), (1 / 512, False), (1 / 256, False),
                                              (-1 / 256, True)])
def test_subpixel_snapping_decides_an_edge_beside_a_centre(offset, column_in):
    """A vertical left edge at x = 3.5 + offset, beside the centres of column 3: vertices are
    snapped to the nearest 1/256 pixel (a tie, 1/512, goes up), so within 1/1024 the edge is on
    the centres (a left edge: drawn), at +1/512 it snaps to 3.5 + 1/256 (not drawn). Without
    snapping, +1/1024 would leave the column out; with 4 sub-pixel bits +1/256 would keep it."""
    x = 3.5 + offset
    counts = covered([((x, 0.5), (7.9, 4.0), (x, 7.5))])
    assert bool(counts[1:7, 3].all()) is column_in and (column_in or not counts[:, 3].any())
    assert counts[1:7, 4].all()
