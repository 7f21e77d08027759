"""The original's framing: the ship and the hologram bust as big on screen as in the original's
frame (../shared/reference/original_806x453.png, measured there by hand), and everything that
follows from their sizes: the hit sphere, the lasers' muzzle, the crosshair ahead of the ship.

Sizes on screen are the projected extents of the meshes' vertices (no rendering needed).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from game.assets.bust import make_bust
from game.assets.ship import hit_sphere, make_ship_mesh, nose_position
from game.render import scene as S
from game.render.uniforms import Camera
from game.sim import constants as C
from softgfx import transform as tf

W, H = 806, 453


@pytest.fixture(scope="module")
def ship():
    return make_ship_mesh()


@pytest.fixture(scope="module")
def bust():
    return make_bust(0)


def ship_model(x=C.SHIP_START_X, y=C.SHIP_START_Y):
    return tf.trs((x, y, C.SHIP_Z), (("y", S.SHIP_YAW),), (S.SHIP_SCALE,) * 3).astype(np.float64)


def to_world(model, points):
    p = np.asarray(points, np.float64).reshape(-1, 3)
    return (np.c_[p, np.ones(len(p))] @ model.T)[:, :3]


def to_screen(world):
    """Pixel coordinates (x right, y down) at 806x453 of world points (N, 3), and their clip w."""
    vp = Camera.game(W, H).view_proj.astype(np.float64)
    h = np.c_[world, np.ones(len(world))] @ vp.T
    x = (h[:, 0] / h[:, 3] * 0.5 + 0.5) * W
    y = (0.5 - h[:, 1] / h[:, 3] * 0.5) * H
    return x, y, h[:, 3]


def test_the_ship_fills_about_190_pixels_across_at_its_start(ship):
    x, y, _ = to_screen(to_world(ship_model(), ship.positions))
    assert 0.9 * 190 <= np.ptp(x) <= 1.1 * 190, np.ptp(x)
    assert abs((x.min() + x.max()) / 2 - W / 2) < 1.0        # centred, as the original
    # In the original's frame the hull spans rows ~295..380 there: the lower half of the frame,
    # all of it on screen.
    assert 280 <= y.min() and y.max() <= 420, (y.min(), y.max())


def test_the_bust_fills_the_lower_left_corner_as_in_the_original(bust):
    """The original's bust spans columns ~15..180 and rows ~295..435 of its frame as it turns."""
    widths, tops, bottoms = [], [], []
    for angle in np.linspace(0.0, 2 * math.pi, 24, endpoint=False):
        model = tf.trs(S.HOLOGRAM_POSITION, (("y", float(angle)),), (S.HOLOGRAM_SCALE,) * 3).astype(np.float64)
        x, y, _ = to_screen(to_world(model, bust.positions))
        assert x.min() >= 0.0 and x.max() < W / 3             # in the left third ...
        assert y.min() > H / 2 and y.max() <= H               # ... of the lower half, on screen
        widths.append(np.ptp(x))
        tops.append(y.min())
        bottoms.append(y.max())
    assert 0.9 * 165 <= np.median(widths) <= 1.1 * 165, np.median(widths)
    assert 280 <= min(tops) and max(tops) <= 310
    assert 420 <= min(bottoms) and max(bottoms) <= H


def test_the_score_digits_float_small_above_the_bust(bust):
    from game.assets import digits
    digit_top = S.DIGIT_POSITIONS[0][1] + S.DIGIT_SCALE * digits.HEIGHT / 2
    digit_bottom = S.DIGIT_POSITIONS[0][1] - S.DIGIT_SCALE * digits.HEIGHT / 2
    bust_top = S.HOLOGRAM_POSITION[1] + S.HOLOGRAM_SCALE * bust.positions[:, 1].max()
    assert digit_bottom >= bust_top - 0.1                      # above the head, touching at most
    assert digit_top - digit_bottom < 0.3 * S.HOLOGRAM_SCALE * np.ptp(bust.positions[:, 1])


def test_the_hit_sphere_is_the_ships_as_the_write_up_computes_it(ship):
    centre, radius = hit_sphere(ship)
    world_centre = to_world(ship_model(0.0, 0.0), centre)[0]
    assert world_centre[0] == pytest.approx(0.0, abs=1e-9)
    assert world_centre[1] == pytest.approx(C.SHIP_HIT_OFFSET_Y, abs=0.005)
    assert world_centre[2] == pytest.approx(C.SHIP_HIT_OFFSET_Z, abs=0.005)
    assert radius * S.SHIP_SCALE == pytest.approx(C.SHIP_HIT_RADIUS, abs=0.005)
    # It lies inside the hull's box, ahead of the ship's position (the hull is), and it is not
    # the box's enclosing sphere: an asteroid beside a wing tip misses.
    p = to_world(ship_model(0.0, 0.0), ship.positions)
    lo, hi = p.min(axis=0), p.max(axis=0)
    assert np.all(lo < world_centre) and np.all(world_centre < hi)
    assert C.SHIP_HIT_OFFSET_Z < 0.0
    assert C.SHIP_HIT_RADIUS < 0.5 * np.linalg.norm(hi - lo) * 0.6


def test_a_box_gives_its_mean_radius():
    """hit_sphere on a cube of side 2: centre 0, radius the cube surface's mean distance from it."""
    from game.assets.primitives import box
    centre, radius = hit_sphere(box())
    assert np.allclose(centre, 0.0, atol=1e-6)
    # Mean distance of a unit-half-width cube face from the centre: the integral of
    # sqrt(1 + u^2 + v^2) over [-1, 1]^2, divided by 4 (a two-triangle face samples it at the
    # triangles' centroids, so compare with that).
    c = np.array([[1 / 3, -1 / 3], [-1 / 3, 1 / 3]])
    expected = np.sqrt(1 + (c ** 2).sum(axis=1)).mean()
    assert radius == pytest.approx(expected, rel=1e-5)


def test_lasers_leave_from_the_nose(ship):
    nose = to_world(ship_model(0.0, 0.0), nose_position(ship))[0]
    assert nose[1] == pytest.approx(C.SHIP_NOSE_OFFSET_Y, abs=0.005)
    assert nose[2] == pytest.approx(C.SHIP_NOSE_OFFSET_Z, abs=0.005)
    assert nose[2] == pytest.approx(to_world(ship_model(0.0, 0.0), ship.positions)[:, 2].min(), abs=1e-9)

    from game.sim.tick_input import BIT_FIRE, TickInput
    from game.sim.world import World
    world = World(0, endless=True)
    world.step(TickInput.from_bits(BIT_FIRE))
    k = int(np.flatnonzero(world.las_active)[0])
    ship_pos = world.ship_pos
    # Fired this tick and moved one tick's worth toward -Z.
    assert world.las_pos[k, 0] == pytest.approx(ship_pos[0])
    assert world.las_pos[k, 1] == pytest.approx(ship_pos[1] + C.SHIP_NOSE_OFFSET_Y)
    assert world.las_pos[k, 2] == pytest.approx(ship_pos[2] + C.SHIP_NOSE_OFFSET_Z - C.LASER_SPEED * C.DT)


def test_the_crosshair_is_ahead_of_the_nose_and_above_the_hull_on_screen(ship):
    """Seen from above and behind (the ship in the lower third of its range) the crosshair shows above
    the hull; higher up the camera looks at the ship from below and the hull may cover it."""
    for x, y in ((C.SHIP_START_X, C.SHIP_START_Y), (C.SHIP_X_MIN, C.SHIP_Y_MIN), (C.SHIP_X_MAX, -3.0)):
        model = ship_model(x, y)
        hull = to_world(model, ship.positions)
        centre = np.array([x, y, C.SHIP_Z]) + S.CROSSHAIR_OFFSET
        assert centre[2] < hull[:, 2].min() - 1.0                 # ahead of the nose
        cross = centre + np.array([[dx, dy, 0.0] for dx in (-1, 1) for dy in (-1, 1)]) * S.CROSSHAIR_SIZE
        _, cy, _ = to_screen(cross)
        _, hy, _ = to_screen(hull)
        assert cy.max() < hy.min()                                # not hidden behind the hull


def test_the_ships_shadow_falls_on_the_ground_inside_the_shadow_map(ship):
    """The light's orthographic frustum (the original's) holds the whole hull wherever the ship
    flies but the last units at the right edge (x > 6), where the original's was cut off too."""
    light_vp = Camera.game(W, H).light_vp.astype(np.float64)
    for x in (C.SHIP_X_MIN, 0.0, 6.0):
        for y in (C.SHIP_Y_MIN, C.SHIP_Y_MAX):
            h = np.c_[to_world(ship_model(x, y), ship.positions), np.ones(len(ship.positions))] @ light_vp.T
            assert np.all(np.abs(h[:, :3] / h[:, 3:]) <= 1.0)
