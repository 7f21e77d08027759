"""Tests of the game simulation (game.sim): pools, motion, collisions, flash, rounds, determinism.

Expected values are the original game's figures written out here as literals (speeds per
second converted from its ~20 fps per-frame figures), not the module's own constants, so a
wrong constant fails a test.
"""

import math
import tracemalloc

import numpy as np
import pytest

from game.replay import world_state_digest
from game.sim import (
    EVENT_ASTEROID_SHOT, EVENT_GAME_OVER, EVENT_LASER_FIRED, EVENT_SHIP_HIT, NO_INPUT, Autopilot,
    TickInput, World,
)

DT = 1.0 / 60.0
AST_STEP = 40.0 * DT          # asteroid z advance per tick (2 units/frame at 20 fps)
LASER_STEP = 150.0 * DT       # laser z advance per tick
# The ship's hit sphere and the lasers' muzzle, from our hull at the original's size
# (tests/test_proportions.py derives them from the mesh).
HIT_Y, HIT_Z = 0.47, -2.28     # the centre above and ahead of the ship; its radius is 1.98
NOSE_Y, NOSE_Z = -0.14, -6.07

UP = TickInput(up=True)
DOWN = TickInput(down=True)
LEFT = TickInput(left=True)
RIGHT = TickInput(right=True)
FIRE = TickInput(fire=True)
RESTART = TickInput(restart=True)


def empty_world(seed=1, endless=False):
    """A world whose asteroids are all back in the pool (they stay there: no respawn while inactive)."""
    w = World(seed, endless=endless)
    w.ast_active[:] = False
    return w


def place(w, i, x, y, z, radius=1.0, alpha=1.0, scale_k=1.0):
    """Put asteroid slot i at (x, y, z) by hand, faded in."""
    w.ast_active[i] = True
    w.ast_pos[i] = (x, y, z)
    w.ast_radius[i] = radius
    w.ast_alpha[i] = alpha
    w.ast_scale_k[i] = scale_k


def steps(w, inp, n):
    for _ in range(n):
        w.step(inp)


# --- TickInput ------------------------------------------------------------------------------

def test_tick_input_bits_round_trip_and_are_shared():
    seen = set()
    for bits in range(64):
        t = TickInput.from_bits(bits)
        assert t.to_bits() == bits
        assert TickInput.from_bits(np.uint8(bits)) is t
        seen.add((t.up, t.down, t.left, t.right, t.fire, t.restart))
    assert len(seen) == 64
    assert TickInput(up=True).to_bits() == 1 and TickInput(down=True).to_bits() == 2
    assert TickInput(left=True).to_bits() == 4 and TickInput(right=True).to_bits() == 8
    assert FIRE.to_bits() == 16 and RESTART.to_bits() == 32
    for bad in (64, -1, 255, 1.0, "1", None):
        with pytest.raises(ValueError):
            TickInput.from_bits(bad)


# --- initial state and the random terms ---------------------------------------------------------

def test_initial_state():
    w = World(7)
    assert w.ship_pos.tolist() == [0.0, -4.0, 0.0]
    assert w.ship_pitch == 0.0 and w.ship_roll == 0.0
    assert w.score == 0 and w.hull == 3 and not w.game_over and w.flash == 0.0
    assert w.tick == 0 and w.time == 0.0
    assert w.ast_active.all() and not w.las_active.any() and not w.exp_active.any()
    assert w.ast_pos[:, 2].tolist() == [-141.0, -176.0, -211.0, -246.0]
    assert (w.ast_alpha == 0.0).all()
    assert len(set(w.ast_seed_serial.tolist())) == 4
    shapes = {"ast_active": (4,), "ast_pos": (4, 3), "ast_rot": (4, 3), "ast_spin": (4, 3),
              "ast_scale": (4, 3), "ast_scale_k": (4,), "ast_p": (4, 4), "ast_noise_k": (4,),
              "ast_desat": (4,), "ast_alpha": (4,), "ast_radius": (4,), "ast_seed_serial": (4,),
              "las_active": (10,), "las_pos": (10, 3), "exp_active": (8,), "exp_pos": (8, 3),
              "exp_frame": (8,), "exp_scale": (8,), "exp_roll": (8,), "ship_pos": (3,)}
    for name, shape in shapes.items():
        assert getattr(w, name).shape == shape, name


def test_first_wave_follows_the_documented_draw_order():
    """Slot k of the first wave uses uniforms 15k..15k+14 of default_rng(seed), mapped as documented."""
    seed = 12345
    w = World(seed)
    u = np.random.default_rng(seed).random(60).reshape(4, 15)
    for i in range(4):
        assert w.ast_pos[i, 0] == pytest.approx(-7.5 + 15.0 * u[i, 0], abs=1e-12)
        assert w.ast_pos[i, 1] == pytest.approx(-4.5 + 10.0 * u[i, 1], abs=1e-12)
        np.testing.assert_allclose(w.ast_spin[i], u[i, 2:5], atol=1e-12)
        k = 0.5 + 1.5 * u[i, 5]
        assert w.ast_scale_k[i] == pytest.approx(k, abs=1e-12)
        scale = (0.25 + 0.5 * u[i, 6:9]) * k
        np.testing.assert_allclose(w.ast_scale[i], scale, atol=1e-12)
        np.testing.assert_allclose(w.ast_p[i], 0.5 + u[i, 9:13], atol=1e-12)
        assert w.ast_noise_k[i] == pytest.approx(0.5 + u[i, 13], abs=1e-12)
        assert w.ast_desat[i] == pytest.approx(0.1 + 0.9 * u[i, 14], abs=1e-12)
        assert w.ast_radius[i] == pytest.approx(1.8 * k * scale.mean(), abs=1e-12)


def test_random_terms_stay_in_their_ranges_over_many_respawns():
    w = World(3)
    rng = np.random.default_rng(99)
    for n in range(500):
        w.asteroids.spawn(n % 4, -160.0, rng)
        i = n % 4
        assert -7.5 <= w.ast_pos[i, 0] <= 7.5 and -4.5 <= w.ast_pos[i, 1] <= 5.5
        assert w.ast_pos[i, 2] == -160.0
        assert ((0.0 <= w.ast_spin[i]) & (w.ast_spin[i] <= 1.0)).all()
        k = w.ast_scale_k[i]
        assert 0.5 <= k <= 2.0
        assert ((0.25 * k <= w.ast_scale[i]) & (w.ast_scale[i] <= 0.75 * k)).all()
        assert ((0.5 <= w.ast_p[i]) & (w.ast_p[i] <= 1.5)).all()
        assert 0.5 <= w.ast_noise_k[i] <= 1.5 and 0.1 <= w.ast_desat[i] <= 1.0
        assert w.ast_alpha[i] == 0.0 and (w.ast_rot[i] == 0.0).all()
    assert w.ast_seed_serial.max() == 4 + 499


# --- asteroid motion, fade-in, recycling ---------------------------------------------------------

def test_asteroids_fly_spin_and_recycle_past_z5():
    w = World(5)
    z0 = w.ast_pos[:, 2].copy()
    spin = w.ast_spin.copy()
    steps(w, NO_INPUT, 30)
    np.testing.assert_allclose(w.ast_pos[:, 2], z0 + 30 * AST_STEP, atol=1e-9)
    np.testing.assert_allclose(w.ast_rot, spin * 30 * DT, atol=1e-12)
    w = empty_world(5)
    place(w, 2, 0.0, 5.0, 4.9, alpha=1.0)        # far from the ship (no hit), about to pass z = 5
    serial = w.ast_seed_serial[2]
    w.step(NO_INPUT)
    assert w.ast_active[2] and w.ast_pos[2, 2] == -160.0
    assert w.ast_seed_serial[2] > serial and w.ast_alpha[2] == 0.0
    assert w.score == 0 and w.hull == 3


@pytest.mark.parametrize("z, rate", [(-150.0, 0.2), (-141.0, 0.2), (-100.0, 0.8), (-20.0, 0.8)])
def test_fade_in_rates(z, rate):
    """0.01/frame beyond z = -140 and 0.04/frame nearer, at 20 fps: 0.2/s and 0.8/s."""
    w = empty_world()
    place(w, 0, 7.0, 5.0, z - AST_STEP, alpha=0.0)   # z after the tick's move
    steps(w, NO_INPUT, 1)
    assert w.ast_alpha[0] == pytest.approx(rate * DT, rel=1e-9)
    w = empty_world()
    place(w, 0, 7.0, 5.0, -60.0, alpha=0.995)
    steps(w, NO_INPUT, 3)
    assert w.ast_alpha[0] == 1.0


def test_fade_in_from_spawn_takes_about_one_and_a_half_seconds():
    """From z = -160: 0.5 s at 0.2/s to z = -140 (alpha 0.1), then 0.9 / 0.8 s more."""
    w = empty_world()
    place(w, 0, 7.0, 5.0, -160.0, alpha=0.0)
    ticks = 0
    while w.ast_alpha[0] < 1.0:
        w.step(NO_INPUT)
        ticks += 1
    assert abs(ticks * DT - (0.5 + 0.9 / 0.8)) <= 2 * DT


# --- ship: speed, bounds, tilts ------------------------------------------------------------

def test_ship_speed_and_bounds():
    w = empty_world()
    steps(w, RIGHT, 30)
    assert w.ship_pos[0] == pytest.approx(8.5 * 0.5, abs=1e-9)
    steps(w, RIGHT, 120)
    assert w.ship_pos[0] == 7.5
    steps(w, LEFT, 240)
    assert w.ship_pos[0] == -7.5
    steps(w, UP, 30)
    assert w.ship_pos[1] == pytest.approx(-4.0 + 8.5 * 0.5, abs=1e-9)
    steps(w, UP, 120)
    assert w.ship_pos[1] == 3.7
    steps(w, DOWN, 240)
    assert w.ship_pos[1] == -5.5
    assert w.ship_pos[2] == 0.0
    steps(w, TickInput(up=True, down=True, left=True, right=True), 10)   # opposites cancel
    assert w.ship_pos.tolist() == [-7.5, -5.5, 0.0]


def test_tilt_rates_limits_and_signs():
    w = empty_world()
    steps(w, UP, 9)                                   # 0.15 s at 1 rad/s
    assert w.ship_pitch == pytest.approx(0.15, abs=1e-9)
    steps(w, UP, 60)
    assert w.ship_pitch == pytest.approx(0.3, abs=1e-12)
    steps(w, NO_INPUT, 6)                              # levels off at 1 rad/s
    assert w.ship_pitch == pytest.approx(0.2, abs=1e-9)
    steps(w, NO_INPUT, 60)
    assert w.ship_pitch == 0.0
    steps(w, DOWN, 60)
    assert w.ship_pitch == pytest.approx(-0.3, abs=1e-12)
    steps(w, LEFT, 60)                                 # left turn: positive roll (right wing up)
    assert w.ship_roll == pytest.approx(0.3, abs=1e-12)
    assert w.ship_pitch == pytest.approx(0.0, abs=1e-12)
    steps(w, RIGHT, 12)
    assert w.ship_roll == pytest.approx(0.1, abs=1e-9)
    steps(w, RIGHT, 60)
    assert w.ship_roll == pytest.approx(-0.3, abs=1e-12)
    steps(w, RIGHT, 1)
    assert w.ship_roll == pytest.approx(-0.3, abs=1e-12)   # held at the limit, never beyond


# --- lasers -------------------------------------------------------------------------------------

def test_holding_space_fires_once_and_each_press_fires_again():
    w = empty_world()
    steps(w, FIRE, 30)
    assert w.las_active.sum() == 1
    x, y = w.ship_pos[0], w.ship_pos[1]
    np.testing.assert_allclose(w.las_pos[0], (x, y + NOSE_Y, NOSE_Z - 30 * LASER_STEP), atol=1e-9)
    w.step(NO_INPUT)
    w.step(FIRE)
    assert w.las_active.sum() == 2
    assert w.events & EVENT_LASER_FIRED


def test_lasers_fire_round_robin_and_recycle_beyond_z_minus_200():
    w = empty_world()
    for shot in range(12):
        w.step(FIRE)
        w.step(NO_INPUT)
        assert w.las_active.sum() == min(shot + 1, 10)
    assert w.lasers.next_slot == 2              # 12 shots: slots 0..9, then 0, 1 reused
    w = empty_world()
    w.step(FIRE)
    # from the nose at z = -6.07, 2.5 units per tick: at -198.57 after 77 ticks, beyond -200 after 78
    steps(w, NO_INPUT, 76)
    assert w.las_active[0] and w.las_pos[0, 2] == pytest.approx(-6.07 - 77 * LASER_STEP)
    w.step(NO_INPUT)
    assert not w.las_active[0]


def test_laser_hit_scores_explodes_and_recycles():
    w = empty_world()
    place(w, 1, 0.0, -4.0, -40.0, radius=1.0, scale_k=1.5)
    serial = w.ast_seed_serial[1]
    w.step(FIRE)
    for _ in range(30):
        if w.score:
            break
        w.step(NO_INPUT)
    assert w.score == 1 and w.events & EVENT_ASTEROID_SHOT
    assert not w.las_active.any()
    assert w.exp_active.sum() == 1
    e = int(np.flatnonzero(w.exp_active)[0])
    assert w.exp_pos[e, 0] == 0.0 and w.exp_pos[e, 1] == -4.0
    assert -40.0 < w.exp_pos[e, 2] < -25.0
    assert w.exp_scale[e] == pytest.approx(3.0 * 1.5)
    assert 0.0 <= w.exp_roll[e] < 2 * math.pi
    assert w.ast_pos[1, 2] == -160.0 and w.ast_seed_serial[1] > serial and w.ast_alpha[1] == 0.0


@pytest.mark.parametrize("offset, hits", [(1.0 + 0.8 - 0.01, True), (1.0 + 0.8 + 0.01, False)])
def test_laser_hit_distance_is_one_plus_radius(offset, hits):
    w = empty_world()
    place(w, 0, offset, -4.0, -40.0, radius=0.8)
    w.step(FIRE)
    steps(w, NO_INPUT, 40)
    assert (w.score == 1) is hits


@pytest.mark.parametrize("start_z", np.linspace(-30.0, -33.2, 17).tolist())
def test_fast_lasers_do_not_tunnel_through_small_asteroids(start_z):
    """They close 3.17 units per tick; the smallest asteroid's hit distance is 1.225 (2.45 across)."""
    w = empty_world()
    place(w, 0, 0.0, -4.0, start_z, radius=0.225)
    w.step(FIRE)
    steps(w, NO_INPUT, 20)
    assert w.score == 1


def test_faint_asteroids_do_not_collide():
    w = empty_world()
    place(w, 0, 0.0, -4.0, -40.0, radius=1.0, alpha=0.0)
    w.step(FIRE)
    steps(w, NO_INPUT, 30)
    assert w.score == 0


# --- ship hits, flash, explosions ---------------------------------------------------------------

@pytest.mark.parametrize("offset, hits", [((3.47, 0.0, 0.0), True), ((3.49, 0.0, 0.0), False),
                                          ((0.0, -3.47, 0.0), True), ((0.0, 3.49, 0.0), False),
                                          ((0.0, 0.0, -3.47), True), ((0.0, 0.0, 3.49), False),
                                          ((2.0, 2.0, 2.0), True), ((2.02, 2.02, 2.02), False)])
def test_ship_hit_sphere(offset, hits):
    """Hit when |asteroid - (ship + (0, 0.47, -2.28))| < 1.98 + radius; radius 1.5 -> 3.48."""
    w = empty_world()
    cx, cy, cz = 0.0, -4.0 + HIT_Y, HIT_Z
    place(w, 3, cx + offset[0], cy + offset[1], cz + offset[2] - AST_STEP, radius=1.5)
    w.step(NO_INPUT)
    assert bool(w.events & EVENT_SHIP_HIT) is hits
    assert (w.hull == 2) is hits and (w.flash == 1.0) is hits
    if hits:
        assert w.ast_pos[3, 2] == -160.0 and w.exp_active.sum() == 1   # hits once, explodes


def test_faint_asteroid_does_not_hit_the_ship():
    w = empty_world()
    place(w, 0, 0.0, -4.0 + HIT_Y, HIT_Z - AST_STEP, radius=1.0, alpha=0.2)
    w.step(NO_INPUT)
    assert w.hull == 3 and w.flash == 0.0
    place(w, 0, 0.0, -4.0 + HIT_Y, HIT_Z - AST_STEP, radius=1.0, alpha=0.25)
    w.step(NO_INPUT)
    assert w.hull == 2


def hit_ship(w, slot=0):
    place(w, slot, w.ship_pos[0], w.ship_pos[1] + HIT_Y, HIT_Z - AST_STEP, radius=1.0)
    w.step(NO_INPUT)


def test_flash_fades_linearly_over_0_8_seconds():
    w = empty_world()
    hit_ship(w)
    assert w.flash == 1.0
    steps(w, NO_INPUT, 24)                            # 0.4 s later
    assert abs(w.flash - 0.5) <= DT / 0.8 + 1e-12
    steps(w, NO_INPUT, 12)                            # 0.6 s
    assert w.flash == pytest.approx(0.25, abs=DT / 0.8)
    steps(w, NO_INPUT, 13)
    assert w.flash == 0.0


def test_explosion_plays_64_frames_at_40_per_second():
    w = empty_world(endless=True)
    hit_ship(w)
    e = int(np.flatnonzero(w.exp_active)[0])
    assert w.exp_frame[e] == 0.0
    steps(w, NO_INPUT, 30)
    assert w.exp_frame[e] == pytest.approx(40.0 * 0.5)
    steps(w, NO_INPUT, 65)                            # 95 ticks: 63.33 frames
    assert w.exp_active[e]
    w.step(NO_INPUT)                                  # 96 ticks = 1.6 s = 64 frames
    assert not w.exp_active[e]


def test_explosion_pool_overwrites_round_robin():
    w = empty_world(endless=True)
    for n in range(11):
        hit_ship(w)
    assert w.exp_active.all() and w.explosions.next_slot == 11 % 8


# --- rounds: game over, restart, endless ------------------------------------------------------

def test_game_over_after_three_hits_then_restart():
    w = empty_world(seed=21)
    w.score = 5
    hit_ship(w)
    hit_ship(w)
    assert w.hull == 1 and not w.game_over
    hit_ship(w)
    assert w.hull == 0 and w.game_over and w.events & EVENT_GAME_OVER
    assert w.best_score == 5
    # gameplay stopped: keys ignored, no firing, no collisions; the clock runs on
    pos = w.ship_pos.copy()
    tick = w.tick
    place(w, 1, pos[0], pos[1] + HIT_Y, HIT_Z - AST_STEP)
    w.step(TickInput(right=True, fire=True))
    assert w.ship_pos.tolist() == pos.tolist() and not w.las_active.any()
    assert w.hull == 0 and w.tick == tick + 1
    steps(w, NO_INPUT, 20)
    assert not w.ast_active[1]                          # drifted past z = 5, not respawned
    first_wave_x = w.ast_pos[:, 0].copy()
    steps(w, RESTART, 5)                                # holding R restarts once
    assert w.round_number == 2 and w.tick == tick + 26
    assert not w.game_over and w.hull == 3 and w.score == 0 and w.flash == 0.0
    assert w.ship_pos.tolist() == [0.0, -4.0, 0.0] and w.best_score == 5
    assert w.ast_active.all()
    np.testing.assert_allclose(w.ast_pos[:, 2], [-141.0, -176.0, -211.0, -246.0]
                               + 5 * AST_STEP * np.ones(4), atol=1e-9)   # restart tick moves too
    assert not np.array_equal(w.ast_pos[:, 0], first_wave_x)


def test_restart_mid_round_counts_the_score_and_is_deterministic():
    a, b = World(4), World(4)
    for w in (a, b):
        w.score = 3
        w.step(RESTART)
        assert w.best_score == 3 and w.score == 0 and w.round_number == 2
    assert world_state_digest(a) == world_state_digest(b)
    c = World(4)
    assert world_state_digest(c) != world_state_digest(a)


def test_endless_mode_never_ends():
    w = empty_world(endless=True)
    for _ in range(10):
        hit_ship(w)
    assert w.hull == 3 and not w.game_over and w.flash == 1.0
    w = World(8, endless=True)
    pilot = Autopilot(8, lapse_rate=0.5, lapse_duration=4.0)
    hits = 0
    for _ in range(6000):
        w.step(pilot.decide(w))
        hits += bool(w.events & EVENT_SHIP_HIT)
        assert not w.game_over
    assert hits >= 3 and w.best_score == 0


# --- determinism -------------------------------------------------------------------------------

def random_inputs(seed, n):
    bits = np.random.default_rng(seed).integers(0, 32, n)   # no restart
    return [TickInput.from_bits(int(b)) for b in bits]


def test_same_seed_and_inputs_give_identical_states():
    inputs = random_inputs(0, 3000)
    a, b, c = World(42), World(42), World(43)
    for inp in inputs:
        a.step(inp)
        b.step(inp)
        c.step(inp)
    assert world_state_digest(a) == world_state_digest(b)
    assert world_state_digest(a) != world_state_digest(c)
    for (name, x), (_, y) in zip(a.state_arrays(), b.state_arrays()):
        assert x.tobytes() == y.tobytes(), name
    d = World(42)
    changed = inputs[:-10] + [TickInput.from_bits(b ^ 3) for b in (1, 1, 1, 1, 1, 2, 2, 2, 2, 2)]
    for inp in changed:
        d.step(inp)
    assert world_state_digest(d) != world_state_digest(a)


# --- pools never grow, memory stays flat -----------------------------------------------------

def test_pools_keep_their_arrays_and_memory_stays_flat_over_10000_ticks():
    w = World(11)
    pilot = Autopilot(11, lapse_rate=0.2, lapse_duration=3.0)
    arrays = {name: (id(a), a.shape, a.dtype) for name, a in w.state_arrays()}
    for _ in range(600):
        w.step(pilot.decide(w))
    tracemalloc.start()
    try:
        base, _ = tracemalloc.get_traced_memory()
        for _ in range(10_000):
            w.step(pilot.decide(w))
        current, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert current - base < 4096
    assert {name: (id(a), a.shape, a.dtype) for name, a in w.state_arrays()} == arrays
    assert w.asteroids.size == 4 and w.lasers.size == 10 and w.explosions.size == 8


# --- the autopilot -----------------------------------------------------------------------------

def test_autopilot_shoots_asteroids():
    w = World(2024)
    pilot = Autopilot(2024)
    fired = explosions = 0
    for _ in range(1800):
        inp = pilot.decide(w)
        assert isinstance(inp, TickInput)
        w.step(inp)
        fired += bool(w.events & EVENT_LASER_FIRED)
        explosions = max(explosions, int(w.exp_active.sum()))
    assert fired >= 5 and explosions >= 1 and w.score >= 1
    assert w.hull == 3                                   # an attentive autopilot dodges


def test_autopilot_is_deterministic():
    digests = []
    for _ in range(2):
        w, pilot = World(5), Autopilot(6, lapse_rate=0.3)
        for _ in range(1500):
            w.step(pilot.decide(w))
        digests.append(world_state_digest(w))
    assert digests[0] == digests[1]


def test_autopilot_dodges_an_asteroid_heading_for_the_ship():
    """2.5 off the ship's line: it would hit (< 2 + 1) but a laser cannot (not < 1 + 1)."""
    for piloted in (False, True):
        w = empty_world()
        pilot = Autopilot(1)
        place(w, 0, 2.5, -4.0, -40.0, radius=1.0)
        for _ in range(90):
            w.step(pilot.decide(w) if piloted else NO_INPUT)
        assert (w.hull == 3) is piloted
        assert w.score == 0
