"""World: the whole SpaceFlight game state and its fixed-step update, independent of rendering.

One `World.step(TickInput)` advances the game by DT = 1/60 s. Everything a renderer needs is
plain attributes: numpy arrays allocated once in __init__ and updated in place (never
reallocated, so a renderer may keep references to them), plus Python scalars.

Conventions
-----------
Right-handed world, +Y up, the camera looks toward -Z; the ship sits in the plane z = 0 with its
nose toward -Z, asteroids come from far -Z toward +Z, lasers fly toward -Z.

- ship_pitch: the right-handed rotation angle about +X. With the nose along -Z a positive angle
  lifts the nose, so holding W (moving up) pitches toward +SHIP_TILT_MAX, S toward -SHIP_TILT_MAX.
- ship_roll: the right-handed rotation angle about +Z (the flight axis). A positive angle lifts
  the right wing (+X side) and lowers the left one - banking into a left turn - so holding A
  (moving left) rolls toward +SHIP_TILT_MAX, D toward -SHIP_TILT_MAX.
  A model matrix is T(ship_pos) . Rx(ship_pitch) . Rz(ship_roll) . (the model's own yaw and scale).
- Tilts follow the keys (not the motion: pushing against a bound still tilts); with both or
  neither key of a pair held, that tilt levels off. Rates are SHIP_TILT_RATE either way.

Order of one tick
-----------------
1. Key-down edges: fire and restart are edge-triggered (holding a key acts once). A restart edge
   starts a new round first (any time; a game-over screen is the usual case), then the tick
   goes on normally.
2. Clock: tick += 1, time = tick * DT (time and tick run on across rounds).
3. Ship: moves at SHIP_SPEED in x and y, clamped to its bounds; pitch and roll move toward
   their targets. After a game over the keys are ignored (the ship stays, tilts level off).
4. A fire edge launches the next laser from the ship's nose (not after a game over).
5. Lasers fly (the one just fired included) and retire beyond LASER_RETIRE_Z.
6. Asteroids fly, spin and fade in; those past ASTEROID_RETIRE_Z are respawned at
   ASTEROID_SPAWN_Z (after a game over they are retired instead, so the field empties out).
7. Explosions animate; the flash fades (linearly, 1 -> 0 over FLASH_DURATION).
8. Collisions (not after a game over), only with *collidable* asteroids: active and faded in to
   alpha >= ASTEROID_COLLIDE_MIN_ALPHA (an asteroid you can barely see cannot hit or be hit).
   a. Laser hits, lasers in slot order, asteroids in slot order within: the laser and the
      asteroid both move along z only, so the test is the REFERENCE formula
      distance < LASER_HIT_RADIUS + radius evaluated over the whole tick (the closest approach
      along z between the previous and the current positions); a point test alone would let a
      fast laser tunnel through small asteroids (they close 3.2 units per tick). A hit: score
      + 1, an explosion at the asteroid, the laser back to its pool, the asteroid respawned.
   b. Ship hits, asteroids in slot order: distance(asteroid, ship_pos + (0, SHIP_HIT_OFFSET_Y,
      SHIP_HIT_OFFSET_Z)) < SHIP_HIT_RADIUS + radius. A hit: flash = 1, hull - 1 (not in endless mode), and the
      asteroid explodes and is respawned, so one asteroid costs one hull point, once. The
      third hit ends the game: game_over = True, best_score = max(best_score, score).

Randomness
----------
One np.random.Generator (PCG64, default_rng(seed)) drives everything, in this order: at a round
start the first wave spawns slots 0..3 (15 draws each, order in AsteroidPool.spawn); within a
tick, respawns past z = 5 in slot order (step 6), then for each hit in the order of step 8 one
draw for the explosion roll followed by the asteroid's 15 respawn draws. A restart continues
with the same generator, so every round differs and all rounds are reproducible.

Scores
------
`score` counts asteroids shot this round; `best_score` is the best finished round score seen by
this world (start it from disk with the `best_score` argument; saving is the caller's job, see
`events`). A round ends with a game over or with a restart; rounds in endless mode (hits cost no
hull, the game never ends) do not count toward the best score.
"""

import numpy as np

from .constants import (
    ASTEROID_COLLIDE_MIN_ALPHA, ASTEROID_FIRST_WAVE_GAP, ASTEROID_FIRST_WAVE_Z,
    ASTEROID_POOL_SIZE, ASTEROID_SPAWN_Z, ASTEROID_SPEED, DT, EXPLOSION_POOL_SIZE,
    EXPLOSION_SCALE_FACTOR, FLASH_DURATION, HULL_HITS, LASER_HIT_RADIUS, LASER_POOL_SIZE,
    LASER_SPEED, SHIP_HIT_OFFSET_Y, SHIP_HIT_OFFSET_Z, SHIP_HIT_RADIUS, SHIP_NOSE_OFFSET_Y,
    SHIP_NOSE_OFFSET_Z, SHIP_SPEED, SHIP_START_X, SHIP_START_Y, SHIP_TILT_MAX, SHIP_TILT_RATE,
    SHIP_X_MAX, SHIP_X_MIN, SHIP_Y_MAX, SHIP_Y_MIN, SHIP_Z,
)
from .pools import AsteroidPool, ExplosionPool, LaserPool, flat_view, random_roll
from .tick_input import TickInput

SIM_RULES_VERSION = 1
"""Bump when a change to the rules makes old replays play out differently."""

# Bits of World.events: what happened during the last tick (for sounds, saving the best score).
EVENT_LASER_FIRED = 1
EVENT_ASTEROID_SHOT = 2
EVENT_SHIP_HIT = 4
EVENT_GAME_OVER = 8
EVENT_ROUND_STARTED = 16

_TILT_STEP = SHIP_TILT_RATE * DT
_SHIP_STEP = SHIP_SPEED * DT
_FLASH_STEP = DT / FLASH_DURATION
_LASER_CLOSING_STEP = (LASER_SPEED + ASTEROID_SPEED) * DT   # laser-asteroid z approach per tick


def _approach(value: float, target: float, step: float) -> float:
    """`value` moved toward `target` by at most `step`."""
    if value < target:
        value += step
        return value if value < target else target
    if value > target:
        value -= step
        return value if value > target else target
    return value


class World:
    """The SpaceFlight game state and its fixed-step simulation (see the module docstring).

    Renderer-facing state (arrays are allocated once and updated in place):
      time (s since start), tick; ship_pos float64[3], ship_pitch, ship_roll (rad);
      ast_active, ast_pos, ast_rot, ast_spin, ast_scale, ast_scale_k, ast_p, ast_noise_k,
      ast_desat, ast_alpha, ast_radius, ast_seed_serial (the asteroid pool);
      las_active, las_pos (the laser pool); exp_active, exp_pos, exp_frame, exp_scale,
      exp_roll (the explosion pool); score, flash (0..1), hull, game_over, best_score;
      round_number (1 for the first round); events (EVENT_* bits of the last tick).
    """

    def __init__(self, seed: int, endless: bool = False, *, best_score: int = 0):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"World seed must be a non-negative integer, got {seed!r}")
        if isinstance(best_score, bool) or not isinstance(best_score, (int, np.integer)) \
                or best_score < 0:
            raise ValueError(f"best_score must be a non-negative integer, got {best_score!r}")
        self.seed = int(seed)
        self.endless = bool(endless)
        self.rng = np.random.default_rng(self.seed)

        self.asteroids = AsteroidPool(ASTEROID_POOL_SIZE)
        self.lasers = LaserPool(LASER_POOL_SIZE)
        self.explosions = ExplosionPool(EXPLOSION_POOL_SIZE)
        a, la, ex = self.asteroids, self.lasers, self.explosions
        self.ast_active, self.ast_pos, self.ast_rot, self.ast_spin = a.active, a.pos, a.rot, a.spin
        self.ast_scale, self.ast_scale_k, self.ast_p = a.scale, a.scale_k, a.p
        self.ast_noise_k, self.ast_desat, self.ast_alpha = a.noise_k, a.desat, a.alpha
        self.ast_radius, self.ast_seed_serial = a.radius, a.seed_serial
        self.las_active, self.las_pos = la.active, la.pos
        self.exp_active, self.exp_pos, self.exp_frame = ex.active, ex.pos, ex.frame
        self.exp_scale, self.exp_roll = ex.scale, ex.roll

        self.ship_pos = np.zeros(3, dtype=np.float64)
        self._v_ship = flat_view(self.ship_pos)
        self._v_ast_active = flat_view(a.active)
        self._v_ast_pos = flat_view(a.pos)
        self._v_ast_alpha = flat_view(a.alpha)
        self._v_ast_radius = flat_view(a.radius)
        self._v_ast_scale_k = flat_view(a.scale_k)
        self._v_las_active = flat_view(la.active)
        self._v_las_pos = flat_view(la.pos)
        self._ast_slots = tuple(range(a.size))
        self._las_slots = tuple(range(la.size))

        self.tick = 0
        self.time = 0.0
        self.best_score = int(best_score)
        self.round_number = 0
        self.events = 0
        self._fire_held = False
        self._restart_held = False
        self._start_round()
        self.events = 0

    # -- rounds ---------------------------------------------------------------------------------

    def _start_round(self) -> None:
        """Reset the game to a fresh round (the generator runs on; clock and best score stay)."""
        self.round_number += 1
        self.score = 0
        self.hull = HULL_HITS
        self.flash = 0.0
        self.game_over = False
        self._v_ship[0] = SHIP_START_X
        self._v_ship[1] = SHIP_START_Y
        self._v_ship[2] = SHIP_Z
        self.ship_pitch = 0.0
        self.ship_roll = 0.0
        self.lasers.clear()
        self.explosions.clear()
        self.asteroids.clear()
        for i in self._ast_slots:
            self.asteroids.spawn(i, ASTEROID_FIRST_WAVE_Z - ASTEROID_FIRST_WAVE_GAP * i, self.rng)
        self.events |= EVENT_ROUND_STARTED

    def _end_round(self) -> None:
        """Count a finished round toward the best score (endless rounds do not count)."""
        if not self.endless and self.score > self.best_score:
            self.best_score = self.score

    # -- the tick -------------------------------------------------------------------------------

    def step(self, inp: TickInput) -> None:
        """Advance the game by one tick of DT seconds with the keys held in `inp`."""
        self.events = 0
        fire_edge = inp.fire and not self._fire_held
        restart_edge = inp.restart and not self._restart_held
        self._fire_held = inp.fire
        self._restart_held = inp.restart
        if restart_edge:
            if not self.game_over:
                self._end_round()
            self._start_round()

        self.tick += 1
        self.time = self.tick * DT
        playing = not self.game_over

        self._steer_ship(inp if playing else None)
        if playing and fire_edge:
            ship = self._v_ship
            self.lasers.fire(ship[0], ship[1] + SHIP_NOSE_OFFSET_Y, ship[2] + SHIP_NOSE_OFFSET_Z)
            self.events |= EVENT_LASER_FIRED
        self.lasers.advance(DT)
        self.asteroids.advance(DT, self.rng, playing)
        self.explosions.advance(DT)
        if self.flash > 0.0:
            flash = self.flash - _FLASH_STEP
            self.flash = flash if flash > 0.0 else 0.0
        if playing:
            self._collide_lasers()
            self._collide_ship()

    def _steer_ship(self, inp) -> None:
        """Move and tilt the ship for one tick (inp None: no keys, as after a game over)."""
        if inp is None:
            self.ship_pitch = _approach(self.ship_pitch, 0.0, _TILT_STEP)
            self.ship_roll = _approach(self.ship_roll, 0.0, _TILT_STEP)
            return
        vertical = (1 if inp.up else 0) - (1 if inp.down else 0)
        lateral = (1 if inp.right else 0) - (1 if inp.left else 0)
        ship = self._v_ship
        if lateral:
            x = ship[0] + lateral * _SHIP_STEP
            ship[0] = SHIP_X_MIN if x < SHIP_X_MIN else SHIP_X_MAX if x > SHIP_X_MAX else x
        if vertical:
            y = ship[1] + vertical * _SHIP_STEP
            ship[1] = SHIP_Y_MIN if y < SHIP_Y_MIN else SHIP_Y_MAX if y > SHIP_Y_MAX else y
        self.ship_pitch = _approach(self.ship_pitch, vertical * SHIP_TILT_MAX, _TILT_STEP)
        self.ship_roll = _approach(self.ship_roll, -lateral * SHIP_TILT_MAX, _TILT_STEP)

    def _collide_lasers(self) -> None:
        """Laser-asteroid hits over the tick's motion (see the module docstring, step 8a)."""
        las_active = self._v_las_active
        las = self._v_las_pos
        ast_active = self._v_ast_active
        ast = self._v_ast_pos
        alpha = self._v_ast_alpha
        radius = self._v_ast_radius
        for j in self._las_slots:
            if not las_active[j]:
                continue
            lx = las[3 * j]
            ly = las[3 * j + 1]
            lz = las[3 * j + 2]
            for i in self._ast_slots:
                if not ast_active[i] or alpha[i] < ASTEROID_COLLIDE_MIN_ALPHA:
                    continue
                reach = LASER_HIT_RADIUS + radius[i]
                dz_now = lz - ast[3 * i + 2]
                if dz_now > reach or dz_now + _LASER_CLOSING_STEP < -reach:
                    continue                      # not near in z at any moment of this tick
                dx = lx - ast[3 * i]
                dy = ly - ast[3 * i + 1]
                if dz_now >= 0.0:
                    dz = dz_now                   # still in front: closest now
                elif dz_now + _LASER_CLOSING_STEP > 0.0:
                    dz = 0.0                      # passed through z-alignment during the tick
                else:
                    dz = dz_now + _LASER_CLOSING_STEP  # already behind: closest at tick start
                if dx * dx + dy * dy + dz * dz < reach * reach:
                    self.lasers.retire(j)
                    self.score += 1
                    self.events |= EVENT_ASTEROID_SHOT
                    self._explode_asteroid(i)
                    self.asteroids.spawn(i, ASTEROID_SPAWN_Z, self.rng)
                    break

    def _collide_ship(self) -> None:
        """Ship-asteroid hits (see the module docstring, step 8b)."""
        ship = self._v_ship
        sx = ship[0]
        sy = ship[1] + SHIP_HIT_OFFSET_Y
        sz = ship[2] + SHIP_HIT_OFFSET_Z
        ast_active = self._v_ast_active
        ast = self._v_ast_pos
        alpha = self._v_ast_alpha
        radius = self._v_ast_radius
        for i in self._ast_slots:
            if not ast_active[i] or alpha[i] < ASTEROID_COLLIDE_MIN_ALPHA:
                continue
            reach = SHIP_HIT_RADIUS + radius[i]
            dz = ast[3 * i + 2] - sz
            if dz > reach or dz < -reach:
                continue
            dx = ast[3 * i] - sx
            dy = ast[3 * i + 1] - sy
            if dx * dx + dy * dy + dz * dz >= reach * reach:
                continue
            self.flash = 1.0
            self.events |= EVENT_SHIP_HIT
            self._explode_asteroid(i)
            if not self.endless:
                self.hull -= 1
                if self.hull <= 0:
                    self.hull = 0
                    self.game_over = True
                    self.events |= EVENT_GAME_OVER
                    self._end_round()
                    self.asteroids.retire(i)
                    return
            self.asteroids.spawn(i, ASTEROID_SPAWN_Z, self.rng)

    def _explode_asteroid(self, i: int) -> None:
        """Start an explosion where asteroid i is (one draw: its roll)."""
        ast = self._v_ast_pos
        self.explosions.spawn(ast[3 * i], ast[3 * i + 1], ast[3 * i + 2],
                              EXPLOSION_SCALE_FACTOR * self._v_ast_scale_k[i], random_roll(self.rng))

    # -- introspection --------------------------------------------------------------------------

    def is_collidable(self, i: int) -> bool:
        """Whether asteroid slot i currently takes part in collisions."""
        return self.asteroids.is_collidable(i)

    def state_arrays(self):
        """(name, array) for every state array, in a fixed order (for digests and tests)."""
        return (
            ("ship_pos", self.ship_pos),
            ("ast_active", self.ast_active), ("ast_pos", self.ast_pos), ("ast_rot", self.ast_rot),
            ("ast_spin", self.ast_spin), ("ast_scale", self.ast_scale),
            ("ast_scale_k", self.ast_scale_k), ("ast_p", self.ast_p),
            ("ast_noise_k", self.ast_noise_k), ("ast_desat", self.ast_desat),
            ("ast_alpha", self.ast_alpha), ("ast_radius", self.ast_radius),
            ("ast_seed_serial", self.ast_seed_serial),
            ("las_active", self.las_active), ("las_pos", self.las_pos),
            ("exp_active", self.exp_active), ("exp_pos", self.exp_pos),
            ("exp_frame", self.exp_frame), ("exp_scale", self.exp_scale),
            ("exp_roll", self.exp_roll),
        )

    def state_scalars(self):
        """(name, value) for every scalar of the state, generator included, in a fixed order."""
        rng_state = self.rng.bit_generator.state["state"]
        return (
            ("seed", self.seed), ("endless", self.endless), ("tick", self.tick),
            ("time", self.time), ("round_number", self.round_number), ("score", self.score),
            ("hull", self.hull), ("game_over", self.game_over), ("best_score", self.best_score),
            ("flash", self.flash), ("ship_pitch", self.ship_pitch), ("ship_roll", self.ship_roll),
            ("fire_held", self._fire_held), ("restart_held", self._restart_held),
            ("events", self.events), ("laser_next_slot", self.lasers.next_slot),
            ("explosion_next_slot", self.explosions.next_slot),
            ("asteroid_next_serial", self.asteroids.next_serial),
            ("rng_state", int(rng_state["state"])), ("rng_inc", int(rng_state["inc"])),
        )
