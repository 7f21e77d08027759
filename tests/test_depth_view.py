"""Fig. 6's depth map: what was drawn is stretched over its own depth range, the cleared rest white."""
from __future__ import annotations

import numpy as np

from game.render.frame import depth_view


def test_drawn_depths_span_black_to_white_and_the_background_stays_white():
    d = np.ones((4, 5), np.float32)
    d[1, 1:4] = [0.3, 0.3015, 0.303]          # a ship's few thousandths of depth range
    img = depth_view(d)
    assert img.dtype == np.float32 and img.shape == d.shape
    np.testing.assert_allclose(img[1, 1:4], [0.0, 0.5, 1.0], atol=1e-3)
    assert np.all(img[d == 1.0] == 1.0)


def test_one_depth_is_black_and_nothing_drawn_is_white():
    d = np.ones((3, 3), np.float32)
    assert np.all(depth_view(d) == 1.0)
    d[0, 0] = d[2, 2] = 0.7
    img = depth_view(d)
    assert img[0, 0] == 0.0 and img[2, 2] == 0.0 and img[1, 1] == 1.0


def test_the_figure_shows_the_ships_depth_in_many_grey_levels():
    from game.flight import FLIGHT_SEED, first_busy_tick, fly
    from game.render import GameRenderer
    tick = first_busy_tick(FLIGHT_SEED)
    world = next(w for w in fly(FLIGHT_SEED, tick) if w.tick == tick)
    img = GameRenderer(96, 96, debug_view="shadow_map").render(world)
    grey = img[..., 0]
    assert np.array_equal(grey, img[..., 1]) and np.array_equal(grey, img[..., 2])
    drawn = grey < 255
    assert 0.02 < drawn.mean() < 0.5                 # the ship, on white
    assert grey.min() < 20                           # its nearest points near black ...
    assert len(np.unique(grey[drawn])) > 20          # ... and a range of greys, not one level
