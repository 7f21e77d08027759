"""Object pools of the simulation: asteroids (4), lasers (10) and explosions (8).

Each pool is a struct of arrays allocated once in __init__ and updated in place for the life of
the program; recycling an object rewrites its slot, it never allocates. The arrays are what a
renderer reads (the World exposes them as `ast_*`, `las_*` and `exp_*`).

Speed: the per-tick loops read and write single elements through flat `memoryview`s of those
same arrays. Element access through a memoryview yields plain Python floats and costs a
fraction of numpy's scalar indexing (which boxes a numpy scalar per access) - this is what keeps
a whole tick in pure Python at a few tens of microseconds. The memoryviews alias the numpy
buffers, so values written by hand into the arrays (tests, tools) are seen by the pools.

Randomness: the asteroid pool draws its random terms from the generator passed in, into a
preallocated buffer, in the fixed order documented in `AsteroidPool.spawn`.
"""

import math

import numpy as np

from .constants import (
    ASTEROID_AXIS_SCALE_MAX, ASTEROID_AXIS_SCALE_MIN, ASTEROID_COLLIDE_MIN_ALPHA,
    ASTEROID_DESAT_MAX, ASTEROID_DESAT_MIN, ASTEROID_FADE_FAR_Z, ASTEROID_FADE_RATE_FAR,
    ASTEROID_FADE_RATE_NEAR, ASTEROID_NOISE_K_MAX, ASTEROID_NOISE_K_MIN, ASTEROID_P_MAX,
    ASTEROID_P_MIN, ASTEROID_POOL_SIZE, ASTEROID_RADIUS_FACTOR, ASTEROID_RETIRE_Z,
    ASTEROID_SCALE_K_MAX, ASTEROID_SCALE_K_MIN, ASTEROID_SPAWN_X_MAX, ASTEROID_SPAWN_X_MIN,
    ASTEROID_SPAWN_Y_MAX, ASTEROID_SPAWN_Y_MIN, ASTEROID_SPAWN_Z, ASTEROID_SPEED,
    ASTEROID_SPIN_MAX, ASTEROID_SPIN_MIN, EXPLOSION_FRAME_RATE, EXPLOSION_FRAMES,
    EXPLOSION_POOL_SIZE, LASER_POOL_SIZE, LASER_RETIRE_Z, LASER_SPEED,
)

ASTEROID_DRAWS_PER_SPAWN = 15
"""Uniform draws consumed by one asteroid (re)spawn; see AsteroidPool.spawn for their order."""


_FRAME_ROUNDING = 1e-9   # tolerance for the accumulated explosion frame reaching its end


def flat_view(array: np.ndarray) -> memoryview:
    """A one-dimensional memoryview aliasing the C-contiguous `array` (fast scalar access)."""
    if not array.flags.c_contiguous:
        raise ValueError("flat_view needs a C-contiguous array")
    view = memoryview(array)
    return view.cast("B").cast(view.format) if array.ndim > 1 else view


class AsteroidPool:
    """The asteroid field: a fixed pool whose slots are respawned with new random terms.

    Arrays (N = pool size): active bool[N]; pos float64[N,3]; rot float64[N,3] (accumulated spin
    angles about X, Y, Z, reset to 0 on respawn); spin float64[N,3] (rad/s); scale float64[N,3]
    (per-axis scale, already multiplied by scale_k); scale_k float64[N]; p float64[N,4] (p1..p4);
    noise_k, desat, alpha (fade-in, 0..1), radius (bounding sphere) float64[N]; seed_serial
    int64[N] (a number unique to each spawn, counting up, so a renderer can cache the
    procedural geometry of a slot until its serial changes).
    """

    def __init__(self, size: int = ASTEROID_POOL_SIZE):
        self.size = size
        self.active = np.zeros(size, dtype=np.bool_)
        self.pos = np.zeros((size, 3), dtype=np.float64)
        self.rot = np.zeros((size, 3), dtype=np.float64)
        self.spin = np.zeros((size, 3), dtype=np.float64)
        self.scale = np.zeros((size, 3), dtype=np.float64)
        self.scale_k = np.zeros(size, dtype=np.float64)
        self.p = np.zeros((size, 4), dtype=np.float64)
        self.noise_k = np.zeros(size, dtype=np.float64)
        self.desat = np.zeros(size, dtype=np.float64)
        self.alpha = np.zeros(size, dtype=np.float64)
        self.radius = np.zeros(size, dtype=np.float64)
        self.seed_serial = np.full(size, -1, dtype=np.int64)
        self.next_serial = 0
        self._draws = np.zeros(ASTEROID_DRAWS_PER_SPAWN, dtype=np.float64)
        self._slots = tuple(range(size))
        self._v_active = flat_view(self.active)
        self._v_pos = flat_view(self.pos)
        self._v_rot = flat_view(self.rot)
        self._v_spin = flat_view(self.spin)
        self._v_alpha = flat_view(self.alpha)
        self._v_radius = flat_view(self.radius)
        self._v_scale = flat_view(self.scale)
        self._v_scale_k = flat_view(self.scale_k)
        self._v_p = flat_view(self.p)
        self._v_noise_k = flat_view(self.noise_k)
        self._v_desat = flat_view(self.desat)
        self._v_serial = flat_view(self.seed_serial)
        self._v_draws = flat_view(self._draws)

    def clear(self) -> None:
        """Return every slot to the pool (inactive); keeps the serial counter running."""
        self.active[:] = False
        self.alpha[:] = 0.0

    def spawn(self, i: int, z: float, rng: np.random.Generator) -> None:
        """(Re)spawn slot i at depth z with fresh random terms drawn from `rng`.

        Draw order (15 uniforms in [0, 1), one `rng.random(out=...)` call): x, y, spin about
        X, Y, Z, scaleK, per-axis scale X, Y, Z, p1, p2, p3, p4, noiseK, desaturation; each
        mapped linearly onto its range. Alpha and spin angles start at 0.
        """
        rng.random(out=self._draws)
        u = self._v_draws
        j = 3 * i
        pos = self._v_pos
        pos[j] = ASTEROID_SPAWN_X_MIN + (ASTEROID_SPAWN_X_MAX - ASTEROID_SPAWN_X_MIN) * u[0]
        pos[j + 1] = ASTEROID_SPAWN_Y_MIN + (ASTEROID_SPAWN_Y_MAX - ASTEROID_SPAWN_Y_MIN) * u[1]
        pos[j + 2] = z
        scale_k = ASTEROID_SCALE_K_MIN + (ASTEROID_SCALE_K_MAX - ASTEROID_SCALE_K_MIN) * u[5]
        scale_sum = 0.0
        for axis in range(3):
            self._v_rot[j + axis] = 0.0
            self._v_spin[j + axis] = (ASTEROID_SPIN_MIN
                                      + (ASTEROID_SPIN_MAX - ASTEROID_SPIN_MIN) * u[2 + axis])
            axis_scale = (ASTEROID_AXIS_SCALE_MIN
                          + (ASTEROID_AXIS_SCALE_MAX - ASTEROID_AXIS_SCALE_MIN) * u[6 + axis]) * scale_k
            self._v_scale[j + axis] = axis_scale
            scale_sum += axis_scale
        for k in range(4):
            self._v_p[4 * i + k] = ASTEROID_P_MIN + (ASTEROID_P_MAX - ASTEROID_P_MIN) * u[9 + k]
        self._v_scale_k[i] = scale_k
        self._v_noise_k[i] = ASTEROID_NOISE_K_MIN + (ASTEROID_NOISE_K_MAX - ASTEROID_NOISE_K_MIN) * u[13]
        self._v_desat[i] = ASTEROID_DESAT_MIN + (ASTEROID_DESAT_MAX - ASTEROID_DESAT_MIN) * u[14]
        # As in the original: scaleK enters once more on top of the per-axis scales.
        self._v_radius[i] = ASTEROID_RADIUS_FACTOR * scale_k * (scale_sum / 3.0)
        self._v_alpha[i] = 0.0
        self._v_serial[i] = self.next_serial
        self.next_serial += 1
        self._v_active[i] = True

    def retire(self, i: int) -> None:
        """Return slot i to the pool without respawning it."""
        self._v_active[i] = False

    def is_collidable(self, i: int) -> bool:
        """Whether slot i takes part in collisions: active and faded in to the minimum alpha."""
        return self._v_active[i] and self._v_alpha[i] >= ASTEROID_COLLIDE_MIN_ALPHA

    def advance(self, dt: float, rng: np.random.Generator, respawn: bool) -> None:
        """Fly the active asteroids toward +Z, spin them and fade them in, for one step of dt.

        An asteroid past z = ASTEROID_RETIRE_Z is respawned at ASTEROID_SPAWN_Z (slot order), or
        just retired when `respawn` is False (after a game over the field empties out).
        Fade-in uses the depth after the move: slow beyond ASTEROID_FADE_FAR_Z, fast nearer.
        """
        active = self._v_active
        pos = self._v_pos
        rot = self._v_rot
        spin = self._v_spin
        alpha = self._v_alpha
        dz = ASTEROID_SPEED * dt
        for i in self._slots:
            if not active[i]:
                continue
            j = 3 * i
            z = pos[j + 2] + dz
            if z > ASTEROID_RETIRE_Z:
                if respawn:
                    self.spawn(i, ASTEROID_SPAWN_Z, rng)
                else:
                    active[i] = False
                continue
            pos[j + 2] = z
            rot[j] += spin[j] * dt
            rot[j + 1] += spin[j + 1] * dt
            rot[j + 2] += spin[j + 2] * dt
            a = alpha[i]
            if a < 1.0:
                a += (ASTEROID_FADE_RATE_FAR if z < ASTEROID_FADE_FAR_Z else ASTEROID_FADE_RATE_NEAR) * dt
                alpha[i] = a if a < 1.0 else 1.0


class LaserPool:
    """The ship's lasers: a pool fired round-robin, flying toward -Z.

    Arrays: active bool[N], pos float64[N,3]. Firing takes the next slot in turn (0, 1, ..., N-1,
    0, ...) and reuses it even if that laser is still in flight, as a fixed pool must.
    """

    def __init__(self, size: int = LASER_POOL_SIZE):
        self.size = size
        self.active = np.zeros(size, dtype=np.bool_)
        self.pos = np.zeros((size, 3), dtype=np.float64)
        self.next_slot = 0
        self._slots = tuple(range(size))
        self._v_active = flat_view(self.active)
        self._v_pos = flat_view(self.pos)

    def clear(self) -> None:
        """Return every laser to the pool; the round-robin starts again at slot 0."""
        self.active[:] = False
        self.next_slot = 0

    def fire(self, x: float, y: float, z: float) -> int:
        """Launch the next laser in turn from (x, y, z); returns its slot."""
        i = self.next_slot
        self.next_slot = i + 1 if i + 1 < self.size else 0
        pos = self._v_pos
        pos[3 * i] = x
        pos[3 * i + 1] = y
        pos[3 * i + 2] = z
        self._v_active[i] = True
        return i

    def retire(self, i: int) -> None:
        """Return laser i to the pool."""
        self._v_active[i] = False

    def advance(self, dt: float) -> None:
        """Fly the active lasers toward -Z; those beyond LASER_RETIRE_Z go back to the pool."""
        active = self._v_active
        pos = self._v_pos
        dz = LASER_SPEED * dt
        for i in self._slots:
            if active[i]:
                z = pos[3 * i + 2] - dz
                pos[3 * i + 2] = z
                if z < LASER_RETIRE_Z:
                    active[i] = False


class ExplosionPool:
    """Explosion animations: a pool used round-robin (the oldest is overwritten when all run).

    Arrays: active bool[N], pos float64[N,3], frame float64[N] (sprite frame, 0 up to
    EXPLOSION_FRAMES; show int(frame)), scale float64[N] (quad scale), roll float64[N] (quad
    roll about the view axis, radians).
    """

    def __init__(self, size: int = EXPLOSION_POOL_SIZE):
        self.size = size
        self.active = np.zeros(size, dtype=np.bool_)
        self.pos = np.zeros((size, 3), dtype=np.float64)
        self.frame = np.zeros(size, dtype=np.float64)
        self.scale = np.zeros(size, dtype=np.float64)
        self.roll = np.zeros(size, dtype=np.float64)
        self.next_slot = 0
        self._slots = tuple(range(size))
        self._v_active = flat_view(self.active)
        self._v_pos = flat_view(self.pos)
        self._v_frame = flat_view(self.frame)
        self._v_scale = flat_view(self.scale)
        self._v_roll = flat_view(self.roll)

    def clear(self) -> None:
        """Stop every explosion; the round-robin starts again at slot 0."""
        self.active[:] = False
        self.frame[:] = 0.0
        self.next_slot = 0

    def spawn(self, x: float, y: float, z: float, scale: float, roll: float) -> int:
        """Start an explosion at (x, y, z) with the given quad scale and roll; returns its slot."""
        i = self.next_slot
        self.next_slot = i + 1 if i + 1 < self.size else 0
        pos = self._v_pos
        pos[3 * i] = x
        pos[3 * i + 1] = y
        pos[3 * i + 2] = z
        self._v_frame[i] = 0.0
        self._v_scale[i] = scale
        self._v_roll[i] = roll
        self._v_active[i] = True
        return i

    def advance(self, dt: float) -> None:
        """Advance the animations; an explosion that has shown all its frames ends."""
        active = self._v_active
        frame = self._v_frame
        step = EXPLOSION_FRAME_RATE * dt
        last = EXPLOSION_FRAMES - _FRAME_ROUNDING   # 96 steps of 2/3 sum to 63.99999...
        for i in self._slots:
            if active[i]:
                f = frame[i] + step
                if f >= last:
                    frame[i] = float(EXPLOSION_FRAMES)
                    active[i] = False
                else:
                    frame[i] = f


def random_roll(rng: np.random.Generator) -> float:
    """One uniform draw mapped to an angle in [0, 2 pi): the roll of a new explosion quad."""
    return 2.0 * math.pi * rng.random()
