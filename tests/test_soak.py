"""Soak tests: long autopilot flights keep the pools fixed and the memory flat, and never fail.

The full hour of play (216,000 ticks at 60 Hz) is marked slow; a 20,000-tick variant runs always.
The autopilot has attention lapses, so the flights go through hits, game overs and restarts.
"""

import tracemalloc

import pytest

from game.sim import EVENT_GAME_OVER, EVENT_SHIP_HIT, Autopilot, World

WARMUP_TICKS = 600
MEMORY_SLACK = 16 * 1024        # bytes a flight may end up holding beyond the warmed-up state


def fly(ticks: int, seed: int):
    """Fly `ticks` ticks under tracemalloc; returns (world, ship hits, game overs, memory growth)."""
    world = World(seed)
    pilot = Autopilot(seed + 1, lapse_rate=0.2, lapse_duration=3.0)
    layout = [(name, id(a), a.shape, a.dtype, a.ctypes.data) for name, a in world.state_arrays()]
    for _ in range(WARMUP_TICKS):
        world.step(pilot.decide(world))
    hits = game_overs = 0
    checkpoints = []
    tracemalloc.start()
    try:
        base, _ = tracemalloc.get_traced_memory()
        for tick in range(ticks):
            world.step(pilot.decide(world))
            events = world.events
            if events:
                hits += bool(events & EVENT_SHIP_HIT)
                game_overs += bool(events & EVENT_GAME_OVER)
            if tick % 10_000 == 9_999:
                checkpoints.append(tracemalloc.get_traced_memory()[0] - base)
        growth = tracemalloc.get_traced_memory()[0] - base
    finally:
        tracemalloc.stop()
    assert [(name, id(a), a.shape, a.dtype, a.ctypes.data)
            for name, a in world.state_arrays()] == layout
    assert (world.asteroids.size, world.lasers.size, world.explosions.size) == (4, 10, 8)
    assert max(checkpoints) < MEMORY_SLACK, checkpoints
    return world, hits, game_overs, growth


def test_soak_20000_ticks():
    world, hits, game_overs, growth = fly(20_000, seed=314)
    assert world.tick == WARMUP_TICKS + 20_000
    assert growth < MEMORY_SLACK
    assert hits >= 3 and game_overs >= 1 and world.round_number >= 2
    assert world.best_score >= 1


@pytest.mark.slow
def test_soak_one_hour_216000_ticks():
    world, hits, game_overs, growth = fly(216_000, seed=2718)
    assert world.tick == WARMUP_TICKS + 216_000
    assert abs(world.time - world.tick / 60.0) < 1e-9
    assert growth < MEMORY_SLACK
    assert game_overs >= 5 and world.round_number >= game_overs
    assert world.best_score >= 1
