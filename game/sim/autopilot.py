"""Autopilot: a deterministic computer player for demos, soak tests and benchmarks.

`Autopilot(seed).decide(world)` looks at the world's public state and returns the keys to hold
this tick. It depends only on that state and on its own seeded generator (and the memory of its
own past outputs), so a flight of World(seed) + Autopilot(seed2) is reproducible.

Policy, in priority order:
1. Game over: wait RESTART_DELAY, then tap R (press one tick, release).
2. Danger: an asteroid that will cross the ship's hit sphere within THREAT_HORIZON. If a laser
   from here would hit it and a shot is ready, shoot; otherwise steer the key combination that
   leaves the most room (predicted clearance to every threat after the move, within bounds).
3. Hunt: line up with the nearest collidable asteroid that the ship can reach (aiming at it
   with a small random offset per target) and shoot when lined up. SPACE is pressed for one tick
   and released, so each shot is a new key-down edge; a random cooldown separates shots.

A perfect pilot is rarely hit. `lapse_rate` (lapses per second, default 0) makes it lose
attention now and then for `lapse_duration` seconds - it then neither dodges nor shoots - so that
demos show hits and soak tests go through game overs and restarts.

Draws of its own generator, per tick in this order: the lapse test (only if lapse_rate > 0),
two aim offsets when a new target is picked, one cooldown when it shoots.
"""

import numpy as np

from .constants import (
    ASTEROID_COLLIDE_MIN_ALPHA, ASTEROID_SPEED, DT, LASER_HIT_RADIUS, SHIP_HIT_OFFSET_Y,
    SHIP_HIT_OFFSET_Z, SHIP_HIT_RADIUS, SHIP_SPEED, SHIP_X_MAX, SHIP_X_MIN, SHIP_Y_MAX, SHIP_Y_MIN,
    SHIP_Z,
)
from .tick_input import BIT_DOWN, BIT_FIRE, BIT_LEFT, BIT_RESTART, BIT_RIGHT, BIT_UP, TickInput

RESTART_DELAY = 1.0          # s to wait on the game-over screen before pressing R
THREAT_HORIZON = 1.4         # s of look-ahead for asteroids about to hit the ship
DODGE_MARGIN = 0.8           # extra clearance wanted beyond the hit distance
DODGE_LOOKAHEAD_MAX = 0.5    # s of movement considered when comparing dodge moves
AIM_TOLERANCE = 0.35         # fire when the laser passes this much inside the hit distance
AIM_JITTER = 0.35            # random aim offset per target, per axis (units)
SHOT_COOLDOWN = (0.15, 0.35)  # s between shots, drawn per shot
HUNT_MIN_DISTANCE = 12.0     # do not line up with asteroids nearer than this (too late)
STEER_DEADBAND = SHIP_SPEED * DT  # close enough: one tick of movement

# The nine key combinations a dodge can choose from: (bits, dx, dy) per unit of movement.
_MOVES = tuple(
    ((BIT_RIGHT if mx > 0 else BIT_LEFT if mx < 0 else 0) | (BIT_UP if my > 0 else BIT_DOWN if my < 0 else 0),
     float(mx), float(my))
    for mx in (0, -1, 1) for my in (0, -1, 1))


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


class Autopilot:
    """A deterministic player: dodges asteroids heading for the ship and shoots the others."""

    def __init__(self, seed: int, *, lapse_rate: float = 0.0, lapse_duration: float = 1.0):
        if not lapse_rate >= 0.0 or not lapse_duration >= 0.0:
            raise ValueError("lapse_rate and lapse_duration must be non-negative")
        self.rng = np.random.default_rng(seed)
        self.lapse_rate = float(lapse_rate)
        self.lapse_duration = float(lapse_duration)
        self._lapse_left = 0.0         # s of inattention remaining
        self._cooldown = 0.0           # s until the next shot is allowed
        self._fire_was_held = False
        self._game_over_time = 0.0
        self._target_serial = -1
        self._aim_dx = 0.0
        self._aim_dy = 0.0

    def decide(self, world) -> TickInput:
        """The keys to hold during the next tick of `world`."""
        if world.game_over:
            return self._decide_restart()
        self._game_over_time = 0.0
        if self._cooldown > 0.0:
            self._cooldown -= DT
        if self.lapse_rate > 0.0 and self.rng.random() < self.lapse_rate * DT:
            self._lapse_left = self.lapse_duration
        if self._lapse_left > 0.0:
            self._lapse_left -= DT
            self._fire_was_held = False
            return TickInput.from_bits(0)

        sx, sy = float(world.ship_pos[0]), float(world.ship_pos[1])
        hit_y, hit_z = sy + SHIP_HIT_OFFSET_Y, SHIP_Z + SHIP_HIT_OFFSET_Z
        active = world.ast_active.tolist()
        alpha = world.ast_alpha.tolist()
        pos = world.ast_pos.tolist()
        radius = world.ast_radius.tolist()
        serial = world.ast_seed_serial.tolist()

        threats = []       # (time to reach the hit sphere, x, y, hit distance)
        target = None      # (x, y, radius, serial) of the nearest huntable asteroid
        target_z = -1e9
        for i in range(len(active)):
            if not active[i]:
                continue
            x, y, z = pos[i]
            r = radius[i]
            reach = SHIP_HIT_RADIUS + r
            if z > hit_z + reach:
                continue                                   # already past the ship
            collidable = alpha[i] >= ASTEROID_COLLIDE_MIN_ALPHA
            t_hit = max(0.0, (hit_z - reach - z) / ASTEROID_SPEED)
            if t_hit < THREAT_HORIZON and (x - sx) ** 2 + (y - hit_y) ** 2 < (reach + DODGE_MARGIN) ** 2:
                threats.append((t_hit, x, y, reach, collidable, r))
            if (collidable and z < SHIP_Z - HUNT_MIN_DISTANCE and z > target_z
                    and SHIP_X_MIN - x < LASER_HIT_RADIUS + r - AIM_TOLERANCE
                    and x - SHIP_X_MAX < LASER_HIT_RADIUS + r - AIM_TOLERANCE
                    and SHIP_Y_MIN - y < LASER_HIT_RADIUS + r - AIM_TOLERANCE
                    and y - SHIP_Y_MAX < LASER_HIT_RADIUS + r - AIM_TOLERANCE):
                target, target_z = (x, y, r, serial[i]), z

        shoot = False
        if threats:
            for _, x, y, _, collidable, r in threats:
                if collidable and self._lined_up(sx, sy, x, y, r):
                    shoot = True
            bits = self._dodge(sx, sy, threats)
        elif target is not None:
            x, y, r, target_serial = target
            if target_serial != self._target_serial:
                self._target_serial = target_serial
                self._aim_dx = AIM_JITTER * (2.0 * self.rng.random() - 1.0)
                self._aim_dy = AIM_JITTER * (2.0 * self.rng.random() - 1.0)
            bits = self._steer_toward(sx, sy, _clamp(x + self._aim_dx, SHIP_X_MIN, SHIP_X_MAX),
                                      _clamp(y + self._aim_dy, SHIP_Y_MIN, SHIP_Y_MAX))
            shoot = self._lined_up(sx, sy, x, y, r)
        else:
            bits = self._steer_toward(sx, sy, 0.0, -2.0)   # idle near the middle

        if shoot and self._cooldown <= 0.0 and not self._fire_was_held:
            bits |= BIT_FIRE
            self._fire_was_held = True
            lo, hi = SHOT_COOLDOWN
            self._cooldown = lo + (hi - lo) * self.rng.random()
        else:
            self._fire_was_held = False
        return TickInput.from_bits(bits)

    def _decide_restart(self) -> TickInput:
        """On the game-over screen: wait, then tap R once."""
        self._fire_was_held = False
        self._game_over_time += DT
        if self._game_over_time >= RESTART_DELAY:
            self._game_over_time = 0.0
            return TickInput.from_bits(BIT_RESTART)
        return TickInput.from_bits(0)

    @staticmethod
    def _lined_up(sx: float, sy: float, x: float, y: float, r: float) -> bool:
        """Whether a laser fired now (straight along -Z) passes well inside the hit distance."""
        reach = LASER_HIT_RADIUS + r - AIM_TOLERANCE
        return reach > 0.0 and (x - sx) ** 2 + (y - sy) ** 2 < reach * reach

    @staticmethod
    def _steer_toward(sx: float, sy: float, tx: float, ty: float) -> int:
        """Arrow bits moving the ship toward (tx, ty)."""
        bits = 0
        if tx - sx > STEER_DEADBAND:
            bits |= BIT_RIGHT
        elif sx - tx > STEER_DEADBAND:
            bits |= BIT_LEFT
        if ty - sy > STEER_DEADBAND:
            bits |= BIT_UP
        elif sy - ty > STEER_DEADBAND:
            bits |= BIT_DOWN
        return bits

    @staticmethod
    def _dodge(sx: float, sy: float, threats) -> int:
        """The move whose predicted position keeps the most clearance from every threat."""
        best_bits, best_score = 0, -1e18
        for bits, mx, my in _MOVES:
            score = 1e18
            for t_hit, x, y, reach, _, _ in threats:
                travel = SHIP_SPEED * min(max(t_hit, DT), DODGE_LOOKAHEAD_MAX)
                px = _clamp(sx + mx * travel, SHIP_X_MIN, SHIP_X_MAX)
                py = _clamp(sy + my * travel, SHIP_Y_MIN, SHIP_Y_MAX)
                clearance = ((px - x) ** 2 + (py - y) ** 2) ** 0.5 - reach
                # a later threat leaves time to react: it weighs less
                score = min(score, clearance + 2.0 * t_hit)
            if score > best_score + 1e-9:
                best_bits, best_score = bits, score
        return best_bits
