"""The deterministic flights the figures and the benchmark render: the autopilot, from a seed."""
from __future__ import annotations

import math

from .session import Session
from .sim.autopilot import Autopilot
from .sim.world import World

FLIGHT_SEED = 7


def fly(seed: int = FLIGHT_SEED, ticks: int = 600, endless: bool = True):
    """Yield the world after each of `ticks` autopilot ticks (the same World object, updated)."""
    flight = Session(World(seed, endless=endless), None, Autopilot(seed).decide)
    for _ in range(ticks):
        flight.advance(1)
        yield flight.world


def hologram_fully_on(t: float) -> bool:
    """True when the hologram's flicker cannot drop it to nothing (its lower bound is 0.2365)."""
    return not (math.sin(2.0 * t) >= 0.2 and math.sin(0.5 * t) >= 0.01)


def busy_moment(world) -> bool:
    """A frame worth showing: a laser in flight, an explosion, several asteroids, the hologram on."""
    return (world.las_active.any() and world.exp_active.any() and int(world.ast_active.sum()) >= 3
            and (world.ast_alpha > 0.9).sum() >= 2 and hologram_fully_on(world.time) and world.score >= 1)


def first_busy_tick(seed: int = FLIGHT_SEED, limit: int = 7200) -> int:
    """The first tick of the flight at which `busy_moment` holds."""
    for world in fly(seed, limit):
        if busy_moment(world):
            return world.tick
    raise RuntimeError(f"no busy moment within {limit} ticks of flight seed {seed}")
